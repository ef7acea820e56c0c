//! The live path over loopback: the stand-in device replays a noisy synthetic push, the client
//! reads it, the segmenter observes it. Clean, the observation is that of the trace itself as
//! the device sends it (counts, times from ft_sequence); with lost, duplicated, reordered and
//! truncated packets the direction survives and the counts match what the device did; bad
//! requests, a silent device and a closed port give errors, not panics.

use std::net::{SocketAddr, UdpSocket};
use std::time::{Duration, Instant};

use fo_netft::{
    Calibration, ClientConfig, DeviceStats, Faults, LivePush, LiveSensor, NetFtClient, NetFtError,
    RdtError, SequenceTracker, StandIn, StandInConfig,
};
use fo_sense::{FtSensor, Rotation, SegmentConfig, SenseConfig, WrenchSample, observe};

const RATE_HZ: f64 = 1000.0;
const XF_M: f64 = -0.05;

fn loopback() -> SocketAddr {
    "127.0.0.1:0".parse().expect("an address")
}

/// SplitMix64 with a sum-of-uniforms normal: the test's noise, the same on every run.
struct Noise(u64);

impl Noise {
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    fn normal(&mut self) -> f64 {
        (0..12).map(|_| self.uniform()).sum::<f64>() - 6.0
    }
}

const FORCE_NOISE_N: f64 = 0.01;
const TORQUE_NOISE_NM: f64 = 0.0002;

/// One push at 1 kHz on a frictionless fence at x_f = −50 mm: 0.2 s unloaded; a vertex at
/// −12 mm pressing with 0.8 N and slipping 2 mm/s for 0.6 s; the edge lands with a jump of
/// `jump_m` and presses with 1.1 N for 0.4 s; 0.1 s unloaded. m_z = x_f·f_y − y·f_x, f_y = 0,
/// noise on every channel.
fn trace(jump_m: f64, seed: u64) -> Vec<WrenchSample> {
    let mut noise = Noise(seed);
    (0..1300)
        .map(|i| {
            let t = f64::from(i) / RATE_HZ;
            let (y, fx) = match i {
                0..200 => (0.0, 0.0),
                200..800 => (-0.012 + 0.002 * (t - 0.2), 0.8),
                800..1200 => (-0.012 + 0.0012 + jump_m, 1.1),
                _ => (0.0, 0.0),
            };
            let mut s = WrenchSample::planar(t, fx, 0.0, -y * fx);
            s.force_n.x += FORCE_NOISE_N * noise.normal();
            s.force_n.y += FORCE_NOISE_N * noise.normal();
            s.torque_nm.z += TORQUE_NOISE_NM * noise.normal();
            s
        })
        .collect()
}

fn sense() -> SenseConfig {
    SenseConfig::for_sensor(
        FtSensor::default()
            .with_fence_sensor_x_m(XF_M)
            .with_sample_rate_hz(RATE_HZ)
            .with_noise(FORCE_NOISE_N, TORQUE_NOISE_NM),
    )
}

fn client_config() -> ClientConfig {
    ClientConfig {
        timeout_s: 0.5,
        ft_sequence_rate_hz: RATE_HZ,
        ..ClientConfig::default()
    }
}

/// The trace as the device sends it: each sample rounded to counts, dated k / rate.
fn as_sent(samples: &[WrenchSample], cal: &Calibration) -> Vec<WrenchSample> {
    samples
        .iter()
        .enumerate()
        .map(|(k, s)| {
            let counts = cal.counts(s).expect("encodable");
            cal.sample(k as f64 / RATE_HZ, &counts)
        })
        .collect()
}

