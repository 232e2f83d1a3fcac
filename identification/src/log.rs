//! Robot logs for identification (`docs/identification.md`): CSV with a header, columns found
//! by name, SI units. `t` and `q1..qN` are required, and at least one of the raw sensor
//! reading `fx, fy, fz, mx, my, mz` in {S} and the joint torques `tau1..tauN`; `qd1..qdN` and
//! `qdd1..qddN` are optional, and when absent are estimated from q offline: a zero-phase low-pass (second-order Butterworth run forwards and backwards) and
//! central differences. Other columns are ignored. A bad row is an error with its line number;
//! nothing is dropped.

use std::fmt;

/// A log's rows, in SI units.
#[derive(Clone, Debug, PartialEq)]
pub struct Log {
    pub t: Vec<f64>,
    pub q: Vec<Vec<f64>>,
    pub qd: Vec<Vec<f64>>,
    pub qdd: Vec<Vec<f64>>,
    /// Raw readings `[fx, fy, fz, mx, my, mz]` in {S}, if the log has them.
    pub wrench: Option<Vec<[f64; 6]>>,
    /// Joint torques in the robot file's joint order (N*m, N for a prismatic joint), if the
    /// log has them.
    pub tau: Option<Vec<Vec<f64>>>,
    /// The file line of each row (the header is line 1).
    pub lines: Vec<usize>,
    /// Whether `qd` and `qdd` (or `qdd` alone) were estimated from q.
    pub estimated: Derivatives,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Derivatives {
    /// Both were in the log.
    Logged,
    /// `qdd` from the logged `qd`.
    Acceleration,
    /// Both from q.
    Both,
}

impl Log {
    /// The sensor's readings, or why there are none.
    pub fn wrench_readings(&self) -> Result<&[[f64; 6]], String> {
        self.wrench.as_deref().ok_or_else(|| {
            "the log has no fx..mz columns; this needs the base sensor's readings fx, fy, fz, \
             mx, my, mz (the joint torques tau1..tauN are read but not used here)"
                .to_owned()
        })
    }
}

/// The estimator of missing derivatives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DerivativeFilter {
    /// Cut-off of the zero-phase low-pass, Hz (at most 0.4 of the sampling rate is used).
    pub cutoff_hz: f64,
}

impl Default for DerivativeFilter {
    fn default() -> Self {
        DerivativeFilter { cutoff_hz: 20.0 }
    }
}

/// What is wrong with a log, and where.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LogError {
    pub file: String,
    pub line: Option<usize>,
    pub message: String,
}

impl fmt::Display for LogError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(line) => write!(f, "{}:{line}: {}", self.file, self.message),
            None => write!(f, "{}: {}", self.file, self.message),
        }
    }
}

impl std::error::Error for LogError {}

/// The wrench columns, in the order of `Log::wrench`.
pub const WRENCH: [&str; 6] = ["fx", "fy", "fz", "mx", "my", "mz"];

/// Reads a log of a robot with `dof` joints; `file` names it in messages.
pub fn read_log(
    file: &str,
    text: &str,
    dof: usize,
    filter: &DerivativeFilter,
) -> Result<Log, LogError> {
    let at = Located { file };
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(text.strip_prefix('\u{feff}').unwrap_or(text).as_bytes());
    let header: Vec<String> = reader
        .headers()
        .map_err(|e| at.error(Some(1), format!("unreadable header: {e}")))?
        .iter()
        .map(str::to_owned)
        .collect();
    let columns = Columns::find(&header, dof, &at)?;
    let mut log = read_rows(&mut reader, &columns, &at)?;
    if log.t.len() < 3 {
        return Err(at.error(
            None,
            format!(
                "{} rows; identification needs many (a log of the robot moving)",
                log.t.len()
            ),
        ));
    }
    estimate_derivatives(&mut log, filter, &at)?;
    Ok(log)
}

/// Makes the errors of one file.
struct Located<'a> {
    file: &'a str,
}

impl Located<'_> {
    fn error(&self, line: Option<usize>, message: String) -> LogError {
        LogError {
            file: self.file.to_owned(),
            line,
            message,
        }
    }
}

/// Where each of the log's quantities is among its columns.
struct Columns<'h> {
    header: &'h [String],
    t: usize,
    q: Vec<usize>,
    qd: Option<Vec<usize>>,
    qdd: Option<Vec<usize>>,
    wrench: Option<Vec<usize>>,
    tau: Option<Vec<usize>>,
}

