//! `fo netft-sim` and `fo sense --netft` run as processes against each other over loopback: the
//! live observations against `fo sense` on the same trace file, with and without packet faults,
//! a recorded stream read back, Ctrl-C, and bad input (closed port, port 0, a silent device,
//! bad flags).

use std::io::{BufRead, BufReader, Read};
use std::net::UdpSocket;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;

mod common;

use common::{TempDir, fo, fo_command, stderr, stdout};

/// The simulated sensor's noise in the trace `fo push` writes for the L bracket (its `# sensor:`
/// line), given to both `fo sense` runs so that they use one sensor.
struct Noise {
    force_n: String,
    torque_nm: String,
}

/// `fo push` of the L bracket from 30° (a CW landing) written as a trace, and the same trace
/// without its sensor line: both `fo sense` runs then take the sensor from the same flags.
fn l_bracket_trace(dir: &TempDir) -> (String, Noise) {
    let with_sensor = dir.path("push.csv");
    let o = fo(&[
        "push",
        "parts/l-bracket.toml",
        "--facing-deg",
        "30",
        "--trace",
        &with_sensor,
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&with_sensor).expect("the trace");
    let (first, rest) = text.split_once('\n').expect("lines");
    let sensor: Value =
        serde_json::from_str(first.strip_prefix("# sensor:").expect("a sensor line"))
            .expect("JSON");
    let plain = dir.path("plain.csv");
    std::fs::write(&plain, rest).expect("writes");
    let noise = Noise {
        force_n: sensor["force_noise_n"].to_string(),
        torque_nm: sensor["torque_noise_nm"].to_string(),
    };
    (plain, noise)
}

/// A running `fo netft-sim` and the port it listens on.
struct Sim {
    child: Child,
    port: u16,
    first_line: String,
}

impl Sim {
    fn start(trace: &str, extra: &[&str]) -> Self {
        let mut args = vec!["netft-sim", trace, "--port", "0"];
        args.extend_from_slice(extra);
        let mut child = fo_command(&args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("fo netft-sim runs");
        let out = child.stdout.take().expect("stdout");
        let mut reader = BufReader::new(out);
        let mut first_line = String::new();
        reader.read_line(&mut first_line).expect("a line");
        let port = first_line
            .split("127.0.0.1:")
            .nth(1)
            .and_then(|rest| rest.split(':').next())
            .and_then(|p| p.parse().ok())
            .unwrap_or_else(|| panic!("no port in {first_line:?}"));
        child.stdout = Some(reader.into_inner());
        Self {
            child,
            port,
            first_line,
        }
    }

    fn addr(&self) -> String {
        format!("127.0.0.1:{}", self.port)
    }

    /// Waits for it to end (its --duration) and returns the rest of its output.
    fn finish(mut self) -> (bool, String) {
        let deadline = Instant::now() + Duration::from_secs(20);
        let status = loop {
            if let Some(status) = self.child.try_wait().expect("waits") {
                break status;
            }
            assert!(Instant::now() < deadline, "fo netft-sim did not end");
            std::thread::sleep(Duration::from_millis(20));
        };
        let mut rest = String::new();
        if let Some(mut out) = self.child.stdout.take() {
            out.read_to_string(&mut rest).expect("reads");
        }
        (status.success(), rest)
    }
}

impl Drop for Sim {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// The number after `label ` in a line of text.
fn number_after(text: &str, label: &str) -> u64 {
    text.split(&format!("{label} "))
        .nth(1)
        .and_then(|rest| rest.split(|c: char| !c.is_ascii_digit()).next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no `{label} N` in {text:?}"))
}

fn sense_flags(noise: &Noise) -> Vec<String> {
    [
        "--fence-x-mm",
        "-50",
        "--rate-hz",
        "1000",
        "--force-noise-n",
        &noise.force_n,
        "--torque-noise-nm",
        &noise.torque_nm,
    ]
    .map(str::to_owned)
    .to_vec()
}

/// `fo sense --json` on the trace file.
fn sense_file(trace: &str, noise: &Noise) -> Value {
    let mut args = vec!["sense".to_owned(), trace.to_owned(), "--json".to_owned()];
    args.extend(sense_flags(noise));
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let o = fo(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    serde_json::from_slice(&o.stdout).expect("JSON")
}

/// `fo sense --netft … --json` for `duration` seconds: its JSON lines.
fn sense_live(addr: &str, noise: &Noise, duration: &str, extra: &[&str]) -> Vec<Value> {
    let mut args = vec![
        "sense".to_owned(),
        "--netft".to_owned(),
        addr.to_owned(),
        "--json".to_owned(),
        "--duration".to_owned(),
        duration.to_owned(),
    ];
    args.extend(sense_flags(noise));
    args.extend(extra.iter().map(|s| (*s).to_owned()));
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let o = fo(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    stdout(&o)
        .lines()
        .map(|l| serde_json::from_str(l).expect("one JSON object per line"))
        .collect()
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

/// The time of the file's first sample: the live stream's time 0.
fn first_t_s(trace: &str) -> f64 {
    let text = std::fs::read_to_string(trace).expect("reads");
    let row = text.lines().nth(1).expect("a sample");
    row.split(',')
        .next()
        .and_then(|t| t.parse().ok())
        .expect("a time")
}

#[test]
fn live_observation_equals_the_trace_files() {
    let dir = TempDir::new("equal");
    let (trace, noise) = l_bracket_trace(&dir);
    let file = sense_file(&trace, &noise);
    assert_eq!(file["direction"], "cw");
    let sim = Sim::start(&trace, &["--speed", "3", "--duration", "1.6"]);
    assert!(
        sim.first_line.contains("samples at 1000 Hz"),
        "{}",
        sim.first_line
    );
    let lines = sense_live(&sim.addr(), &noise, "1.0", &[]);
    let (ok, rest) = sim.finish();
    assert!(ok);

    let pushes: Vec<&Value> = lines.iter().filter(|l| l["kind"] == "push").collect();
    assert_eq!(pushes.len(), 1, "{lines:?}");
    let push = pushes[0];
    assert_eq!(push["complete"], true);
    assert_eq!(push["direction"], file["direction"]);
    assert_eq!(push["anomalies"], file["anomalies"]);
    // Counts of 1 µN and 1 µN·m (the default calibration): forces within half a count.
    for key in ["force_before_step_n", "force_after_n"] {
        assert!(
            (f(&push[key]) - f(&file[key])).abs() <= 0.5e-6,
            "{key}: {} vs {}",
            push[key],
            file[key]
        );
    }
    let (live_steps, file_steps) = (
        push["steps"].as_array().expect("steps"),
        file["steps"].as_array().expect("steps"),
    );
    assert_eq!(live_steps.len(), file_steps.len());
    let t0 = first_t_s(&trace);
    for (a, b) in live_steps.iter().zip(file_steps) {
        assert_eq!(a["direction"], b["direction"]);
        assert!(
            (f(&a["t_s"]) + t0 - f(&b["t_s"])).abs() < 1e-9,
            "{a} vs {b}"
        );
        assert!(
            (f(&a["jump_mm"]) - f(&b["jump_mm"])).abs() < 0.01,
            "{a} vs {b}"
        );
    }
    let stream = lines.last().expect("a stream line");
    assert_eq!(stream["kind"], "stream");
    assert_eq!(stream["ended"], "duration");
    assert_eq!(stream["pushes"], 1);
    let packets = &stream["packets"];
    for key in [
        "lost",
        "duplicated",
        "reordered",
        "malformed",
        "status_errors",
    ] {
        assert_eq!(packets[key], 0, "{key}: {packets}");
    }
    assert_eq!(packets["samples"], packets["received"]);
    assert_eq!(stream["ft_steps_per_record"], 1.0);
    // The stand-in was started and stopped once, and made the records the client received
    // (the stop arrives before the next record is due, or one later).
    assert!(
        rest.contains("(0 malformed): 1 start, 1 stop, 0 bias"),
        "{rest}"
    );
    let made = number_after(&rest, "bias;");
    let received = packets["received"].as_u64().expect("a count");
    assert!(
        made >= received && made <= received + 50,
        "{made} vs {received}"
    );
}

#[test]
fn faults_are_counted_and_the_direction_survives() {
    let dir = TempDir::new("faults");
    let (trace, noise) = l_bracket_trace(&dir);
    let file = sense_file(&trace, &noise);
    let sim = Sim::start(
        &trace,
        &[
            "--speed",
            "3",
            "--duration",
            "1.6",
            "--drop",
            "0.05",
            "--duplicate",
            "0.03",
            "--reorder",
            "0.03",
            "--short",
            "0.01",
            "--bad-status",
            "0.01",
            "--seed",
            "11",
        ],
    );
    let lines = sense_live(&sim.addr(), &noise, "1.0", &[]);
    let (_, rest) = sim.finish();
    let push = lines
        .iter()
        .find(|l| l["kind"] == "push")
        .unwrap_or_else(|| panic!("no push in {lines:?}"));
    assert_eq!(push["direction"], file["direction"]);
    assert_eq!(
        push["steps"].as_array().map(Vec::len),
        file["steps"].as_array().map(Vec::len)
    );
    assert!(
        (f(&push["force_before_step_n"]) - f(&file["force_before_step_n"])).abs() < 0.01,
        "{push}"
    );
    assert!(push["packets"]["lost"].as_u64() > Some(0), "{push}");

    let p = &lines.last().expect("a stream line")["packets"];
    let n = |k: &str| p[k].as_u64().unwrap_or_else(|| panic!("{k} in {p}"));
    // Each kind of fault was seen, and never more of it than the stand-in made.
    for (client, device) in [
        ("duplicated", "duplicated"),
        ("reordered", "reordered"),
        ("malformed", "short"),
        ("status_errors", "bad status"),
    ] {
        let made = number_after(&rest, device);
        assert!(
            n(client) > 0 && n(client) <= made,
            "{client} {} vs {device} {made}",
            n(client)
        );
    }
    let lost_made = number_after(&rest, "dropped") + number_after(&rest, "short");
    assert!(n("lost") > 0 && n("lost") <= lost_made, "{p} vs {rest}");
    // About 6 % of the records never arrived whole.
    let share = n("lost") as f64 / (n("samples") + n("lost")) as f64;
    assert!((0.03..0.09).contains(&share), "{share}");
    assert_eq!(p["first_malformed_len"], 20);
    assert_eq!(p["first_bad_status"], 0x8000_0000u32);
}

#[test]
fn a_recorded_stream_reads_back_as_the_live_observation() {
    let dir = TempDir::new("record");
    let (trace, noise) = l_bracket_trace(&dir);
    for name in ["rec.csv", "rec.mcap"] {
        let sim = Sim::start(&trace, &["--speed", "3", "--duration", "1.6"]);
        let record = dir.path(name);
        let lines = sense_live(&sim.addr(), &noise, "1.0", &["--record", &record, "--tare"]);
        let (_, rest) = sim.finish();
        assert!(rest.contains("1 start, 1 stop, 1 bias"), "{rest}");
        let push = lines
            .iter()
            .find(|l| l["kind"] == "push")
            .unwrap_or_else(|| panic!("no push in {lines:?}"));
        // The file carries the sensor of the flags: `fo sense` needs none.
        let o = fo(&["sense", &record, "--json"]);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        let back: Value = serde_json::from_slice(&o.stdout).expect("JSON");
        let stream = lines.last().expect("a stream line");
        let samples = stream["packets"]["samples"].as_u64();
        if name.ends_with(".mcap") {
            // A log holds every push of the stream; its times are nanoseconds, so step times
            // agree to a nanosecond, the forces exactly.
            let pushes = back.as_array().expect("an array of pushes");
            assert_eq!(pushes.len(), 1, "{back}");
            let p = &pushes[0];
            for key in [
                "direction",
                "force_before_step_n",
                "force_after_n",
                "anomalies",
            ] {
                assert_eq!(push[key], p[key], "{key}");
            }
            let (a, b) = (
                push["steps"].as_array().unwrap(),
                p["steps"].as_array().unwrap(),
            );
            assert_eq!(a.len(), b.len());
            for (a, b) in a.iter().zip(b) {
                assert!((f(&a["t_s"]) - f(&b["t_s"])).abs() < 2e-9, "{a} {b}");
                assert_eq!(a["direction"], b["direction"]);
            }
            continue;
        }
        for key in [
            "direction",
            "force_before_step_n",
            "force_after_n",
            "steps",
            "anomalies",
        ] {
            assert_eq!(push[key], back[key], "{key}");
        }
        let text = std::fs::read_to_string(&record).expect("reads");
        let rows = text.lines().count() as u64 - 2;
        assert_eq!(Some(rows), samples);
    }
}

#[test]
fn text_output_names_each_push_and_the_counts() {
    let dir = TempDir::new("text");
    let (trace, noise) = l_bracket_trace(&dir);
    let sim = Sim::start(
        &trace,
        &["--speed", "4", "--duration", "3", "--repeat-gap-s", "0.3"],
    );
    let mut args = vec!["sense", "--netft"];
    let addr = sim.addr();
    args.push(&addr);
    let flags = sense_flags(&noise);
    args.extend(flags.iter().map(String::as_str));
    args.extend(["--duration", "1.5"]);
    let o = fo(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(
        out.starts_with(&format!(
            "streaming from {addr} at 1000 Hz, fence at x = -50 mm\n"
        )),
        "{out}"
    );
    // 1.5 s at 4× is 6 s of trace: two whole pushes (2.3 s each, with the gap), a third begun.
    assert!(out.contains("\npush 1: t = "), "{out}");
    assert!(out.contains("\npush 2: t = "), "{out}");
    assert_eq!(
        out.matches("  direction                    cw\n").count(),
        2,
        "{out}"
    );
    assert_eq!(
        out.matches("  packets                      all in order\n")
            .count(),
        3,
        "{out}"
    );
    assert!(out.contains("ended by --duration; 3 pushes;"), "{out}");
    assert!(
        out.contains("lost 0, duplicated 0, reordered 0, malformed 0, status errors 0"),
        "{out}"
    );
}

#[cfg(unix)]
#[test]
fn ctrl_c_stops_the_device_and_prints_what_there_is() {
    let dir = TempDir::new("ctrl-c");
    let (trace, noise) = l_bracket_trace(&dir);
    let sim = Sim::start(&trace, &["--duration", "4"]);
    let addr = sim.addr();
    let mut args = vec!["sense", "--netft", &addr];
    let flags = sense_flags(&noise);
    args.extend(flags.iter().map(String::as_str));
    let mut child = fo_command(&args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("fo sense runs");
    let mut reader = BufReader::new(child.stdout.take().expect("stdout"));
    let mut first = String::new();
    reader.read_line(&mut first).expect("a line");
    assert!(first.contains("(Ctrl-C stops)"), "{first}");
    // In real time the part is pressing on the fence 0.5 s in, before it lands.
    std::thread::sleep(Duration::from_millis(500));
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(kill.success());
    let status = child.wait().expect("waits");
    let mut out = first;
    reader.read_to_string(&mut out).expect("reads");
    assert_eq!(status.code(), Some(130), "{out}");
    assert!(
        out.contains("push 1 (in progress when the stream ended)"),
        "{out}"
    );
    assert!(out.contains("ended at Ctrl-C; 1 push;"), "{out}");
    let (_, rest) = sim.finish();
    assert!(rest.contains("1 start, 1 stop"), "{rest}");
}

/// A loopback port with nothing behind it (bound, read, then closed).
fn closed_port() -> u16 {
    let s = UdpSocket::bind("127.0.0.1:0").expect("binds");
    s.local_addr().expect("an address").port()
}

fn fails_with(args: &[&str], code: i32, want: &str) {
    let o = fo(args);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(code), "{args:?}: {err}");
    assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
    assert!(err.contains(want), "{args:?}: {err} lacks {want}");
    assert!(stdout(&o).is_empty(), "{args:?}: {}", stdout(&o));
}

#[test]
fn bad_input_gets_one_line_and_a_failure_status() {
    let closed = format!("127.0.0.1:{}", closed_port());
    let fence = ["--fence-x-mm", "-50"];
    let with = |addr: &str, more: &[&str]| -> Vec<String> {
        ["sense", "--netft", addr]
            .iter()
            .chain(fence.iter())
            .chain(more.iter())
            .map(|s| (*s).to_owned())
            .collect()
    };
    let run = |args: Vec<String>, code: i32, want: &str| {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        fails_with(&args, code, want);
    };
    run(
        with(&closed, &[]),
        1,
        &format!("fo: error: --netft {closed}: nothing listens there (port unreachable)"),
    );
    run(
        with("127.0.0.1:0", &[]),
        1,
        "--netft 127.0.0.1:0: port `0` is not a port number from 1 to 65535",
    );
    run(
        with("no such host", &[]),
        1,
        "--netft no such host: `no such host` is not HOST",
    );
    // A flag out of its range is a usage error.
    run(
        with(&closed, &["--timeout-s", "0"]),
        2,
        "'--timeout-s <S>': must be more than 0",
    );
    run(
        with(&closed, &["--counts-per-force", "0"]),
        2,
        "'--counts-per-force <COUNTS>'",
    );
    run(
        with(&closed, &["--record", "/no/such/dir/x.mcap"]),
        1,
        "--record /no/such/dir/x.mcap: cannot create",
    );
    fails_with(
        &["sense", "--netft", &closed],
        1,
        "--netft needs --fence-x-mm",
    );
    // Live flags do not go with a trace file (clap names the two either way round).
    fails_with(&["sense", "t.csv", "--tare"], 2, "cannot be used with");
    fails_with(
        &["sense", "t.csv", "--duration", "1"],
        2,
        "'--duration <S>'",
    );
    fails_with(&["sense"], 2, "<TRACE|--netft <HOST[:PORT]>>");
    fails_with(
        &["netft-sim", "no-such-trace.csv", "--port", "0"],
        1,
        "no-such-trace.csv",
    );
    fails_with(
        &["netft-sim", "no-such-trace.csv", "--drop", "2"],
        2,
        "'--drop <F>': must be a fraction from 0 to 1",
    );
}

#[test]
fn a_silent_device_is_one_line_after_the_timeout() {
    let mute = UdpSocket::bind("127.0.0.1:0").expect("binds");
    let addr = format!("127.0.0.1:{}", mute.local_addr().expect("addr").port());
    let started = Instant::now();
    fails_with(
        &[
            "sense",
            "--netft",
            &addr,
            "--fence-x-mm",
            "-50",
            "--timeout-s",
            "0.3",
        ],
        1,
        &format!("fo: error: --netft {addr}: no answer within 0.3 s"),
    );
    assert!(started.elapsed() < Duration::from_secs(5));
    // It was asked to start, then to stop.
    let mut buf = [0u8; 16];
    mute.set_read_timeout(Some(Duration::from_secs(1)))
        .expect("a timeout");
    let (len, _) = mute.recv_from(&mut buf).expect("a request");
    assert_eq!(&buf[..len], &[0x12, 0x34, 0, 2, 0, 0, 0, 0]);
    let (len, _) = mute.recv_from(&mut buf).expect("a request");
    assert_eq!(&buf[..len], &[0x12, 0x34, 0, 0, 0, 0, 0, 0]);
}

#[test]
fn the_stand_in_counts_malformed_requests_and_a_busy_port_is_named() {
    let dir = TempDir::new("malformed");
    let (trace, _) = l_bracket_trace(&dir);
    let sim = Sim::start(&trace, &["--duration", "0.5"]);
    let s = UdpSocket::bind("127.0.0.1:0").expect("binds");
    s.send_to(&[0x43, 0x21, 0, 2, 0, 0, 0, 0], sim.addr())
        .expect("sends");
    s.send_to(&[0x12, 0x34], sim.addr()).expect("sends");
    // Its port is taken while it runs.
    let port = sim.port.to_string();
    fails_with(
        &["netft-sim", &trace, "--port", &port],
        1,
        &format!("--port {port}: "),
    );
    let (ok, rest) = sim.finish();
    assert!(ok);
    assert!(
        rest.contains(
            "served 2 request(s) (2 malformed, the first: header 0x4321 where a request has 0x1234)"
        ),
        "{rest}"
    );
}

#[test]
fn the_stand_in_rate_comes_from_the_trace() {
    let dir = TempDir::new("rate");
    let path = dir.path("t.csv");
    let mut text = String::from("t_s,fx_n,fy_n,fz_n,tx_nm,ty_nm,tz_nm\n");
    for i in 0..50 {
        text.push_str(&format!("{},0,0,0,0,0,0\n", f64::from(i) * 0.002));
    }
    std::fs::write(&path, text).expect("writes");
    let sim = Sim::start(&path, &["--duration", "0.1"]);
    assert!(
        sim.first_line.contains("50 samples at 500 Hz"),
        "{}",
        sim.first_line
    );
}