/// Streams `count` records from a fresh stand-in and collects every push until the device
/// falls silent after the stream; the client's counts and the device's stats.
fn stream(
    samples: &[WrenchSample],
    config: StandInConfig,
    count: u32,
) -> (Vec<LivePush>, SequenceTracker, DeviceStats) {
    let device = StandIn::bind(loopback(), samples, config)
        .expect("binds")
        .spawn();
    let mut client = NetFtClient::connect(device.addr(), &client_config()).expect("connects");
    client.start(count).expect("starts");
    let mut live = LiveSensor::new(client, &SegmentConfig::for_sense(sense())).expect("config");
    let mut pushes = Vec::new();
    let deadline = Instant::now() + Duration::from_secs(20);
    loop {
        match live.poll() {
            Ok(polled) => pushes.extend(polled.push),
            Err(NetFtError::Silent { .. }) => break,
            Err(e) => panic!("{e}"),
        }
        assert!(Instant::now() < deadline, "the stream did not end");
    }
    pushes.extend(live.finish());
    let tracker = live.client().tracker().clone();
    drop(live);
    (pushes, tracker, device.stop().expect("stops"))
}

#[test]
fn a_clean_stream_gives_the_observation_of_the_trace_as_sent() {
    let samples = trace(0.02, 1);
    let config = StandInConfig {
        rate_hz: RATE_HZ,
        speed: 4.0,
        ..StandInConfig::default()
    };
    let count = samples.len() as u32 + 400;
    let (pushes, tracker, stats) = stream(&samples, config, count);
    let counts = tracker.counts();
    assert!(counts.is_clean(), "{counts}");
    assert_eq!(counts.samples, u64::from(count));
    assert_eq!(tracker.first_rdt_sequence(), Some(1));
    assert_eq!(tracker.newest_rdt_sequence(), Some(count));
    assert_eq!(stats.records, u64::from(count));

    let reference = observe(&as_sent(&samples, &config.calibration), &sense()).expect("config");
    assert_eq!(pushes.len(), 1);
    let push = &pushes[0];
    assert!(push.push.complete);
    assert_eq!(push.push.observation, reference);
    assert!(push.packets.is_clean());
    // The trace itself, before counts and re-timing: the same reading within a count.
    let raw = observe(&samples, &sense()).expect("config");
    assert_eq!(raw.direction, Some(Rotation::Cw));
    assert_eq!(push.push.observation.direction, raw.direction);
    assert_eq!(push.push.observation.steps.len(), raw.steps.len());
    let close = |a: Option<f64>, b: Option<f64>| {
        a.zip(b)
            .is_some_and(|(a, b)| (a - b).abs() <= 1.0 / config.calibration.counts_per_force)
    };
    assert!(close(
        push.push.observation.force_before_step_n,
        raw.force_before_step_n
    ));
    assert!(close(
        push.push.observation.force_after_n,
        raw.force_after_n
    ));
    // Contact began at 0.2 s.
    assert!((push.push.start_t_s - 0.2).abs() < 0.01, "{:?}", push.push);
}

#[test]
fn faults_are_counted_as_the_device_made_them_and_the_direction_survives() {
    let samples = trace(-0.02, 2);
    let faults = Faults {
        drop: 0.05,
        duplicate: 0.03,
        reorder: 0.03,
        short: 0.01,
        bad_status: 0.01,
        seed: 7,
    };
    let config = StandInConfig {
        rate_hz: RATE_HZ,
        speed: 4.0,
        faults,
        ..StandInConfig::default()
    };
    let count = samples.len() as u32 + 400;
    let (pushes, tracker, stats) = stream(&samples, config, count);
    let c = *tracker.counts();
    // Every kind of fault happened.
    assert!(
        stats.dropped > 0 && stats.duplicated > 0 && stats.reordered > 0,
        "{stats:?}"
    );
    assert!(stats.short > 0 && stats.bad_status > 0, "{stats:?}");
    // Every record the device made is accounted for by the client: lost (a gap it saw, or
    // after the newest it received), passed on, or dropped as late; a truncated one is
    // malformed and lost. (The device's first record arrived first, so none was lost before
    // the client's origin.)
    assert_eq!(tracker.first_rdt_sequence(), Some(1));
    let newest = u64::from(tracker.newest_rdt_sequence().expect("records"));
    let trailing = u64::from(count) - newest;
    assert_eq!(c.lost + trailing, stats.dropped + stats.short, "{c}");
    assert_eq!(c.duplicated, stats.duplicated, "{c}");
    assert_eq!(c.reordered, stats.reordered, "{c}");
    assert_eq!(c.malformed, stats.short, "{c}");
    assert_eq!(c.first_malformed_len, Some(fo_netft::device::SHORT_LEN));
    assert_eq!(c.stale, 0);
    assert_eq!(
        c.samples + c.reordered + c.lost + trailing,
        u64::from(count)
    );
    assert!(
        c.status_errors > 0 && c.status_errors <= stats.bad_status,
        "{c}"
    );
    assert_eq!(c.first_bad_status, Some(fo_netft::device::BAD_STATUS));

    assert_eq!(pushes.len(), 1, "{pushes:?}");
    let push = &pushes[0];
    assert_eq!(push.push.observation.direction, Some(Rotation::Ccw));
    assert!(!push.packets.is_clean());
    assert!(push.packets.lost > 0 && push.packets.lost <= c.lost);
    let raw = observe(&samples, &sense()).expect("config");
    let (live, raw) = (
        push.push.observation.force_before_step_n.expect("a force"),
        raw.force_before_step_n.expect("a force"),
    );
    assert!((live - raw).abs() < 0.03, "{live} vs {raw}");
}

