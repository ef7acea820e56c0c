//! Eq. 6 against measurement: the spread of contact locations computed from noisy wrenches
//! matches the quadrature form of eq. 6, and stays under its linear (upper-bound) form.

mod support;

use fo_sense::contact_location_m;
use fo_sense::sensitivity::{
    ContactLoad, SensorResolution, contact_noise_std_m, contact_uncertainty_m,
};
use nalgebra::Vector3;
use support::synth::{Rng, SensorModel};

#[test]
fn empirical_spread_matches_equation_6() {
    let mut rng = Rng::new(3);
    for &(xf, y, fx, sf, sm) in &[
        (-0.05, 0.02, 2.0, 0.03, 0.002),
        (0.1, -0.04, 6.0, 0.04, 0.004),
        (-0.2, 0.0, 1.0, 0.01, 0.0005),
    ] {
        let sensor = SensorModel {
            force_noise_n: sf,
            torque_noise_nm: sm,
            ..SensorModel::ideal()
        };
        let n = 20_000;
        let ys: Vec<f64> = (0..n)
            .map(|_| {
                let s = sensor.measure(
                    0.0,
                    Vector3::new(fx, 0.0, 0.0),
                    Vector3::new(0.0, 0.0, -y * fx),
                    &mut rng,
                );
                contact_location_m(&s, xf, 0.1).unwrap()
            })
            .collect();
        let mean = ys.iter().sum::<f64>() / n as f64;
        let std = (ys.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt();
        let load = ContactLoad {
            fence_x_m: xf,
            contact_y_m: y,
            force_x_n: fx,
            force_y_n: 0.0,
        };
        let noise = SensorResolution {
            force_n: sf,
            torque_nm: sm,
        };
        let predicted = contact_noise_std_m(&load, &noise).unwrap();
        assert!(
            (std / predicted - 1.0).abs() < 0.05,
            "measured {std}, eq. 6 {predicted}"
        );
        assert!((mean - y).abs() < 4.0 * std / (n as f64).sqrt() + 1e-3 * std);
        assert!(std <= contact_uncertainty_m(&load, &noise).unwrap());
    }
}
