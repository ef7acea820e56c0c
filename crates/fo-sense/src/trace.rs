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

#[cfg(test)]
use std::io::Read;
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

/// Longest line read (bytes): a sample line is about 100 bytes, a sensor line 300; a file with
/// longer lines (a binary file, `/dev/zero`) is not a trace.
pub const MAX_LINE_BYTES: usize = 4096;

/// Most samples [`read_trace`] collects: 4 000 000, ten minutes at the Net F/T's 7 kHz (about
/// 220 MB). [`TraceReader`] streams any number.
pub const MAX_TRACE_SAMPLES: usize = 4_000_000;

/// Reads a trace from CSV text.
pub fn read_csv(reader: impl BufRead) -> Result<Vec<WrenchSample>, SenseError> {
    Ok(read_trace(reader)?.samples)
}

/// Reads a trace from CSV text, with its sensor description if it has one; refused past
/// [`MAX_TRACE_SAMPLES`] samples.
pub fn read_trace(reader: impl BufRead) -> Result<Trace, SenseError> {
    let mut trace = TraceReader::new(reader)?;
    let mut samples = Vec::new();
    for sample in trace.by_ref() {
        if samples.len() == MAX_TRACE_SAMPLES {
            return Err(trace_err(
                trace.line(),
                format!("more than {MAX_TRACE_SAMPLES} samples: too long to hold at once"),
            ));
        }
        samples.push(sample?);
    }
    if samples.is_empty() {
        return Err(trace_err(trace.line(), "no samples after the header"));
    }
    Ok(Trace {
        sensor: trace.sensor,
        samples,
    })
}

/// A trace read one sample at a time, in bounded memory whatever its length: the header and
/// the sensor description are read by [`TraceReader::new`], then each sample as the iterator
/// asks. Lines end with `\n`, `\r\n` or a lone `\r` (as old Mac tools write).
#[derive(Debug)]
pub struct TraceReader<R> {
    lines: Lines<R>,
    columns: [usize; 7],
    width: usize,
    sensor: Option<FtSensor>,
    done: bool,
}

impl<R: BufRead> TraceReader<R> {
    /// Reads up to and including the header line.
    pub fn new(reader: R) -> Result<Self, SenseError> {
        let mut lines = Lines::new(reader);
        let mut sensor: Option<(usize, FtSensor)> = None;
        while let Some(line) = lines.next_line()? {
            let line_no = lines.line;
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
                sensor = Some((line_no, sensor_line(line_no, json)?));
                continue;
            }
            if line.starts_with('#') {
                continue;
            }
            let names: Vec<&str> = line.split(',').map(str::trim).collect();
            let mut columns = [0usize; 7];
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
            return Ok(Self {
                width: names.len(),
                lines,
                columns,
                sensor: sensor.map(|(_, s)| s),
                done: false,
            });
        }
        Err(trace_err(
            1,
            format!("empty file: expected the header {}", COLUMNS.join(",")),
        ))
    }

    /// The recording sensor, from a `# sensor: {…}` line before the header.
    #[must_use]
    pub fn sensor(&self) -> Option<&FtSensor> {
        self.sensor.as_ref()
    }

    /// The 1-based number of the last line read.
    #[must_use]
    pub fn line(&self) -> usize {
        self.lines.line
    }

    fn sample(&self, line_no: usize, line: &str) -> Result<WrenchSample, SenseError> {
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        if fields.len() != self.width {
            return Err(trace_err(
                line_no,
                format!(
                    "expected {} fields as in the header, found {}",
                    self.width,
                    fields.len()
                ),
            ));
        }
        let mut v = [0.0; 7];
        for (k, &col) in self.columns.iter().enumerate() {
            let text = fields[col];
            v[k] = text.parse::<f64>().map_err(|_| {
                if text.is_empty() {
                    trace_err(line_no, format!("field `{}` is empty", COLUMNS[k]))
                } else {
                    trace_err(
                        line_no,
                        format!(
                            "field `{}`: `{}` is not a number",
                            COLUMNS[k],
                            text.chars().take(40).collect::<String>()
                        ),
                    )
                }
            })?;
        }
        Ok(WrenchSample {
            t_s: v[0],
            force_n: Vector3::new(v[1], v[2], v[3]),
            torque_nm: Vector3::new(v[4], v[5], v[6]),
        })
    }
}

impl<R: BufRead> Iterator for TraceReader<R> {
    type Item = Result<WrenchSample, SenseError>;

    /// The next sample; after an error, `None`.
    fn next(&mut self) -> Option<Self::Item> {
        if self.done {
            return None;
        }
        loop {
            let line = match self.lines.next_line() {
                Ok(Some(line)) => line,
                Ok(None) => {
                    self.done = true;
                    return None;
                }
                Err(e) => {
                    self.done = true;
                    return Some(Err(e));
                }
            };
            if line.trim().is_empty() {
                continue;
            }
            let sample = self.sample(self.lines.line, &line);
            self.done = sample.is_err();
            return Some(sample);
        }
    }
}

/// The sensor of a `# sensor: {…}` line, every field given and valid.
fn sensor_line(line_no: usize, json: &str) -> Result<FtSensor, SenseError> {
    let bad = |why: String| trace_err(line_no, format!("sensor description: {why}"));
    let value: serde_json::Value = serde_json::from_str(json).map_err(|e| bad(e.to_string()))?;
    // Every field, so that a trace never silently takes a default fence or rate.
    if let serde_json::Value::Object(map) = &value
        && let Some(missing) = FIELDS.iter().find(|f| !map.contains_key(**f))
    {
        return Err(bad(format!("field `{missing}` is missing")));
    }
    let s: FtSensor = serde_json::from_value(value).map_err(|e| bad(e.to_string()))?;
    s.validate().map_err(|e| bad(e.to_string()))?;
    Ok(s)
}