#[test]
fn repeats_give_one_push_each_and_ft_sequence_wraps() {
    let samples = trace(0.02, 3);
    let config = StandInConfig {
        rate_hz: RATE_HZ,
        speed: 8.0,
        repeat_gap_s: Some(0.5),
        // The device's sample counter wraps during the first push.
        ft_sequence_start: u32::MAX - 500,
        ..StandInConfig::default()
    };
    let count = 3 * (samples.len() as u32 + 500);
    let (pushes, tracker, _) = stream(&samples, config, count);
    let counts = tracker.counts();
    assert!(counts.is_clean(), "{counts}");
    assert_eq!(pushes.len(), 3, "{pushes:?}");
    let period_s = (samples.len() + 500) as f64 / RATE_HZ;
    for (k, p) in pushes.iter().enumerate() {
        assert_eq!(p.push.index, k + 1);
        assert_eq!(p.push.observation.direction, Some(Rotation::Cw));
        assert_eq!(p.push.observation.steps.len(), 1);
        let t = p.push.observation.steps[0].t_s - k as f64 * period_s;
        let t0 = pushes[0].push.observation.steps[0].t_s;
        assert!(
            (t - t0).abs() < 1e-9,
            "push {k}: step at {t} s, first at {t0} s"
        );
    }
}

#[test]
fn tare_subtracts_the_reading_before_the_stream() {
    let mut samples = trace(0.02, 4);
    for s in &mut samples {
        s.force_n.z += 2.5;
        s.torque_nm.x -= 0.1;
    }
    let config = StandInConfig {
        rate_hz: RATE_HZ,
        speed: 8.0,
        ..StandInConfig::default()
    };
    let device = StandIn::bind(loopback(), &samples, config)
        .expect("binds")
        .spawn();
    let mut client = NetFtClient::connect(device.addr(), &client_config()).expect("connects");
    client.tare().expect("tares");
    client.start(300).expect("starts");
    let cal = config.calibration;
    let first = cal.counts(&samples[0]).expect("encodable");
    let mut k = 0;
    let deadline = Instant::now() + Duration::from_secs(10);
    while k < 300 {
        assert!(Instant::now() < deadline);
        let Some(s) = client.next_sample().expect("streams") else {
            continue;
        };
        let counts = cal.counts(&samples[k]).expect("encodable");
        let want: Vec<i32> = counts.iter().zip(first).map(|(c, f)| c - f).collect();
        assert_eq!(
            cal.counts(&s).expect("encodable").to_vec(),
            want,
            "sample {k}"
        );
        k += 1;
    }
    assert_eq!(device.stop().expect("stops").biases, 1);
}

