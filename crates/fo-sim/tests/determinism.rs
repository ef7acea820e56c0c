//! Determinism: a seeded push replays bit for bit. A digest of the decoded wrench stream is
//! compared between two runs; a mismatch means hidden state or randomness crept into the
//! simulation (an unseeded generator, a hash-map iteration order, a thread-dependent sum) or the
//! physics backend stopped being deterministic, and recorded traces would no longer replay.

use fo_geom::Part;
use fo_sim::{Pusher, SimConfig, WrenchSample};

/// FNV-1a over the bit patterns of every sample's time and six components.
fn digest(samples: &[WrenchSample]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for s in samples {
        for x in [
            s.t_s,
            s.force_n.x,
            s.force_n.y,
            s.force_n.z,
            s.torque_nm.x,
            s.torque_nm.y,
            s.torque_nm.z,
        ] {
            for b in x.to_bits().to_le_bytes() {
                h ^= u64::from(b);
                h = h.wrapping_mul(0x0100_0000_01b3);
            }
        }
    }
    h
}

#[test]
fn a_seeded_push_replays_bit_for_bit() {
    let part = Part::from_path(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../parts/triangle-right-30x40.toml"
    ))
    .expect("part");
    let pusher =
        Pusher::new(&fo_geom::Mechanics::new(&part), &SimConfig::default()).expect("pusher");
    let a = pusher.push_seeded(1.0, 7).expect("first run");
    let b = pusher.push_seeded(1.0, 7).expect("second run");
    assert!(!a.samples.is_empty());
    assert_eq!(
        digest(&a.samples),
        digest(&b.samples),
        "same seed, different wrench stream"
    );
    assert_eq!(a.final_state, b.final_state);
    assert_eq!(
        a.force_before_step_n.map(f64::to_bits),
        b.force_before_step_n.map(f64::to_bits)
    );
    // The seed reaches the noise: another seed gives another stream of the same push.
    let c = pusher.push_seeded(1.0, 8).expect("other seed");
    assert_ne!(digest(&a.samples), digest(&c.samples));
    assert_eq!(a.final_state, c.final_state);
}
