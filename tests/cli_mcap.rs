//! `fo sim --mcap`, `fo push --mcap` and `fo sense LOG.mcap` run as processes: the log read
//! back with the `mcap` crate's own reader, `fo sense` on it against the log's push events,
//! logs cut short, Ctrl-C, and files that are not what `fo sense` needs.

use std::collections::BTreeMap;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Duration;

use fo::mcap::{
    Durability, EventDirection, Header, LogWriter, PushEvent, RosDecode, WrenchStamped,
};
use serde_json::Value;

mod common;

use common::{TempDir, fo, part, stderr};

/// Every message of the log by topic, with the mcap crate's reader.
fn messages(path: &str) -> BTreeMap<String, Vec<(u64, Vec<u8>)>> {
    let bytes = std::fs::read(path).expect("the log");
    let mut out: BTreeMap<String, Vec<(u64, Vec<u8>)>> = BTreeMap::new();
    for m in mcap::MessageStream::new(&bytes).expect("an MCAP file") {
        let m = m.expect("a whole message");
        out.entry(m.channel.topic.clone())
            .or_default()
            .push((m.log_time, m.data.into_owned()));
    }
    out
}

fn events(path: &str) -> Vec<PushEvent> {
    messages(path)["/fo/push"]
        .iter()
        .map(|(_, d)| PushEvent::from_cdr(d).expect("a PushEvent"))
        .collect()
}