#[test]
fn malformed_requests_are_counted_and_the_device_serves_on() {
    let samples = trace(0.02, 5);
    let device = StandIn::bind(loopback(), &samples, StandInConfig::default())
        .expect("binds")
        .spawn();
    let raw = UdpSocket::bind(loopback()).expect("binds");
    for bad in [
        &[0x43, 0x21, 0, 2, 0, 0, 0, 0][..],
        &[0x12, 0x34, 0, 2][..],
        &[0x12, 0x34, 0, 7, 0, 0, 0, 0][..],
        &[0u8; 40][..],
    ] {
        raw.send_to(bad, device.addr()).expect("sends");
    }
    let mut client = NetFtClient::connect(device.addr(), &client_config()).expect("connects");
    client.start(10).expect("starts");
    let mut got = 0;
    let deadline = Instant::now() + Duration::from_secs(10);
    while got < 10 {
        assert!(Instant::now() < deadline);
        got += usize::from(client.next_sample().expect("streams").is_some());
    }
    let stats = device.stop().expect("stops");
    assert_eq!(stats.malformed_requests, 4);
    assert_eq!(stats.requests, 5);
    assert_eq!(
        stats.first_malformed,
        Some(RdtError::WrongHeader { found: 0x4321 })
    );
    assert_eq!(stats.starts, 1);
}

#[test]
fn a_device_that_never_answers_is_silent_after_the_timeout() {
    let mute = UdpSocket::bind(loopback()).expect("binds");
    let addr = mute.local_addr().expect("an address");
    let config = ClientConfig {
        timeout_s: 0.3,
        ..client_config()
    };
    let mut client = NetFtClient::connect(addr, &config).expect("connects");
    client.start(0).expect("starts");
    let started = Instant::now();
    let err = loop {
        match client.next_sample() {
            Ok(None) => {}
            Ok(Some(_)) => panic!("a sample from nowhere"),
            Err(e) => break e,
        }
    };
    let waited = started.elapsed().as_secs_f64();
    assert!((0.3..1.5).contains(&waited), "{waited} s");
    assert!(
        matches!(err, NetFtError::Silent { addr: a, timeout_s, malformed: 0 } if a == addr && timeout_s == 0.3),
        "{err}"
    );
    assert_eq!(
        err.to_string(),
        format!("no answer from {addr} within 0.3 s")
    );
    // The device received the start request.
    let mut buf = [0u8; 16];
    let (len, _) = mute.recv_from(&mut buf).expect("the request");
    assert_eq!(&buf[..len], &fo_netft::Request::start(0).encode());
}

#[test]
fn a_device_that_sends_only_garbage_is_silent_with_the_garbage_counted() {
    let liar = UdpSocket::bind(loopback()).expect("binds");
    let addr = liar.local_addr().expect("an address");
    let config = ClientConfig {
        timeout_s: 0.3,
        poll_s: 0.02,
        ..client_config()
    };
    let mut client = NetFtClient::connect(addr, &config).expect("connects");
    client.start(0).expect("starts");
    let mut buf = [0u8; 16];
    let (_, peer) = liar.recv_from(&mut buf).expect("the request");
    let started = Instant::now();
    let err = loop {
        liar.send_to(&[0xAB; 12], peer).expect("sends");
        match client.next_sample() {
            Ok(None) => {}
            Ok(Some(_)) => panic!("garbage passed on"),
            Err(e) => break e,
        }
        assert!(started.elapsed() < Duration::from_secs(5));
    };
    assert!(
        matches!(err, NetFtError::Silent { malformed, .. } if malformed > 0),
        "{err}"
    );
    assert!(client.counts().malformed > 0);
    assert_eq!(client.counts().first_malformed_len, Some(12));
    assert_eq!(client.counts().samples, 0);
}

#[cfg(target_os = "linux")]
#[test]
fn a_closed_port_is_refused() {
    let addr = {
        let s = UdpSocket::bind(loopback()).expect("binds");
        s.local_addr().expect("an address")
    };
    let mut client = NetFtClient::connect(addr, &client_config()).expect("connects");
    client.start(0).expect("the first send goes out");
    let err = loop {
        match client.next_sample() {
            Ok(None) => {}
            Ok(Some(_)) => panic!("a sample from nowhere"),
            Err(e) => break e,
        }
    };
    assert!(
        matches!(err, NetFtError::Refused { addr: a } if a == addr),
        "{err}"
    );
}
