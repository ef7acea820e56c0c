//! Trace files: one push's wrench samples as CSV with the header
//! `t_s,fx_n,fy_n,fz_n,tx_nm,ty_nm,tz_nm` (sensor frame, SI units), read by `fo sense` and
//! written by the simulator.
//!
//! Columns are found by name (any order; extra columns are ignored). Numbers are parsed as
//! `f64`; `NaN` and `inf` are accepted, so that a sensor's bad samples reach the observer and
//! are reported as an anomaly. Blank lines are skipped. Every error names its 1-based line.
//!
//! Lines starting with `#` before the header are comments. One of them may describe the sensor
//! that recorded the trace, `# sensor: {…}` with the fields of [`FtSensor`] as JSON; fo writes
//! it, so that the trace is read with the sensor it came from.

use std::io::{BufRead, Write};
use std::path::Path;

use nalgebra::Vector3;

use crate::{FtSensor, SenseError, WrenchSample};

/// The column names, in the order [`write_csv`] writes them.
pub const COLUMNS: [&str; 7] = ["t_s", "fx_n", "fy_n", "fz_n", "tx_nm", "ty_nm", "tz_nm"];

fn trace_err(line: usize, reason: impl Into<String>) -> SenseError {
    SenseError::Trace {
        line,
        reason: reason.into(),
    }
}

/// The comment prefix of the sensor description line.
pub const SENSOR_PREFIX: &str = "# sensor:";

/// The fields a sensor description line must give: all of [`FtSensor`]'s.
const FIELDS: [&str; 9] = [
    "fence_sensor_x_m",
    "sample_rate_hz",
    "force_resolution_n",
    "torque_resolution_nm",
    "force_noise_n",
    "torque_noise_nm",
    "force_bias_n",
    "torque_bias_nm",
    "filter_s",
];

/// A trace file's content: the samples, and the sensor that recorded them where the file says.
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    /// The recording sensor, from a `# sensor: {…}` line.
    pub sensor: Option<FtSensor>,
    /// The samples, in file order.
    pub samples: Vec<WrenchSample>,
}

/// Reads a trace from CSV text.
pub fn read_csv(reader: impl BufRead) -> Result<Vec<WrenchSample>, SenseError> {
    Ok(read_trace(reader)?.samples)
}

/// Reads a trace from CSV text, with its sensor description if it has one.
pub fn read_trace(reader: impl BufRead) -> Result<Trace, SenseError> {
    let mut lines = reader.lines().enumerate().map(|(i, l)| (i + 1, l));
    let mut columns = [0usize; 7];
    let mut width = 0;
    let mut header_seen = false;
    let mut sensor = None;
    for (line_no, line) in lines.by_ref() {
        let line = line.map_err(|e| trace_err(line_no, format!("cannot read: {e}")))?;
        let line = line.trim_start_matches('\u{feff}');
        if line.trim().is_empty() {
            continue;
        }
        if let Some(json) = line.strip_prefix(SENSOR_PREFIX) {
            if let Some((first, _)) = sensor {
                return Err(trace_err(
                    line_no,
                    format!("a second sensor description (the first is on line {first})"),
                ));
            }
            let bad = |why: String| trace_err(line_no, format!("sensor description: {why}"));
            let value: serde_json::Value =
                serde_json::from_str(json).map_err(|e| bad(e.to_string()))?;
            // Every field, so that a trace never silently takes a default fence or rate.
            if let serde_json::Value::Object(map) = &value
                && let Some(missing) = FIELDS.iter().find(|f| !map.contains_key(**f))
            {
                return Err(bad(format!("field `{missing}` is missing")));
            }
            let s: FtSensor = serde_json::from_value(value).map_err(|e| bad(e.to_string()))?;
            s.validate().map_err(|e| bad(e.to_string()))?;
            sensor = Some((line_no, s));
            continue;
        }
        if line.starts_with('#') {
            continue;
        }
        let names: Vec<&str> = line.split(',').map(str::trim).collect();
        width = names.len();
        for (k, want) in COLUMNS.iter().enumerate() {
            let mut found = names
                .iter()
                .enumerate()
                .filter(|(_, n)| *n == want)
                .map(|(i, _)| i);
            match (found.next(), found.next()) {
                (Some(i), None) => columns[k] = i,
                (None, _) => {
                    return Err(trace_err(
                        line_no,
                        format!(
                            "header lacks column `{want}` (expected {})",
                            COLUMNS.join(",")
                        ),
                    ));
                }
                (Some(_), Some(_)) => {
                    return Err(trace_err(
                        line_no,
                        format!("header has column `{want}` twice"),
                    ));
                }
            }
        }
        header_seen = true;
        break;
    }
    if !header_seen {
        return Err(trace_err(
            1,
            format!("empty file: expected the header {}", COLUMNS.join(",")),
        ));
    }
    let mut samples = Vec::new();
    let mut last_line = 1;
    for (line_no, line) in lines {
        last_line = line_no;
        let line = line.map_err(|e| trace_err(line_no, format!("cannot read: {e}")))?;
        if line.trim().is_empty() {
            continue;
        }
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        if fields.len() != width {
            return Err(trace_err(
                line_no,
                format!(
                    "expected {width} fields as in the header, found {}",
                    fields.len()
                ),
            ));
        }
        let mut v = [0.0; 7];
        for (k, &col) in columns.iter().enumerate() {
            let text = fields[col];
            v[k] = text.parse::<f64>().map_err(|_| {
                if text.is_empty() {
                    trace_err(line_no, format!("field `{}` is empty", COLUMNS[k]))
                } else {
                    trace_err(
                        line_no,
                        format!("field `{}`: `{text}` is not a number", COLUMNS[k]),
                    )
                }
            })?;
        }
        samples.push(WrenchSample {
            t_s: v[0],
            force_n: Vector3::new(v[1], v[2], v[3]),
            torque_nm: Vector3::new(v[4], v[5], v[6]),
        });
    }
    if samples.is_empty() {
        return Err(trace_err(last_line, "no samples after the header"));
    }
    Ok(Trace {
        sensor: sensor.map(|(_, s)| s),
        samples,
    })
}