impl<'h> Columns<'h> {
    /// The columns by name, or what the header lacks (or holds twice, or holds for joints
    /// the robot does not have).
    fn find(header: &'h [String], dof: usize, at: &Located) -> Result<Self, LogError> {
        check_names(header, dof, at)?;
        let find = |name: &str| header.iter().position(|h| h == name);
        let joints = |prefix: &str| -> Vec<Option<usize>> {
            (1..=dof).map(|i| find(&format!("{prefix}{i}"))).collect()
        };
        let mut missing: Vec<String> = Vec::new();
        let t_column = find("t");
        if t_column.is_none() {
            missing.push("t".into());
        }
        let q_columns = joints("q");
        for (i, c) in q_columns.iter().enumerate() {
            if c.is_none() {
                missing.push(format!("q{}", i + 1));
            }
        }
        if !missing.is_empty() {
            return Err(at.error(
                Some(1),
                format!(
                    "the header lacks {} (the robot has {dof} joints; columns are found by name: t, q1..q{dof}, the sensor's fx, fy, fz, mx, my, mz or the joint torques tau1..tau{dof} (or both), optionally qd1..qd{dof} and qdd1..qdd{dof})",
                    missing.join(", ")
                ),
            ));
        }
        let all_or_none =
            |found: Vec<Option<usize>>, names: String| -> Result<Option<Vec<usize>>, LogError> {
                match found.iter().filter(|c| c.is_some()).count() {
                    0 => Ok(None),
                    k if k == found.len() => Ok(Some(found.into_iter().flatten().collect())),
                    _ => Err(at.error(
                        Some(1),
                        format!("the header has some of {names} but not all: give all or none"),
                    )),
                }
            };
        let optional =
            |prefix: &str| all_or_none(joints(prefix), format!("{prefix}1..{prefix}{dof}"));
        let (qd_columns, qdd_columns) = (optional("qd")?, optional("qdd")?);
        if qd_columns.is_none() && qdd_columns.is_some() {
            return Err(at.error(
                Some(1),
                "the header has qdd but not qd: give qd too, or neither (both are then estimated from q)".into(),
            ));
        }
        let wrench_columns =
            all_or_none(WRENCH.iter().map(|w| find(w)).collect(), WRENCH.join(", "))?;
        let tau_columns = optional("tau")?;
        if wrench_columns.is_none() && tau_columns.is_none() {
            return Err(at.error(
                Some(1),
                format!(
                    "the header has neither the sensor's fx, fy, fz, mx, my, mz nor the joint torques tau1..tau{dof}: give one of them (or both)"
                ),
            ));
        }
        Ok(Columns {
            header,
            t: t_column.unwrap_or(0),
            q: q_columns.into_iter().flatten().collect(),
            qd: qd_columns,
            qdd: qdd_columns,
            wrench: wrench_columns,
            tau: tau_columns,
        })
    }

    /// Which derivatives the columns leave to estimate.
    fn estimated(&self) -> Derivatives {
        match (&self.qd, &self.qdd) {
            (Some(_), Some(_)) => Derivatives::Logged,
            (Some(_), None) => Derivatives::Acceleration,
            _ => Derivatives::Both,
        }
    }
}

/// A joint column's prefix and joint number (`qd3` is ("qd", 3)), for the columns the reader
/// knows.
fn joint_column(name: &str) -> Option<(&str, usize)> {
    let digits = name.find(|c: char| c.is_ascii_digit())?;
    let (prefix, number) = name.split_at(digits);
    let known = ["q", "qd", "qdd", "tau"].contains(&prefix);
    (known && number.chars().all(|c| c.is_ascii_digit()))
        .then(|| number.parse().ok())
        .flatten()
        .map(|joint| (prefix, joint))
}