fn sense_json(path: &str) -> Vec<Value> {
    let o = fo(&["sense", path, "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).expect("JSON");
    v.as_array().expect("an array of pushes").clone()
}

fn direction_str(d: EventDirection) -> Value {
    match d {
        EventDirection::None => Value::Null,
        EventDirection::Cw => "cw".into(),
        EventDirection::Ccw => "ccw".into(),
    }
}

#[test]
fn fo_sense_reads_a_sim_log_push_by_push_as_the_cell_did() {
    let dir = TempDir::new("sim");
    // The paper cell: sensor noise and resolution, rotation errors, jerks and pick failures;
    // a force plan, so the readings carry forces.
    let log = dir.path("hammer.mcap");
    let o = fo(&[
        "sim",
        &part("hammer"),
        "--sensor",
        "force",
        "--cell",
        "paper",
        "--trials",
        "6",
        "--seed",
        "4",
        "--mcap",
        &log,
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let report: Value = serde_json::from_slice(&o.stdout).expect("JSON");
    let all = messages(&log);
    for (topic, n) in [("/tf_static", 1), ("/fo/scene", 1)] {
        assert_eq!(all[topic].len(), n, "{topic}");
    }
    let pushes_in_report: usize = report["runs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["pushes"].as_array().unwrap().len())
        .sum();
    let logged = events(&log);
    assert_eq!(logged.len(), pushes_in_report);
    // Time runs forward over the whole log; poses at 100 Hz while the part moves.
    for msgs in all.values() {
        assert!(msgs.windows(2).all(|w| w[0].0 <= w[1].0));
    }
    let poses = all["/fo/part_pose"].len() as f64;
    let sim_time: f64 = report["sim_time_s"].as_f64().unwrap();
    assert!(poses / sim_time >= 50.0, "{poses} poses in {sim_time} s");
    assert_eq!(all["/tf"].len(), all["/fo/part_pose"].len());
    // The pushes that were simulated (not a failed pick), as fo sense reads them.
    let simulated: Vec<&PushEvent> = logged.iter().filter(|e| e.true_state >= 0).collect();
    let read = sense_json(&log);
    assert_eq!(read.len(), simulated.len());
    for (e, r) in simulated.iter().zip(&read) {
        let what = format!("trial {} push {}: {r}", e.trial, e.push);
        let anomalies = r["anomalies"].as_array().unwrap();
        assert_eq!(anomalies.len(), e.anomalies.len(), "{what}");
        if e.direction != EventDirection::None || anomalies.is_empty() {
            assert_eq!(r["direction"], direction_str(e.direction), "{what}");
        }
        if e.force_n.is_finite() {
            let f = r["force_before_step_n"].as_f64().expect("a force");
            assert!(
                (f - e.force_n).abs() < 1e-12,
                "{what}: {f} vs {}",
                e.force_n
            );
        }
    }
    // --mcap-trials: only the first trials go into the log.
    let short = dir.path("short.mcap");
    let o = fo(&[
        "sim",
        &part("hammer"),
        "--sensor",
        "direction",
        "--trials",
        "5",
        "--mcap",
        &short,
        "--mcap-trials",
        "2",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let trials: Vec<u32> = events(&short).iter().map(|e| e.trial).collect();
    assert!(
        !trials.is_empty() && trials.iter().all(|&t| t < 2),
        "{trials:?}"
    );
    assert!(trials.contains(&1));
}

#[test]
fn a_push_log_reads_as_the_push_and_a_cut_log_is_read_to_its_last_chunk() {
    let dir = TempDir::new("push");
    let log = dir.path("push.mcap");
    let csv = dir.path("push.csv");
    let o = fo(&[
        "push",
        &part("l-bracket"),
        "--facing-deg",
        "30",
        "--mcap",
        &log,
        "--trace",
        &csv,
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let push: Value = serde_json::from_slice(&o.stdout).expect("JSON");
    let read = sense_json(&log);
    assert_eq!(read.len(), 1);
    // fo writes a push once it is over: its log ends with the push, not during it.
    assert_eq!(read[0]["complete"], true);
    assert_eq!(read[0]["direction"], push["direction_sensed"]);
    assert_eq!(
        read[0]["force_before_step_n"],
        push["sensed_force_before_step_n"]
    );
    let wrench = &messages(&log)["/fo/wrench"];
    assert_eq!(wrench.len() as u64, push["samples"].as_u64().unwrap());
    // Every sample as the trace has it (shortest round-trip decimals), bit for bit, stamped
    // from the log's epoch.
    let rows: Vec<Vec<f64>> = std::fs::read_to_string(&csv)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("t_s"))
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), wrench.len());
    let epoch = 1_767_225_600_000_000_000u64;
    for (row, (log_time, data)) in rows.iter().zip(wrench) {
        let m = WrenchStamped::from_cdr(data).unwrap();
        let values = [
            m.force_n.x,
            m.force_n.y,
            m.force_n.z,
            m.torque_nm.x,
            m.torque_nm.y,
            m.torque_nm.z,
        ];
        for (a, b) in values.iter().zip(&row[1..]) {
            assert_eq!(a.to_bits(), b.to_bits());
        }
        assert_eq!(*log_time, epoch + (row[0] * 1e9).round() as u64);
        assert_eq!(m.header.stamp.to_ns(), Some(*log_time));
        assert_eq!(m.header.frame_id, "ft_sensor");
    }
    // fo show draws the log's push as it draws a trace.
    let svg = dir.path("push.svg");
    let o = fo(&["show", &log, "-o", &svg]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&svg).unwrap();
    let doc = roxmltree::Document::parse(&text).expect("XML");
    assert_eq!(doc.root_element().tag_name().name(), "svg");
    assert!(text.contains("Push 1 of push.mcap"), "the title");
    let o = fo(&["show", &log, "--push", "2"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("--push 2: "), "{}", stderr(&o));
    assert!(stderr(&o).contains(" has 1 push\n"), "{}", stderr(&o));
    // Cut in the middle of the summary: every sample is still there, with a warning.
    let bytes = std::fs::read(&log).unwrap();
    let cut = dir.path("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() - 40]).unwrap();
    let o = fo(&["sense", &cut, "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("cut short"), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v.as_array().unwrap().len(), 1);
    // Cut inside the only chunk: no sample is complete, and fo says what it found.
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let o = fo(&["sense", &cut]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("cut short before its first complete chunk"),
        "{err}"
    );
}

fn write_log(path: &str, topic: &str, values: &[f64]) {
    let mut log = LogWriter::create(path).unwrap();
    let w = log
        .channel::<WrenchStamped>(topic, Durability::Volatile)
        .unwrap();
    for (i, &fx) in values.iter().enumerate() {
        let ns = 1_000_000 * i as u64;
        let m = WrenchStamped {
            header: Header::at_ns(ns + 1, "sensor"),
            force_n: nalgebra::Vector3::new(fx, 0.0, 0.0),
            torque_nm: nalgebra::Vector3::zeros(),
        };
        log.write(&w, ns + 1, &m).unwrap();
    }
    log.finish().unwrap();
}

#[test]
fn a_foreign_recording_needs_the_fence_and_bad_files_get_one_line() {
    let dir = TempDir::new("bad");
    let one_line = |args: &[&str], want: &str| {
        let o = fo(args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: {err} lacks {want}");
    };
    // A recording of another cell: its own topic name, no fo metadata.
    let rec = dir.path("rosbag.mcap");
    write_log(&rec, "/ati/ft_sensor/wrench", &[0.0; 50]);
    one_line(&["sense", &rec], "give --fence-x-mm");
    let o = fo(&["sense", &rec, "--fence-x-mm", "-50"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("topic /ati/ft_sensor/wrench, 1000 Hz"),
        "{text}"
    );
    assert!(text.contains("no push"), "{text}");
    one_line(
        &["sense", &rec, "--fence-x-mm", "-50", "--topic", "/wrench"],
        "no topic /wrench (topics: /ati/ft_sensor/wrench [geometry_msgs/msg/WrenchStamped])",
    );
    // A NaN in the stream.
    let nan = dir.path("nan.mcap");
    write_log(&nan, "/w", &[0.0, 1.0, f64::NAN, 1.0]);
    one_line(
        &["sense", &nan, "--fence-x-mm", "-50", "--rate-hz", "1000"],
        "message 3",
    );
    // Not an MCAP file, though named so; a log without WrenchStamped.
    let fake = dir.path("fake.mcap");
    std::fs::write(&fake, "t_s,fx_n\n0,1\n").unwrap();
    one_line(&["sense", &fake], "not an MCAP file");
    let events = dir.path("events.mcap");
    let mut log = LogWriter::create(&events).unwrap();
    let c = log
        .channel::<PushEvent>("/fo/push", Durability::Volatile)
        .unwrap();
    log.write(&c, 1, &PushEvent::default()).unwrap();
    log.finish().unwrap();
    one_line(
        &["sense", &events],
        "no geometry_msgs/msg/WrenchStamped topic",
    );
    // --topic on a CSV trace; --mcap-trials without --mcap (a usage error).
    let csv = dir.path("t.csv");
    std::fs::write(
        &csv,
        "t_s,fx_n,fy_n,fz_n,tx_nm,ty_nm,tz_nm\n0,0,0,0,0,0,0\n",
    )
    .unwrap();
    one_line(
        &["sense", &csv, "--topic", "/w"],
        "--topic: only for an MCAP log",
    );
    let o = fo(&[
        "sim",
        &part("hammer"),
        "--sensor",
        "direction",
        "--mcap-trials",
        "2",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let o = fo(&[
        "push",
        &part("hammer"),
        "--facing-deg",
        "10",
        "--mcap",
        "/no/such/dir/x.mcap",
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("--mcap /no/such/dir/x.mcap"),
        "{}",
        stderr(&o)
    );
}

#[cfg(unix)]
#[test]
fn ctrl_c_stops_fo_sim_with_a_whole_log_and_report() {
    let dir = TempDir::new("ctrl-c");
    let log = dir.path("long.mcap");
    let child = Command::new(env!("CARGO_BIN_EXE_fo"))
        .args([
            "sim",
            &part("hammer"),
            "--sensor",
            "direction",
            "--trials",
            "100000",
            "--mcap",
            &log,
            "--mcap-trials",
            "50",
            "--json",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("fo sim runs");
    std::thread::sleep(Duration::from_millis(1500));
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(kill.success());
    let o = child.wait_with_output().expect("waits");
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    assert!(stderr(&o).contains("interrupted after"), "{}", stderr(&o));
    let report: Value = serde_json::from_slice(&o.stdout).expect("the report");
    assert_eq!(report["stopped"], true);
    let trials = report["trials"].as_u64().unwrap();
    assert!(trials > 0 && trials < 100_000, "{trials}");
    assert_eq!(report["runs"].as_array().unwrap().len() as u64, trials);
    // A whole file, with its summary.
    let bytes = std::fs::read(&log).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().expect("a summary");
    assert!(summary.stats.is_some());
    assert!(Path::new(&log).exists());
}

#[test]
fn outputs_never_replace_inputs() {
    let dir = TempDir::new("clobber");
    let copy = dir.path("hammer.toml");
    std::fs::copy(part("hammer"), &copy).unwrap();
    let refused = |args: &[&str], want: &str| {
        let o = fo(args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: {err}");
    };
    refused(
        &[
            "sim",
            &copy,
            "--sensor",
            "direction",
            "--trials",
            "1",
            "--mcap",
            &copy,
        ],
        "--mcap",
    );
    let same = dir.path("t.x");
    refused(
        &[
            "push",
            &copy,
            "--facing-deg",
            "10",
            "--trace",
            &same,
            "--mcap",
            &same,
        ],
        "--mcap",
    );
    let log = dir.path("p.mcap");
    let o = fo(&["push", &copy, "--facing-deg", "10", "--mcap", &log]);
    assert!(o.status.success(), "{}", stderr(&o));
    refused(&["show", &log, "-o", &log], "refusing to overwrite");
    // All still what they were.
    assert_eq!(
        std::fs::read_to_string(&copy).unwrap(),
        std::fs::read_to_string(part("hammer")).unwrap()
    );
    assert!(fo(&["sense", &log]).status.success());
}