/// The sample rate of a trace (Hz): one over the median of the positive, finite time steps;
/// `None` when there are none (jittered timestamps do not move a median much).
#[must_use]
pub fn estimate_rate_hz(samples: &[WrenchSample]) -> Option<f64> {
    let mut dts: Vec<f64> = samples
        .windows(2)
        .map(|w| w[1].t_s - w[0].t_s)
        .filter(|dt| dt.is_finite() && *dt > 0.0)
        .collect();
    if dts.is_empty() {
        return None;
    }
    let mid = dts.len() / 2;
    let (_, median, _) = dts.select_nth_unstable_by(mid, f64::total_cmp);
    let rate = 1.0 / *median;
    rate.is_finite().then_some(rate)
}

/// Reads a trace file.
pub fn read_csv_path(path: impl AsRef<Path>) -> Result<Vec<WrenchSample>, SenseError> {
    Ok(read_trace_path(path)?.samples)
}

/// Reads a trace file with its sensor description.
pub fn read_trace_path(path: impl AsRef<Path>) -> Result<Trace, SenseError> {
    let file = std::fs::File::open(path)?;
    read_trace(std::io::BufReader::new(file))
}

/// Writes a trace as CSV (numbers in Rust's shortest round-trip form, so reading it back
/// gives the same samples bit for bit).
pub fn write_csv(writer: impl Write, samples: &[WrenchSample]) -> Result<(), SenseError> {
    write_trace(writer, samples, None)
}

/// Writes a trace as CSV, with a `# sensor: {…}` line first when `sensor` is given.
pub fn write_trace(
    mut writer: impl Write,
    samples: &[WrenchSample],
    sensor: Option<&FtSensor>,
) -> Result<(), SenseError> {
    if let Some(sensor) = sensor {
        let json =
            serde_json::to_string(sensor).map_err(|e| SenseError::Io(std::io::Error::other(e)))?;
        writeln!(writer, "{SENSOR_PREFIX} {json}")?;
    }
    writeln!(writer, "{}", COLUMNS.join(","))?;
    for s in samples {
        let (f, m) = (s.force_n, s.torque_nm);
        writeln!(
            writer,
            "{},{},{},{},{},{},{}",
            s.t_s, f.x, f.y, f.z, m.x, m.y, m.z
        )?;
    }
    writer.flush()?;
    Ok(())
}

/// Writes a trace file.
pub fn write_csv_path(path: impl AsRef<Path>, samples: &[WrenchSample]) -> Result<(), SenseError> {
    write_trace_path(path, samples, None)
}

