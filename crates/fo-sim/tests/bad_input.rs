//! Bad input gets a clear, typed error naming what is wrong: a facing angle that is not finite,
//! a belt that does not move, a time step out of range.

use fo_geom::Part;
use fo_sim::{ConveyorSim, Pusher, SimConfig, SimError};

fn block() -> Part {
    Part::from_path(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../parts/block-40x20.toml"
    ))
    .expect("block part")
}

#[test]
fn non_finite_facing_angle_is_refused() {
    let pusher =
        Pusher::new(&fo_geom::Mechanics::new(&block()), &SimConfig::default()).expect("pusher");
    for phi in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let err = pusher.push(phi).unwrap_err();
        assert!(matches!(err, SimError::NonFiniteFacing(_)), "{err:?}");
        assert!(err.to_string().contains("not finite"), "{err}");
    }
    assert!(matches!(
        ConveyorSim::new(
            &fo_geom::Mechanics::new(&block()),
            &SimConfig::default(),
            f64::NAN
        ),
        Err(SimError::NonFiniteFacing(_))
    ));
}

#[test]
fn zero_belt_speed_is_refused() {
    let err = Pusher::new(
        &fo_geom::Mechanics::new(&block()),
        &SimConfig::default().belt_speed_m_s(0.0),
    )
    .unwrap_err();
    assert!(
        matches!(
            err,
            SimError::InvalidConfig {
                field: "belt_speed_m_s",
                ..
            }
        ),
        "{err:?}"
    );
    assert_eq!(
        err.to_string(),
        "belt_speed_m_s = 0: must be a positive finite number"
    );
}

#[test]
fn time_step_out_of_range_is_refused() {
    for dt in [1.0 / 60.0, 0.0, -1e-3, 1e-6, f64::NAN] {
        let err = Pusher::new(
            &fo_geom::Mechanics::new(&block()),
            &SimConfig::default().time_step_s(dt),
        )
        .unwrap_err();
        assert!(
            matches!(
                err,
                SimError::InvalidConfig {
                    field: "time_step_s",
                    ..
                }
            ),
            "{dt}: {err:?}"
        );
        assert!(
            err.to_string().contains("between 1e-5 and 0.005 s"),
            "{err}"
        );
    }
}