/// No column the reader uses may be named twice (which one would it take?), and no joint
/// column may belong to a joint the robot lacks (a log of another robot).
fn check_names(header: &[String], dof: usize, at: &Located) -> Result<(), LogError> {
    let read = |name: &str| name == "t" || WRENCH.contains(&name) || joint_column(name).is_some();
    for (k, name) in header.iter().enumerate() {
        let again = header[k + 1..].iter().position(|other| other == name);
        if let (true, Some(offset)) = (read(name), again) {
            return Err(at.error(
                Some(1),
                format!(
                    "the header names `{name}` twice (columns {} and {}): keep one",
                    k + 1,
                    k + 2 + offset
                ),
            ));
        }
    }
    let beyond: Vec<&str> = (header.iter())
        .filter(|name| joint_column(name).is_some_and(|(_, joint)| joint == 0 || joint > dof))
        .map(String::as_str)
        .collect();
    if !beyond.is_empty() {
        return Err(at.error(
            Some(1),
            format!(
                "the header has {} but the robot has {dof} joints (numbered 1..{dof}): is this a log of another robot?",
                beyond.join(", ")
            ),
        ));
    }
    Ok(())
}

/// The filter's cut-off must be a frequency the log can show: positive and finite, and above
/// one period over the whole log (slower, the filter would smooth the motion itself away).
fn check_cutoff(cutoff_hz: f64, log: &Log, at: &Located) -> Result<(), LogError> {
    let span = log.t.last().copied().unwrap_or(0.0) - log.t.first().copied().unwrap_or(0.0);
    let slowest = 1.0 / span;
    if !(cutoff_hz.is_finite() && cutoff_hz > 0.0) {
        return Err(at.error(
            None,
            format!("the derivative filter's cut-off must be a positive number of Hz, found {cutoff_hz}"),
        ));
    }
    if cutoff_hz < slowest {
        return Err(at.error(
            None,
            format!(
                "the derivative filter's cut-off of {cutoff_hz} Hz is slower than one period over the whole log ({span} s, {slowest:.3e} Hz): it would smooth the motion away"
            ),
        ));
    }
    Ok(())
}

/// Every row, each value a finite number and t increasing; the derivatives not logged are
/// left empty.
fn read_rows(
    reader: &mut csv::Reader<&[u8]>,
    columns: &Columns,
    at: &Located,
) -> Result<Log, LogError> {
    let mut log = Log {
        t: Vec::new(),
        q: Vec::new(),
        qd: Vec::new(),
        qdd: Vec::new(),
        wrench: columns.wrench.as_ref().map(|_| Vec::new()),
        tau: columns.tau.as_ref().map(|_| Vec::new()),
        lines: Vec::new(),
        estimated: columns.estimated(),
    };
    for record in reader.records() {
        let record = record.map_err(|e| {
            let line = e.position().map(|p| p.line() as usize);
            at.error(line, format!("unreadable row: {e}"))
        })?;
        let line = record.position().map_or(0, |p| p.line() as usize);
        let value = |column: usize| -> Result<f64, LogError> {
            let text = record.get(column).unwrap_or("");
            match text.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                _ => Err(at.error(
                    Some(line),
                    format!(
                        "column `{}`: `{text}` is not a finite number",
                        columns.header[column]
                    ),
                )),
            }
        };
        let values = |columns: &[usize]| -> Result<Vec<f64>, LogError> {
            columns.iter().map(|&c| value(c)).collect()
        };
        let t = value(columns.t)?;
        if let Some(&previous) = log.t.last() {
            if t <= previous {
                return Err(at.error(
                    Some(line),
                    format!("t = {t} s does not increase (the row before has {previous} s)"),
                ));
            }
        }
        log.t.push(t);
        log.q.push(values(&columns.q)?);
        if let Some(qd) = &columns.qd {
            log.qd.push(values(qd)?);
        }
        if let Some(qdd) = &columns.qdd {
            log.qdd.push(values(qdd)?);
        }
        if let (Some(rows), Some(wrench)) = (&mut log.wrench, &columns.wrench) {
            let w = values(wrench)?;
            rows.push(core::array::from_fn(|a| w[a]));
        }
        if let (Some(rows), Some(tau)) = (&mut log.tau, &columns.tau) {
            rows.push(values(tau)?);
        }
        log.lines.push(line);
    }
    Ok(log)
}

/// Fills in the derivatives the log does not have, from q (or qd), if its samples are
/// evenly spaced.
fn estimate_derivatives(
    log: &mut Log,
    filter: &DerivativeFilter,
    at: &Located,
) -> Result<(), LogError> {
    if log.estimated == Derivatives::Logged {
        return Ok(());
    }
    let dt = uniform_step(log).map_err(|(line, message)| at.error(Some(line), message))?;
    let cutoff = filter.cutoff_hz.min(0.4 / dt);
    check_cutoff(filter.cutoff_hz, log, at)?;
    if log.estimated == Derivatives::Both {
        let (qd, qdd) = differentiate(&log.q, dt, cutoff, true);
        log.qd = qd;
        log.qdd = qdd;
    } else {
        let (qdd, _) = differentiate(&log.qd, dt, cutoff, false);
        log.qdd = qdd;
    }
    Ok(())
}