/// Lines of text of at most [`MAX_LINE_BYTES`], ended by `\n`, `\r\n` or `\r`.
#[derive(Debug)]
struct Lines<R> {
    reader: R,
    buf: Vec<u8>,
    /// 1-based number of the last line returned.
    line: usize,
    /// The last line ended with `\r`: a `\n` first in the next is its end, not a line.
    after_cr: bool,
}

impl<R: BufRead> Lines<R> {
    fn new(reader: R) -> Self {
        Self {
            reader,
            buf: Vec::new(),
            line: 0,
            after_cr: false,
        }
    }

    fn next_line(&mut self) -> Result<Option<String>, SenseError> {
        self.buf.clear();
        let line_no = self.line + 1;
        let io = |e: std::io::Error| trace_err(line_no, format!("cannot read: {e}"));
        loop {
            let chunk = self.reader.fill_buf().map_err(io)?;
            if chunk.is_empty() {
                if self.buf.is_empty() {
                    return Ok(None);
                }
                break;
            }
            let mut start = 0;
            if self.after_cr {
                self.after_cr = false;
                if chunk[0] == b'\n' {
                    start = 1;
                }
            }
            match chunk[start..]
                .iter()
                .position(|&b| b == b'\n' || b == b'\r')
            {
                Some(i) => {
                    let end = start + i;
                    self.buf.extend_from_slice(&chunk[start..end]);
                    self.after_cr = chunk[end] == b'\r';
                    self.reader.consume(end + 1);
                    break;
                }
                None => {
                    self.buf.extend_from_slice(&chunk[start..]);
                    let len = chunk.len();
                    self.reader.consume(len);
                }
            }
            if self.buf.len() > MAX_LINE_BYTES {
                return Err(trace_err(
                    line_no,
                    format!("longer than {MAX_LINE_BYTES} bytes: not a trace file"),
                ));
            }
        }
        if self.buf.len() > MAX_LINE_BYTES {
            return Err(trace_err(
                line_no,
                format!("longer than {MAX_LINE_BYTES} bytes: not a trace file"),
            ));
        }
        self.line = line_no;
        String::from_utf8(std::mem::take(&mut self.buf))
            .map(Some)
            .map_err(|_| trace_err(line_no, "not UTF-8 text: not a trace file"))
    }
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

/// Opens a trace file to stream ([`TraceReader`]).
pub fn open_trace_path(
    path: impl AsRef<Path>,
) -> Result<TraceReader<std::io::BufReader<std::fs::File>>, SenseError> {
    let file = std::fs::File::open(path)?;
    TraceReader::new(std::io::BufReader::new(file))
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
    fn any_line_ending_reads_the_same() {
        let lines = [
            "# a comment",
            "t_s,fx_n,fy_n,fz_n,tx_nm,ty_nm,tz_nm",
            "0,1,0,0,0,0,0",
            "",
            "0.001,2,0,0,0,0,0.5",
        ];
        let want = vec![
            WrenchSample::planar(0.0, 1.0, 0.0, 0.0),
            WrenchSample::planar(0.001, 2.0, 0.0, 0.5),
        ];
        for end in ["\n", "\r\n", "\r"] {
            let text = lines.join(end) + end;
            assert_eq!(read(&text).unwrap(), want, "{end:?}");
            // Without the last line end, and read a byte at a time (a `\r\n` split over
            // two reads is one line end).
            let text = lines.join(end);
            let slow = std::io::BufReader::with_capacity(1, text.as_bytes());
            assert_eq!(read_csv(slow).unwrap(), want, "{end:?} byte by byte");
        }
        // An error names the line however they end.
        let text = "t_s,fx_n,fy_n,fz_n,tx_nm,ty_nm,tz_nm\r0,1,0,0,0,0,0\rx,1,0,0,0,0,0\r";
        assert!(read(text).unwrap_err().to_string().starts_with("line 3:"));
    }

    #[test]
    fn endless_or_binary_input_is_refused_in_bounded_memory() {
        let zeros = std::io::BufReader::new(std::io::repeat(0).take(1 << 20));
        let err = read_csv(zeros).unwrap_err().to_string();
        assert!(err.contains("longer than 4096 bytes"), "{err}");
        let text = b"t_s,fx_n,fy_n,fz_n,tx_nm,ty_nm,tz_nm\n0,1,0,0,0,0,\xff\n";
        let err = read_csv(&text[..]).unwrap_err().to_string();
        assert!(err.starts_with("line 2: not UTF-8"), "{err}");
        // A stream of any length is read sample by sample.
        let header = "t_s,fx_n,fy_n,fz_n,tx_nm,ty_nm,tz_nm\n";
        let body = std::io::repeat(b'\n').take(1 << 22);
        let mut reader =
            TraceReader::new(std::io::BufReader::new(header.as_bytes().chain(body))).unwrap();
        assert!(reader.next().is_none());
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
            (
                &format!("{h}0,1,0,0,0,0,{}\n", "9".repeat(5000)),
                "line 2: longer than 4096 bytes",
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
