//! All proptest strategies of the fo-sense tests.

use fo_sense::WrenchSample;
use nalgebra::Vector3;
use proptest::prelude::*;

/// Any f64 a sensor or a file could deliver: ordinary values, NaN, infinities, extremes.
pub fn any_value() -> impl Strategy<Value = f64> {
    prop_oneof![
        8 => -20.0..20.0f64,
        2 => -1e-3..1e-3f64,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(0.0),
        1 => prop::num::f64::ANY,
    ]
}

/// Times that mostly advance by about a millisecond, sometimes jump back or are not finite.
pub fn time_steps() -> impl Strategy<Value = f64> {
    prop_oneof![
        12 => 0.0005..0.0015f64,
        1 => -0.01..0.0f64,
        1 => 0.01..0.5f64,
        1 => Just(f64::NAN),
    ]
}

/// A sample sequence: arbitrary wrenches at arbitrary times.
pub fn samples(max_len: usize) -> impl Strategy<Value = Vec<WrenchSample>> {
    prop::collection::vec(
        (time_steps(), prop::array::uniform6(any_value())),
        0..max_len,
    )
    .prop_map(|rows| {
        let mut t = 0.0;
        rows.into_iter()
            .map(|(dt, v)| {
                t += dt;
                // A NaN step poisons only its own sample.
                let ts = if t.is_nan() { f64::NAN } else { t };
                if t.is_nan() {
                    t = 0.0;
                }
                WrenchSample {
                    t_s: ts,
                    force_n: Vector3::new(v[0], v[1], v[2]),
                    torque_nm: Vector3::new(v[3], v[4], v[5]),
                }
            })
            .collect()
    })
}

/// Mostly-plausible pushes: a contact-location profile of random piecewise-constant levels
/// with noise-free forces, so that steps actually occur.
pub fn plausible_push() -> impl Strategy<Value = Vec<WrenchSample>> {
    prop::collection::vec((-0.05..0.05f64, 0.0..5.0f64, 5usize..200), 1..8).prop_map(|levels| {
        let mut out = Vec::new();
        let mut i = 0usize;
        for (y, fx, len) in levels {
            for _ in 0..len {
                let t = i as f64 * 1e-3;
                out.push(WrenchSample::planar(t, fx, 0.0, -y * fx));
                i += 1;
            }
        }
        out
    })
}

/// A wrench with no force along z (the paper's planar case, §7.1) and a fence offset (m):
/// f_x in [0.1, 50] N, the rest moderate.
pub fn planar_wrench_and_fence() -> impl Strategy<Value = (WrenchSample, f64)> {
    (
        0.1..50.0f64,
        -20.0..20.0f64,
        prop::array::uniform3(-2.0..2.0f64),
        -0.3..0.3f64,
    )
        .prop_map(|(fx, fy, m, xf)| {
            (
                WrenchSample {
                    t_s: 0.0,
                    force_n: Vector3::new(fx, fy, 0.0),
                    torque_nm: Vector3::from(m),
                },
                xf,
            )
        })
}