/// The sampling step, if the samples are evenly spaced (within 1 % of the median step).
fn uniform_step(log: &Log) -> Result<f64, (usize, String)> {
    let mut steps: Vec<f64> = log.t.windows(2).map(|w| w[1] - w[0]).collect();
    steps.sort_by(f64::total_cmp);
    let median = steps[steps.len() / 2];
    for (k, w) in log.t.windows(2).enumerate() {
        let step = w[1] - w[0];
        if (step - median).abs() > 0.01 * median {
            return Err((
                log.lines[k + 1],
                format!(
                    "the step to this row is {step} s, the log's is {median} s: estimating qd and qdd needs evenly spaced samples (log qd and qdd, or resample)"
                ),
            ));
        }
    }
    Ok(median)
}

/// Per joint: the signal low-passed forwards and backwards (zero phase), then its first
/// derivative and (when `second`) its second, by central differences (one-sided at the ends).
fn differentiate(
    signal: &[Vec<f64>],
    dt: f64,
    cutoff: f64,
    second: bool,
) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
    let rows = signal.len();
    let dof = signal[0].len();
    let mut first = vec![vec![0.0; dof]; rows];
    let mut other = vec![vec![0.0; dof]; rows];
    for j in 0..dof {
        let x: Vec<f64> = signal.iter().map(|r| r[j]).collect();
        let smooth = zero_phase_low_pass(&x, dt, cutoff);
        for (k, row) in first.iter_mut().enumerate() {
            row[j] = match k {
                0 => (-3.0 * smooth[0] + 4.0 * smooth[1] - smooth[2]) / (2.0 * dt),
                k if k == rows - 1 => {
                    (3.0 * smooth[k] - 4.0 * smooth[k - 1] + smooth[k - 2]) / (2.0 * dt)
                }
                k => (smooth[k + 1] - smooth[k - 1]) / (2.0 * dt),
            };
        }
        if second {
            for (k, row) in other.iter_mut().enumerate() {
                let c = k.clamp(1, rows - 2);
                row[j] = (smooth[c + 1] - 2.0 * smooth[c] + smooth[c - 1]) / (dt * dt);
            }
        }
    }
    (first, other)
}

/// Half the second derivative at the first sample, per sample^2, of a cubic fitted by least
/// squares to the first `len` samples of `x` (a cubic, so that the jerk over the fit does not
/// bias the curvature at the end).
fn start_curvature(x: &[f64], len: usize) -> f64 {
    let len = len.min(x.len());
    if len < 4 {
        return 0.0;
    }
    // In units of the fit's length, so that the normal equations stay well scaled.
    let scale = (len - 1) as f64;
    let mut normal = nalgebra::Matrix4::<f64>::zeros();
    let mut right = nalgebra::Vector4::<f64>::zeros();
    for (k, &v) in x[..len].iter().enumerate() {
        let u = k as f64 / scale;
        let basis = nalgebra::Vector4::new(1.0, u, u * u, u * u * u);
        normal += basis * basis.transpose();
        right += basis * (v - x[0]);
    }
    normal
        .lu()
        .solve(&right)
        .map_or(0.0, |c| c[2] / (scale * scale))
}

/// One end's extension, `pad` samples beyond `x[0]` (nearest first): the odd reflection
/// about the end point, which keeps the value and the slope there, plus the curvature the
/// signal has near its end, which the reflection alone would flip (and so the filtered
/// signal's acceleration would fall to zero at the ends of a log that starts moving).
fn extension(x: &[f64], pad: usize) -> Vec<f64> {
    let a = start_curvature(x, pad.max(4));
    (1..=pad)
        .map(|k| 2.0 * x[0] - x[k] + 2.0 * a * (k * k) as f64)
        .collect()
}

