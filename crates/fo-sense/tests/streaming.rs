//! Streaming equals batch: feeding samples one at a time gives on the way the observation of
//! the samples so far, and at the end that of the whole trace; a trace written to CSV and read
//! back, whole or streamed, gives the same observation again.

mod support;

use fo_sense::{PushObserver, observe, trace};
use support::synth::{
    Bench, Rng, Scenario, SensorModel, Spike, facing_clear_of_events, shipped_parts,
};

#[test]
fn streaming_equals_batch_on_noisy_pushes_of_shipped_parts() {
    let mut rng = Rng::new(99);
    let mut checked = 0;
    for part in shipped_parts().iter().take(8) {
        let bench = Bench::new(part, 2.2);
        for _ in 0..3 {
            let phi0 = facing_clear_of_events(&bench.model, 5f64.to_radians(), &mut rng);
            let sc = Scenario {
                spike: Some(Spike {
                    factor: 2.0,
                    tau_s: 0.003,
                    overshoot: 0.2,
                }),
                ..Scenario::new(phi0)
            };
            let sensor = SensorModel {
                force_noise_n: 0.03,
                torque_noise_nm: 0.001,
                force_count_n: 0.04,
                ..SensorModel::ideal()
            };
            let (samples, _) = bench.push(&sc, &sensor, &mut rng);
            let config = support::config_for(&sensor, &sc);
            let batch = observe(&samples, &config).unwrap();

            let mut observer = PushObserver::new(&config).unwrap();
            for (i, s) in samples.iter().enumerate() {
                observer.push(s);
                if i % 97 == 0 {
                    // The observation on the way is that of the samples so far.
                    assert_eq!(
                        observer.observation(),
                        observe(&samples[..=i], &config).unwrap()
                    );
                }
            }
            assert_eq!(observer.observation(), batch);
            // The trace streamed from CSV, never held whole, gives it again.
            let mut csv = Vec::new();
            trace::write_csv(&mut csv, &samples).unwrap();
            let mut streamed = PushObserver::new(&config).unwrap();
            for s in trace::TraceReader::new(csv.as_slice()).unwrap() {
                streamed.push(&s.unwrap());
            }
            assert_eq!(streamed.observation(), batch);

            let mut csv = Vec::new();
            trace::write_csv(&mut csv, &samples).unwrap();
            let back = trace::read_csv(csv.as_slice()).unwrap();
            assert_eq!(observe(&back, &config).unwrap(), batch);
            checked += 1;
        }
    }
    assert!(checked >= 12);
}
