//! The window the force before the final step is read on ([`PushObserver::force_before_window_s`]):
//! it lies before the landing, and the force reported is the mean f_x of exactly its samples.

use fo_sense::{PushObserver, SenseConfig, WrenchSample};

/// A push at 1 kHz: contact at y = −10 mm with f_x rising 2 mN per sample (so that the mean
/// tells which samples were averaged), then at sample `landing` the edge lands and the contact
/// jumps to y = +5 mm with f_x = 1.5 N.
fn push(landing: usize) -> Vec<WrenchSample> {
    (0..400)
        .map(|i| {
            let (y, fx) = if i < landing {
                (-0.010, 1.0 + 0.002 * i as f64)
            } else {
                (0.005, 1.5)
            };
            WrenchSample::planar(i as f64 / 1000.0, fx, 0.0, -y * fx)
        })
        .collect()
}

#[test]
fn the_force_is_the_mean_of_the_window_before_the_landing() {
    let samples = push(200);
    let mut observer = PushObserver::new(&SenseConfig::default()).expect("config");
    for s in &samples {
        observer.push(s);
    }
    let obs = observer.observation();
    let force = obs.force_before_step_n.expect("a force before the step");
    let [t0, t1] = observer.force_before_window_s().expect("its window");
    assert!(t0 <= t1, "{t0} > {t1}");
    // Before the landing (sample 200 at t = 0.2 s) and before the step's time.
    assert!(t1 < 0.2, "window ends at {t1} s");
    assert!(t1 < obs.steps[0].t_s);
    let inside: Vec<f64> = samples
        .iter()
        .filter(|s| s.t_s >= t0 - 1e-12 && s.t_s <= t1 + 1e-12)
        .map(|s| s.force_n.x)
        .collect();
    assert!(!inside.is_empty());
    let mean = inside.iter().sum::<f64>() / inside.len() as f64;
    assert!((mean - force).abs() < 1e-9, "mean {mean} vs force {force}");
}

#[test]
fn no_step_no_window() {
    // The contact never jumps: no step, no force before it, no window.
    let samples: Vec<WrenchSample> = (0..300)
        .map(|i| WrenchSample::planar(i as f64 / 1000.0, 1.2, 0.0, 0.010 * 1.2))
        .collect();
    let mut observer = PushObserver::new(&SenseConfig::default()).expect("config");
    for s in &samples {
        observer.push(s);
    }
    assert_eq!(observer.observation().force_before_step_n, None);
    assert_eq!(observer.force_before_window_s(), None);
}
