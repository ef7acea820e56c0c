//! Writes a synthetic force/torque trace of one push of a shipped part, as `fo sense` reads
//! it: the part's push model gives the contact-location profile (the vertex slipping along
//! the fence, then the jump to the foot of the centre of mass), the limit surface the forces
//! before landing, μ·m·g after; the sensor adds Gaussian noise, 0.04 N counts, bias, a landing
//! spike and timing jitter. It made the fixtures in `tests/data/`:
//!
//! ```text
//! cargo run -p fo-sense --example synthetic_trace -- parts/block-40x20.toml 20 1 crates/fo-sense/tests/data/block-40x20-ccw.csv
//! cargo run -p fo-sense --example synthetic_trace -- parts/triangle-obtuse.toml 170 2 crates/fo-sense/tests/data/triangle-obtuse-ccw.csv
//! ```
//!
//! Arguments: part file, facing angle at first contact (degrees), seed, output CSV. The part
//! carries 2 kg extra as in the paper's trials (§8.1); the fence is at x = −50 mm, 1 kHz.

#[path = "../tests/support/synth.rs"]
mod synth;

use std::process::ExitCode;

use fo_geom::Part;
use fo_sense::trace;
use nalgebra::Vector3;
use synth::{Bench, Rng, Scenario, SensorModel, Spike};

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [part, facing_deg, seed, out] = args.as_slice() else {
        eprintln!("usage: synthetic_trace PART FACING_DEG SEED OUT.csv");
        return ExitCode::FAILURE;
    };
    match run(part, facing_deg, seed, out) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("synthetic_trace: error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run(
    part: &str,
    facing_deg: &str,
    seed: &str,
    out: &str,
) -> Result<(), Box<dyn std::error::Error>> {
    let part = Part::from_path(part)?;
    let facing_deg: f64 = facing_deg.parse()?;
    let mut rng = Rng::new(seed.parse()?);
    let bench = Bench::new(&part, part.mass_kg() + 2.0);
    let scenario = Scenario {
        omega_rad_s: 1.5,
        com_y_m: 0.012,
        spike: Some(Spike {
            factor: 1.8,
            tau_s: 0.003,
            overshoot: 0.2,
        }),
        ..Scenario::new(facing_deg.to_radians())
    };
    let sensor = SensorModel {
        force_noise_n: 0.02,
        torque_noise_nm: 0.0005,
        force_count_n: 0.04,
        torque_count_nm: 0.001,
        force_bias_n: Vector3::new(0.01, -0.02, 0.03),
        torque_bias_nm: Vector3::new(0.0005, -0.0003, 0.0004),
        time_jitter_s: 1e-4,
    };
    let (samples, truth) = bench.push(&scenario, &sensor, &mut rng);
    trace::write_csv_path(out, &samples)?;
    eprintln!(
        "{out}: {} samples; truth: state {}, direction {:?}, jumps {:?} mm at {:?} s, ideal force before landing {:?} N, μmg {:.4} N, contact-location noise {:.3} mm",
        samples.len(),
        truth.state,
        truth.direction,
        truth
            .jumps_m
            .iter()
            .map(|j| (j * 1e4).round() / 10.0)
            .collect::<Vec<_>>(),
        truth
            .jump_times_s
            .iter()
            .map(|t| (t * 1e4).round() / 1e4)
            .collect::<Vec<_>>(),
        truth.force_before_n,
        truth.force_after_n,
        truth.location_noise_m * 1e3
    );
    Ok(())
}