/// Writes a trace file with the sensor description.
pub fn write_trace_path(
    path: impl AsRef<Path>,
    samples: &[WrenchSample],
    sensor: Option<&FtSensor>,
) -> Result<(), SenseError> {
    let file = std::fs::File::create(path)?;
    write_trace(std::io::BufWriter::new(file), samples, sensor)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(text: &str) -> Result<Vec<WrenchSample>, SenseError> {
        read_csv(text.as_bytes())
    }

    #[test]
    fn round_trips_bit_for_bit() {
        let samples = vec![
            WrenchSample::planar(0.0, 1.0 / 3.0, -2.5e-7, 0.1 + 0.2),
            WrenchSample {
                t_s: 1e-3,
                force_n: Vector3::new(1.0, 2.0, 3.0),
                torque_nm: Vector3::new(-4.0, 5.5, f64::NAN),
            },
        ];
        let mut out = Vec::new();
        write_csv(&mut out, &samples).unwrap();
        let back = read_csv(out.as_slice()).unwrap();
        assert_eq!(back[0], samples[0]);
        assert!(back[1].torque_nm.z.is_nan());
        assert_eq!(back[1].force_n, samples[1].force_n);
    }

    #[test]
    fn sensor_description_round_trips_and_other_comments_are_skipped() {
        let sensor = FtSensor::ati_15_50().with_sample_rate_hz(200.0);
        let samples = vec![WrenchSample::planar(0.0, 1.0, 0.0, 0.0)];
        let mut out = b"# recorded on the bench\n".to_vec();
        write_trace(&mut out, &samples, Some(&sensor)).unwrap();
        let back = read_trace(out.as_slice()).unwrap();
        assert_eq!(back.sensor, Some(sensor));
        assert_eq!(back.samples, samples);
        let header = "t_s,fx_n,fy_n,fz_n,tx_nm,ty_nm,tz_nm\n0,1,0,0,0,0,0\n";
        let mut first = Vec::new();
        write_trace(&mut first, &[], Some(&FtSensor::default())).unwrap();
        let first = String::from_utf8(first).unwrap();
        let full = first.lines().next().unwrap().to_owned();
        let negative = full.replace("\"sample_rate_hz\":1000.0", "\"sample_rate_hz\":-1.0");
        let partial = "# sensor: {\"sample_rate_hz\": 200.0}";
        for (text, want) in [
            (
                format!("{negative}\n{header}"),
                "line 1: sensor description: config field `sensor.sample_rate_hz`",
            ),
            (
                format!("{partial}\n{header}"),
                "field `fence_sensor_x_m` is missing",
            ),
            (
                format!("{full}\n{full}\n{header}"),
                "line 2: a second sensor description",
            ),
        ] {
            let err = read(&text).unwrap_err().to_string();
            assert!(err.contains(want), "{err} lacks {want}");
        }
    }

    #[test]
    fn rate_is_the_median_step() {
        let mut s: Vec<_> = (0..101)
            .map(|i| WrenchSample::planar(i as f64 * 1e-3, 1.0, 0.0, 0.0))
            .collect();
        s[50].t_s = f64::NAN;
        s[70].t_s = 0.5; // a jump forward, then back
        let rate = estimate_rate_hz(&s).unwrap();
        assert!((rate - 1000.0).abs() < 1e-6, "{rate}");
        assert_eq!(estimate_rate_hz(&s[..1]), None);
    }

    #[test]
    fn columns_by_name_extra_ignored() {
        let t = "tz_nm, ty_nm,tx_nm,fz_n,fy_n,fx_n,t_s,state\n0.5,0,0,0,0,2,0.1,3\n";
        let s = read(t).unwrap();
        assert_eq!(s, vec![WrenchSample::planar(0.1, 2.0, 0.0, 0.5)]);
    }

    #[test]
    fn malformed_files_name_the_line() {
        let h = "t_s,fx_n,fy_n,fz_n,tx_nm,ty_nm,tz_nm\n";
        let cases = [
            ("", "line 1: empty file"),
            ("t_s,fx_n,fy_n\n", "line 1: header lacks column `fz_n`"),
            (
                &format!("{h}0,1,0,0,0,0,0\n0.001,1,0,0,0\n"),
                "line 3: expected 7 fields",
            ),
            (
                &format!("{h}0,1,0,0,0,0,0\n\n0.001,1,abc,0,0,0,0\n"),
                "line 4: field `fy_n`: `abc` is not a number",
            ),
            (
                &format!("{h}0,,0,0,0,0,0\n"),
                "line 2: field `fx_n` is empty",
            ),
            (h, "line 1: no samples"),
            (
                "t_s,t_s,fx_n,fy_n,fz_n,tx_nm,ty_nm,tz_nm\n",
                "line 1: header has column `t_s` twice",
            ),
        ];
        for (text, want) in cases {
            let err = read(text).unwrap_err().to_string();
            assert!(
                err.starts_with(want),
                "{err:?} does not start with {want:?}"
            );
        }
    }
}