/// A second-order Butterworth low-pass (bilinear transform) run forwards, then backwards,
/// over the signal extended at both ends (see `extension`: so that the ends neither start from
/// rest nor lose their acceleration): no phase lag, twice the attenuation.
pub fn zero_phase_low_pass(x: &[f64], dt: f64, cutoff: f64) -> Vec<f64> {
    let n = x.len();
    if n == 0 {
        return Vec::new();
    }
    // Three periods of the cut-off (at least 18 samples), at most the signal: in floating
    // point, so that a cut-off far below the signal's rate cannot overflow the count.
    let periods = 3.0 * (1.0 / (cutoff * dt)).ceil().max(6.0);
    let pad = periods.min((n - 1) as f64) as usize;
    let reversed: Vec<f64> = x.iter().rev().copied().collect();
    let mut extended = Vec::with_capacity(n + 2 * pad);
    extended.extend(extension(x, pad).into_iter().rev());
    extended.extend_from_slice(x);
    extended.extend(extension(&reversed, pad));
    let k = (std::f64::consts::PI * cutoff * dt).tan();
    let norm = 1.0 / (1.0 + std::f64::consts::SQRT_2 * k + k * k);
    let b = [k * k * norm, 2.0 * k * k * norm, k * k * norm];
    let a = [
        2.0 * (k * k - 1.0) * norm,
        (1.0 - std::f64::consts::SQRT_2 * k + k * k) * norm,
    ];
    let run = |signal: &mut Vec<f64>| {
        let (mut x1, mut x2, mut y1, mut y2) = (signal[0], signal[0], signal[0], signal[0]);
        for v in signal.iter_mut() {
            let y = b[0] * *v + b[1] * x1 + b[2] * x2 - a[0] * y1 - a[1] * y2;
            (x2, x1, y2, y1) = (x1, *v, y1, y);
            *v = y;
        }
    };
    run(&mut extended);
    extended.reverse();
    run(&mut extended);
    extended.reverse();
    extended[pad..pad + n].to_vec()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_the_reader_would_drop_are_errors_naming_them() {
        let filter = DerivativeFilter::default();
        let good = log_text(100, 100.0, false);
        // A second `fz`: which one is the force?
        let twice = good.replacen("mz,note", "mz,fz", 1);
        let e = read_log("a.csv", &twice, 2, &filter)
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("a.csv:1: the header names `fz` twice (columns 6 and 10)"),
            "{e}"
        );
        // An extra column the reader does not use may repeat.
        let notes = good
            .replacen("mz,note", "mz,note,note", 1)
            .replace(",x\n", ",x,y\n");
        assert!(read_log("a.csv", &notes, 2, &filter).is_ok());
        // A log with more joints than the robot: q3 would be ignored.
        let three = good
            .replacen("q2,", "q2,q3,", 1)
            .lines()
            .enumerate()
            .map(|(k, line)| match k {
                0 => line.to_owned(),
                _ => line.replacen(",1,2,3,4,5,6,", ",0.1,1,2,3,4,5,6,", 1),
            })
            .collect::<Vec<_>>()
            .join("\n");
        let e = read_log("a.csv", &three, 2, &filter)
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("a.csv:1: the header has q3 but the robot has 2 joints"),
            "{e}"
        );
        let zero = good.replacen("note", "qd0", 1);
        let e = read_log("a.csv", &zero, 2, &filter)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("the header has qd0 but the robot has 2 joints"),
            "{e}"
        );
    }

    #[test]
    fn a_cutoff_the_log_cannot_show_is_an_error() {
        let good = log_text(100, 100.0, false);
        for cutoff in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let e = read_log("a.csv", &good, 2, &DerivativeFilter { cutoff_hz: cutoff })
                .unwrap_err()
                .to_string();
            assert!(
                e.starts_with("a.csv: the derivative filter's cut-off must be a positive"),
                "{cutoff}: {e}"
            );
        }
        // Slower than one period over the log's 0.99 s: the motion would be smoothed away.
        for cutoff in [1e-30, 0.5] {
            let e = read_log("a.csv", &good, 2, &DerivativeFilter { cutoff_hz: cutoff })
                .unwrap_err()
                .to_string();
            assert!(e.contains("would smooth the motion away"), "{cutoff}: {e}");
        }
        assert!(read_log("a.csv", &good, 2, &DerivativeFilter { cutoff_hz: 2.0 }).is_ok());
        // The filter itself takes any input without overflowing.
        assert!(zero_phase_low_pass(&[], 0.01, 5.0).is_empty());
        assert_eq!(zero_phase_low_pass(&[2.0], 0.01, 1e-30), vec![2.0]);
    }

    fn log_text(rows: usize, rate: f64, with_rates: bool) -> String {
        let mut text = String::from(if with_rates {
            "t,q1,q2,qd1,qd2,qdd1,qdd2,fx,fy,fz,mx,my,mz,note\n"
        } else {
            "t,q1,q2,fx,fy,fz,mx,my,mz,note\n"
        });
        for k in 0..rows {
            let t = k as f64 / rate;
            let w = std::f64::consts::PI; // 0.5 Hz
            let (q1, q2) = ((w * t).sin(), 0.5 * (2.0 * w * t).cos());
            if with_rates {
                text += &format!("{t},{q1},{q2},0,0,0,0,1,2,3,4,5,6,x\n");
            } else {
                text += &format!("{t},{q1},{q2},1,2,3,4,5,6,x\n");
            }
        }
        text
    }

    /// q = sin(pi t): the estimated qd and qdd are pi cos(pi t) and -pi^2 sin(pi t), to a
    /// small fraction of their amplitude away from the ends (the filter's 20 Hz leaves 0.5 Hz
    /// untouched and adds no lag).
    #[test]
    fn derivatives_from_q_have_no_lag() {
        let log = read_log(
            "a.csv",
            &log_text(4000, 1000.0, false),
            2,
            &DerivativeFilter::default(),
        )
        .unwrap();
        assert_eq!(log.estimated, Derivatives::Both);
        assert_eq!(
            log.wrench.as_ref().unwrap()[10],
            [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]
        );
        assert!(log.tau.is_none());
        let pi = std::f64::consts::PI;
        for k in 200..3800 {
            let t = log.t[k];
            assert!(
                (log.qd[k][0] - pi * (pi * t).cos()).abs() < 1e-4 * pi,
                "{k}"
            );
            assert!(
                (log.qdd[k][0] + pi * pi * (pi * t).sin()).abs() < 1e-3 * pi * pi,
                "{k}"
            );
        }
        assert_eq!(log.lines[0], 2);
    }

    /// A log that starts and ends moving and accelerating, q = sin(pi t + 0.7) over 4.3 s: the
    /// ends' acceleration is kept (an odd reflection alone pulled it towards zero there, an
    /// error of 91 % of the amplitude at the first row), and the interior is as before.
    #[test]
    fn derivatives_keep_the_ends_acceleration() {
        let pi = std::f64::consts::PI;
        let rows = 4300;
        let mut text = String::from("t,q1,fx,fy,fz,mx,my,mz\n");
        for k in 0..rows {
            let t = k as f64 / 1000.0;
            text += &format!("{t},{},0,0,0,0,0,0\n", (pi * t + 0.7).sin());
        }
        let log = read_log("ends.csv", &text, 1, &DerivativeFilter::default()).unwrap();
        let qdd = |t: f64| -pi * pi * (pi * t + 0.7).sin();
        let qd = |t: f64| pi * (pi * t + 0.7).cos();
        let worst = |range: std::ops::Range<usize>, f: &dyn Fn(usize) -> f64| {
            range.map(f).fold(0.0f64, f64::max)
        };
        let ends = |f: &dyn Fn(usize) -> f64, samples: std::ops::Range<usize>| {
            let (from, to) = (samples.start, samples.end);
            worst(from..to, f).max(worst(rows - to..rows - from, f))
        };
        let qdd_error = |k: usize| (log.qdd[k][0] - qdd(log.t[k])).abs() / (pi * pi);
        let qd_error = |k: usize| (log.qd[k][0] - qd(log.t[k])).abs() / pi;
        // The first and last rows: 2 % (the reflection alone: 91 %), within 2e-3 from the
        // 20th row in.
        assert!(
            ends(&qdd_error, 0..20) < 0.025,
            "{}",
            ends(&qdd_error, 0..20)
        );
        assert!(
            ends(&qdd_error, 20..150) < 2e-3,
            "{}",
            ends(&qdd_error, 20..150)
        );
        assert!(
            ends(&qd_error, 0..150) < 5e-4,
            "{}",
            ends(&qd_error, 0..150)
        );
        assert!(worst(150..rows - 150, &qdd_error) < 1e-3);
    }

    /// The text with field `field` of file line `line` (1-based) set to `value`.
    fn edit(text: &str, line: usize, field: usize, value: &str) -> String {
        let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
        let mut fields: Vec<&str> = lines[line - 1].split(',').collect();
        fields[field] = value;
        lines[line - 1] = fields.join(",");
        lines.join("\n") + "\n"
    }

    #[test]
    fn bad_logs_are_errors_with_their_line() {
        let filter = DerivativeFilter::default();
        let good = log_text(100, 100.0, true);
        assert_eq!(
            read_log("a.csv", &good, 2, &filter).unwrap().estimated,
            Derivatives::Logged
        );
        let bad = edit(&good, 7, 1, "nan_here");
        let e = read_log("a.csv", &bad, 2, &filter).unwrap_err().to_string();
        assert!(
            e.starts_with("a.csv:7: column `q1`: `nan_here` is not a finite number"),
            "{e}"
        );
        let e = read_log("a.csv", &good, 3, &filter)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("a.csv:1: the header lacks q3"), "{e}");
        let backwards = edit(&good, 7, 0, "0.01");
        let e = read_log("a.csv", &backwards, 2, &filter)
            .unwrap_err()
            .to_string();
        assert!(e.contains(":7: t = 0.01 s does not increase"), "{e}");
        let partial = good.replacen("qd2,", "speed,", 1);
        let e = read_log("a.csv", &partial, 2, &filter)
            .unwrap_err()
            .to_string();
        assert!(e.contains("some of qd1..qd2 but not all"), "{e}");
        let uneven = edit(&log_text(100, 100.0, false), 7, 0, "0.0505");
        let e = read_log("a.csv", &uneven, 2, &filter)
            .unwrap_err()
            .to_string();
        assert!(e.contains(":7: the step to this row"), "{e}");
        let short_row = edit(&good, 7, 13, "x,extra");
        assert!(read_log("a.csv", &short_row, 2, &filter)
            .unwrap_err()
            .line
            .is_some());
    }

    #[test]
    fn joint_torques_and_the_sensor_are_each_optional_but_not_both() {
        let filter = DerivativeFilter::default();
        let good = log_text(100, 100.0, false);
        // tau only: read; the sensor's readings then are an error naming its columns.
        let torques = good.replacen("fx,fy,fz,mx,my,mz", "tau1,tau2,b,c,d,e", 1);
        let log = read_log("a.csv", &torques, 2, &filter).unwrap();
        assert!(log.wrench.is_none());
        assert_eq!(log.tau.as_ref().unwrap()[3], vec![1.0, 2.0]);
        let e = log.wrench_readings().unwrap_err();
        assert!(e.starts_with("the log has no fx..mz columns"), "{e}");
        // Both.
        let both = good
            .replacen("note", "tau2,tau1", 1)
            .replace(",x\n", ",7,8\n");
        let log = read_log("a.csv", &both, 2, &filter).unwrap();
        assert_eq!(log.tau.as_ref().unwrap()[0], vec![8.0, 7.0]);
        assert_eq!(log.wrench.as_ref().unwrap()[0][5], 6.0);
        // Neither.
        let neither = good.replacen("fx,fy,fz,mx,my,mz", "a,b,c,d,e,f", 1);
        let e = read_log("a.csv", &neither, 2, &filter)
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("a.csv:1: the header has neither the sensor's fx, fy, fz, mx, my, mz nor the joint torques tau1..tau2"),
            "{e}"
        );
        // Some but not all, twice, for a joint the robot lacks.
        for (header, said) in [
            (
                "tau1,tau2,fz,mx,my,mz",
                "some of fx, fy, fz, mx, my, mz but not all",
            ),
            (
                "tau1,fy,fz,mx,my,mz",
                "some of fx, fy, fz, mx, my, mz but not all",
            ),
            ("tau1,b,c,d,e,f", "some of tau1..tau2 but not all"),
            (
                "tau1,tau2,tau1,d,e,f",
                "names `tau1` twice (columns 4 and 6)",
            ),
            (
                "tau1,tau2,tau3,d,e,f",
                "the header has tau3 but the robot has 2 joints",
            ),
        ] {
            let text = good.replacen("fx,fy,fz,mx,my,mz", header, 1);
            let e = read_log("a.csv", &text, 2, &filter)
                .unwrap_err()
                .to_string();
            assert!(
                e.starts_with("a.csv:1: ") && e.contains(said),
                "{header}: {e}"
            );
        }
    }
}
