//! Prints n, p, unstable edges and ideal forces of every part file named on the command line.
//!
//! `cargo run --release -p fo-geom --example survey -- parts/*.toml`

use std::time::Instant;

use fo_geom::{LimitSurface, LimitSurfaceConfig, Part, PushModel};

fn main() {
    for path in std::env::args().skip(1) {
        let part = match Part::from_path(&path) {
            Ok(p) => p,
            Err(e) => {
                println!("{e}");
                continue;
            }
        };
        let model = PushModel::new(&part);
        let start = Instant::now();
        let forces = LimitSurface::new(&part, &LimitSurfaceConfig::default())
            .and_then(|s| s.ideal_forces(&model));
        let elapsed = start.elapsed();
        let forces = match forces {
            Ok(f) => format!(
                "{:?}",
                f.iter()
                    .map(|f| format!("{:.3}/{:.3}", f.cw_n, f.ccw_n))
                    .collect::<Vec<_>>()
            ),
            Err(e) => e.to_string(),
        };
        println!(
            "{:<20} n={:<3} p={:<2} unstable={:<2} μmg={:.3} N  {:.1} ms  {forces}",
            part.name(),
            model.n(),
            model.period_count(),
            model.unstable_edges().len(),
            part.sliding_friction_n(),
            elapsed.as_secs_f64() * 1e3
        );
    }
}
