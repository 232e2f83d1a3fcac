//! Robot logs for identification (`docs/identification.md`): CSV with a header, columns found
//! by name, SI units. `t` and `q1..qN` are required, and at least one of the raw sensor
//! reading `fx, fy, fz, mx, my, mz` in {S} and the joint torques `tau1..tauN`; `qd1..qdN` and
//! `qdd1..qddN` are optional, and when absent are estimated from q offline: a zero-phase
//! low-pass (second-order Butterworth run forwards and backwards) and central differences, on a
//! uniform grid interpolated from the rows when their time stamps are uneven. A row that
//! repeats the row before it while the robot moves (the logger missed a cycle) has its state
//! interpolated from the rows around it; its readings are kept. Other columns are ignored. A
//! bad row is an error with its line number; nothing is dropped. [`LogReport`] says what the
//! reader found.

use std::fmt;

mod columns;
mod velocity_lag;
pub use columns::{log_from_columns, LogColumns};
pub use velocity_lag::VelocityLag;

/// A log's rows, in SI units.
#[derive(Clone, Debug, PartialEq)]
pub struct Log {
    pub t: Vec<f64>,
    /// Joint positions; those of [`LogReport::repeated_rows`] interpolated from the rows
    /// around them.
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
    /// What the reader found in the log and did about it.
    pub report: LogReport,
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

/// Where the log's qd and qdd came from, as a report says it.
impl fmt::Display for Derivatives {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Derivatives::Logged => "as logged",
            Derivatives::Acceleration => "from the logged qd (qdd its filtered derivative)",
            Derivatives::Both => "estimated from q (zero-phase filter)",
        })
    }
}

/// The steps between consecutive rows' time stamps, s.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TimeSteps {
    pub min: f64,
    pub median: f64,
    pub max: f64,
}

/// What the reader found in a log (a real logger's warts) and did about it; [`Log::notes`]
/// puts it in words.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LogReport {
    pub time_steps: TimeSteps,
    /// Whether the derivatives were estimated on a uniform grid interpolated from the rows
    /// (their time stamps are uneven: a step off the median by more than 1 %).
    pub resampled: bool,
    /// The rows (indices into the log's vectors) that repeat the row before them while the
    /// robot moves, a cycle the logger missed: their q (and logged qd, qdd) are interpolated
    /// from the rows around them, their readings kept.
    pub repeated_rows: Vec<usize>,
    /// The fewest significant digits a moving joint's q column is written with (each column's
    /// being the most any of its values shows); `None` if no joint moves or the log was not
    /// read from text.
    pub position_digits: Option<usize>,
    /// The coarsest rounding step those digits leave in q at its largest magnitude, rad (m
    /// for a prismatic joint).
    pub position_step: Option<f64>,
    /// How far the logged qd lags the derivative of q (a controller's own, causally filtered
    /// velocity), when qdd was estimated from qd and the lag is significant: taken out of qd
    /// before (each row's qd is the logged one's that much later).
    pub velocity_lag: Option<VelocityLag>,
    /// The cut-off of the derivative filter, Hz, if any derivative was estimated.
    pub cutoff_hz: Option<f64>,
    /// What the rounding of q adds to the estimated qdd, rad/s^2 RMS (white rounding noise
    /// through the filter and two differences), if qdd was estimated from q.
    pub rounding_qdd_noise: Option<f64>,
}

/// Fewer significant digits than this in q are worth a note: their rounding shows in qdd.
pub const FEW_POSITION_DIGITS: usize = 6;

impl Log {
    /// The sensor's readings, or why there are none.
    pub fn wrench_readings(&self) -> Result<&[[f64; 6]], String> {
        self.wrench.as_deref().ok_or_else(|| {
            "the log has no fx..mz columns; this needs the base sensor's readings fx, fy, fz, \
             mx, my, mz (the joint torques tau1..tauN are read but not used here)"
                .to_owned()
        })
    }

    /// One line per finding of [`LogReport`]: a summary, then each wart and what was done
    /// about it.
    pub fn notes(&self) -> Vec<String> {
        let report = &self.report;
        let ms = |s: f64| format!("{:.3} ms", s * 1e3);
        let steps = &report.time_steps;
        let digits = report
            .position_digits
            .map_or("unknown".to_owned(), |d| d.to_string());
        let mut notes = vec![format!(
            "Log: time steps {} to {} (median {}); {} repeated rows; q written with {digits} significant digits",
            ms(steps.min),
            ms(steps.max),
            ms(steps.median),
            report.repeated_rows.len()
        )];
        if report.resampled {
            let what = match self.estimated {
                Derivatives::Acceleration => "qdd was estimated from qd",
                _ => "qd and qdd were estimated from q",
            };
            notes.push(format!(
                "Log: the time steps are uneven (off the median by over 1 %): {what} on a uniform grid of about {} (cubic interpolation), then interpolated back to each row's time",
                ms(steps.median)
            ));
        }
        if let Some(lag) = report.velocity_lag {
            let ms = |s: f64| format!("{:.2} ms", s * 1e3);
            notes.push(format!(
                "Log: the logged qd lags the derivative of q by {} (+- {}; a controller's own filtered velocity): each row's qd taken from {} later in the log (cubic interpolation) before estimating qdd",
                ms(lag.seconds),
                ms(lag.deviation),
                ms(lag.seconds)
            ));
        }
        if let Some(&first) = report.repeated_rows.first() {
            let state = match self.estimated {
                Derivatives::Both => "q",
                Derivatives::Acceleration => "q and qd",
                Derivatives::Logged => "q, qd and qdd",
            };
            notes.push(format!(
                "Log: {} rows repeat the row before them while the robot moves (the logger missed a cycle; the first at line {}): their {state} interpolated from the rows around them, their readings kept",
                report.repeated_rows.len(),
                self.lines.get(first).copied().unwrap_or(0)
            ));
        }
        if let (Some(d), Some(step)) = (report.position_digits, report.position_step) {
            if d <= FEW_POSITION_DIGITS {
                let noise = match (report.rounding_qdd_noise, report.cutoff_hz) {
                    (Some(noise), Some(cutoff)) => format!(
                        ": expect about {noise:.1e} rad/s^2 RMS of rounding noise in the estimated qdd (at {cutoff} Hz; it grows with the cut-off's 2.5th power); log q with more digits, or qd and qdd"
                    ),
                    _ => String::new(),
                };
                notes.push(format!(
                    "Log: q has only {d} significant digits (rounding steps up to {step:.0e}){noise}"
                ));
            }
        }
        notes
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

/// A log larger than this (16 GiB) is refused unread: the most rows `dh excite` writes, 10
/// million, of a 7-joint robot with its wrench (28 columns of at most 23 characters) are some
/// 6.5 GB.
pub const MAX_LOG_BYTES: u64 = 1 << 34;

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
    let log = read_rows(&mut reader, &columns, &at)?;
    prepare(log, filter, &at)
}

/// What both readers (text, [`log_from_columns`]) do with the rows read: enough of them, the
/// time steps, the repeated rows interpolated, the derivatives not logged estimated.
fn prepare(mut log: Log, filter: &DerivativeFilter, at: &Located) -> Result<Log, LogError> {
    if log.t.len() < 3 {
        return Err(at.error(
            None,
            format!(
                "{} rows; identification needs many (a log of the robot moving)",
                log.t.len()
            ),
        ));
    }
    log.report.time_steps = time_steps(&log.t);
    let repeated = repeated_rows(&log);
    interpolate_rows(&mut log, &repeated);
    log.report.repeated_rows = repeated;
    estimate_derivatives(&mut log, filter, at)?;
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

/// The significant digits a number's text carries: `1.23450` 6, `-0.00120` 3, `4e-3` 1, `0` 0.
fn significant_digits(text: &str) -> usize {
    let mantissa = text.split(['e', 'E']).next().unwrap_or("");
    (mantissa.bytes().filter(u8::is_ascii_digit))
        .skip_while(|&d| d == b'0')
        .count()
}

/// Per q column, the most significant digits any value is written with and the range of the
/// values: how finely the logger rounds q.
struct PositionText {
    digits: Vec<usize>,
    low: Vec<f64>,
    high: Vec<f64>,
}

impl PositionText {
    fn new(dof: usize) -> Self {
        PositionText {
            digits: vec![0; dof],
            low: vec![f64::INFINITY; dof],
            high: vec![f64::NEG_INFINITY; dof],
        }
    }

    fn add(&mut self, joint: usize, text: &str, value: f64) {
        self.digits[joint] = self.digits[joint].max(significant_digits(text));
        self.low[joint] = self.low[joint].min(value);
        self.high[joint] = self.high[joint].max(value);
    }

    /// The fewest digits among the moving joints' columns (a joint at rest may be written
    /// `0`), and the coarsest rounding step they leave: one unit of the last digit at the
    /// column's largest magnitude.
    fn precision(&self) -> (Option<usize>, Option<f64>) {
        let moving = (0..self.digits.len()).filter(|&j| self.high[j] > self.low[j]);
        let steps: Vec<(usize, f64)> = moving
            .map(|j| {
                let largest = self.low[j].abs().max(self.high[j].abs());
                let digits = self.digits[j];
                let step = 10f64.powf(largest.log10().floor() + 1.0 - digits as f64);
                (digits, step)
            })
            .collect();
        (
            steps.iter().map(|s| s.0).min(),
            steps.iter().map(|s| s.1).reduce(f64::max),
        )
    }
}

/// Every row, each value a finite number and t increasing, and the digits q is written with;
/// the derivatives not logged are left empty.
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
        report: LogReport::default(),
    };
    let mut positions = PositionText::new(columns.q.len());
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
        let q = values(&columns.q)?;
        for (j, (&column, &v)) in columns.q.iter().zip(&q).enumerate() {
            positions.add(j, record.get(column).unwrap_or(""), v);
        }
        log.q.push(q);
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
    (log.report.position_digits, log.report.position_step) = positions.precision();
    Ok(log)
}

/// The smallest, median and largest step between consecutive stamps.
fn time_steps(t: &[f64]) -> TimeSteps {
    let mut steps: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    steps.sort_by(f64::total_cmp);
    TimeSteps {
        min: steps.first().copied().unwrap_or(0.0),
        median: steps.get(steps.len() / 2).copied().unwrap_or(0.0),
        max: steps.last().copied().unwrap_or(0.0),
    }
}

/// How far the speed out of a run of repeated rows may differ from the speed into it, as a
/// factor, for the run to be a missed cycle of a moving joint. A joint creeping slower than
/// one rounding step per row also leaves rows unchanged, but then the step out spreads over
/// two rows or more where the step in took one: half the speed or less.
const MISSED_CYCLE_SPEED_RATIO: f64 = 1.5;

/// The rows that repeat the row before them because the logger missed a cycle: every q (and
/// qd, if logged) exactly the previous row's while the robot moves. A robot at rest repeats
/// its q too, so a run of such rows counts only when
/// - qd is logged and some joint's is not zero (a controller's velocity is not exactly
///   repeated while it moves, nor is it zero), or
/// - without qd, some joint moves into the run and out of it in the same direction at about
///   the same speed ([`MISSED_CYCLE_SPEED_RATIO`]): not a robot starting, stopping or
///   reversing, nor a joint creeping by rounding steps. At the log's ends this cannot be
///   told, and the rows are kept as logged.
fn repeated_rows(log: &Log) -> Vec<usize> {
    let rows = log.t.len();
    let same =
        |k: usize| log.q[k] == log.q[k - 1] && (log.qd.is_empty() || log.qd[k] == log.qd[k - 1]);
    let mut repeated = Vec::new();
    let mut start = 1;
    while start < rows {
        if !same(start) {
            start += 1;
            continue;
        }
        let mut end = start + 1;
        while end < rows && same(end) {
            end += 1;
        }
        if missed_cycle(log, start, end, &repeated) {
            repeated.extend(start..end);
        }
        start = end;
    }
    repeated
}

/// Whether rows `start..end`, each the same as row `start - 1`, are cycles the logger missed
/// (see [`repeated_rows`]); `earlier` are those found before them.
fn missed_cycle(log: &Log, start: usize, end: usize, earlier: &[usize]) -> bool {
    let last = start - 1;
    if !log.qd.is_empty() {
        return log.qd[last].iter().any(|&v| v != 0.0);
    }
    if last == 0 || end >= log.t.len() {
        return false;
    }
    // The speed into the run from the row before `last` whose q is real: one that repeated
    // its own predecessor would double it.
    let mut before = last - 1;
    while before > 0 && earlier.binary_search(&before).is_ok() {
        before -= 1;
    }
    let (q, t) = (&log.q, &log.t);
    (0..q[last].len()).any(|j| {
        let into = (q[last][j] - q[before][j]) / (t[last] - t[before]);
        let out = (q[end][j] - q[last][j]) / (t[end] - t[last]);
        let ratio = out / into;
        into != 0.0 && ratio > 1.0 / MISSED_CYCLE_SPEED_RATIO && ratio < MISSED_CYCLE_SPEED_RATIO
    })
}

/// The cubic through the (up to) four knots nearest `t`, two either side where there are, at
/// `t`; `times` increasing, `value(i)` the value at `times[i]`, at least one knot.
fn cubic_at(times: &[f64], value: impl Fn(usize) -> f64, t: f64) -> f64 {
    let after = times.partition_point(|&s| s <= t);
    let width = times.len().min(4);
    let start = after.saturating_sub(2).min(times.len() - width);
    let window = start..start + width;
    window
        .clone()
        .map(|i| {
            let weight: f64 = (window.clone())
                .filter(|&j| j != i)
                .map(|j| (t - times[j]) / (times[i] - times[j]))
                .product();
            weight * value(i)
        })
        .sum()
}

/// Gives the `repeated` rows' q (and logged qd, qdd) from a cubic through the other rows
/// around them, at their own time: a missed cycle's state is the previous row's, stale by a
/// step, under readings that are the new row's.
fn interpolate_rows(log: &mut Log, repeated: &[usize]) {
    if repeated.is_empty() {
        return;
    }
    let mut is_repeated = vec![false; log.t.len()];
    for &k in repeated {
        is_repeated[k] = true;
    }
    let kept: Vec<usize> = (0..log.t.len()).filter(|&k| !is_repeated[k]).collect();
    let times: Vec<f64> = kept.iter().map(|&k| log.t[k]).collect();
    for signal in [&mut log.q, &mut log.qd, &mut log.qdd] {
        if signal.is_empty() {
            continue;
        }
        for &k in repeated {
            let row: Vec<f64> = (0..signal[k].len())
                .map(|j| cubic_at(&times, |i| signal[kept[i]][j], log.t[k]))
                .collect();
            signal[k] = row;
        }
    }
}

/// Fills in the derivatives the log does not have, from q (or qd): on the rows themselves if
/// evenly spaced (each step within 1 % of the median), otherwise on a uniform grid
/// interpolated from them.
fn estimate_derivatives(
    log: &mut Log,
    filter: &DerivativeFilter,
    at: &Located,
) -> Result<(), LogError> {
    if log.estimated == Derivatives::Logged {
        return Ok(());
    }
    check_cutoff(filter.cutoff_hz, log, at)?;
    let median = log.report.time_steps.median;
    let uneven = (log.t.windows(2)).any(|w| ((w[1] - w[0]) - median).abs() > 0.01 * median);
    let grid = uneven.then(|| Grid::spanning(&log.t, median));
    let step = grid.as_ref().map_or(median, |g| g.step);
    let cutoff = filter.cutoff_hz.min(0.4 / step);
    check_gaps(log, cutoff, at)?;
    let second = log.estimated == Derivatives::Both;
    if !second {
        let lag = velocity_lag::velocity_lag(log, grid.as_ref(), step, cutoff);
        if let Some(lag) = lag.filter(|lag| lag.significant(step)) {
            velocity_lag::remove_lag(log, lag.seconds);
            log.report.velocity_lag = Some(lag);
        }
    }
    let signal = if second { &log.q } else { &log.qd };
    let (first, other) = match &grid {
        None => differentiate(signal, step, cutoff, second),
        Some(grid) => grid.differentiate(&log.t, signal, cutoff, second),
    };
    if second {
        log.qd = first;
        log.qdd = other;
        log.report.rounding_qdd_noise = log
            .report
            .position_step
            .map(|rounding| rounding_qdd_noise(rounding, cutoff, step));
    } else {
        log.qdd = first;
    }
    log.report.resampled = uneven;
    log.report.cutoff_hz = Some(cutoff);
    Ok(())
}

/// The RMS that rounding q to steps of `rounding` adds to qdd estimated at `cutoff` Hz from
/// samples `step` s apart: uniform rounding noise (variance rounding^2 / 12, white up to half
/// the sampling rate) through the zero-phase filter (power gain 1 / (1 + (f/fc)^4)^2) and two
/// differences ((2 pi f)^4): the integral gives rounding (2 pi fc)^2 sqrt(pi sqrt(2) / 96 fc
/// step).
pub fn rounding_qdd_noise(rounding: f64, cutoff: f64, step: f64) -> f64 {
    let pi = std::f64::consts::PI;
    rounding
        * (2.0 * pi * cutoff).powi(2)
        * (pi * std::f64::consts::SQRT_2 / 96.0 * cutoff * step).sqrt()
}

/// Between two rows whose positions are known (a repeated row's are not), at most half a
/// period of the filter's cut-off: the motion the filter keeps must be sampled to be known.
fn check_gaps(log: &Log, cutoff: f64, at: &Located) -> Result<(), LogError> {
    let longest = 0.5 / cutoff;
    let repeated = &log.report.repeated_rows;
    let mut next_repeated = repeated.iter().peekable();
    let mut previous = 0;
    for k in 1..log.t.len() {
        if next_repeated.next_if_eq(&&k).is_some() {
            continue;
        }
        let gap = log.t[k] - log.t[previous];
        if gap > longest {
            return Err(at.error(
                Some(log.lines[k]),
                format!(
                    "{:.1} ms since the last row with a position of its own (line {}; a repeated row has none): the derivatives at {cutoff} Hz need one at least every {:.1} ms (half a period of the cut-off); split the log there, lower the cut-off, or log qd and qdd",
                    gap * 1e3,
                    log.lines[previous],
                    longest * 1e3
                ),
            ));
        }
        previous = k;
    }
    Ok(())
}

/// A uniform grid over a log's time span, about as fine as its median step.
struct Grid {
    step: f64,
    times: Vec<f64>,
}

impl Grid {
    /// From the first to the last stamp in steps of about `median` s (no finer than a quarter
    /// of the mean step, so that a log of bunched rows cannot ask for a huge grid).
    fn spanning(t: &[f64], median: f64) -> Self {
        let (start, span) = (t[0], t[t.len() - 1] - t[0]);
        let intervals = ((span / median).round() as usize).clamp(2, 4 * (t.len() - 1));
        let step = span / intervals as f64;
        let times = (0..=intervals).map(|i| start + i as f64 * step).collect();
        Grid { step, times }
    }

    /// [`differentiate`] of `signal` (rows at the stamps `t`) on the grid, a joint at a time:
    /// its signal interpolated onto the grid (cubic), filtered and differentiated there, the
    /// derivatives interpolated back to the stamps (cubic again).
    fn differentiate(
        &self,
        t: &[f64],
        signal: &[Vec<f64>],
        cutoff: f64,
        second: bool,
    ) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
        let dof = signal[0].len();
        let mut first = vec![vec![0.0; dof]; t.len()];
        let mut other = vec![vec![0.0; dof]; t.len()];
        for j in 0..dof {
            let on_grid: Vec<f64> = (self.times.iter())
                .map(|&g| cubic_at(t, |i| signal[i][j], g))
                .collect();
            let (d1, d2) = differentiate_joint(&on_grid, self.step, cutoff, second);
            for (k, &stamp) in t.iter().enumerate() {
                first[k][j] = cubic_at(&self.times, |i| d1[i], stamp);
                if second {
                    other[k][j] = cubic_at(&self.times, |i| d2[i], stamp);
                }
            }
        }
        (first, other)
    }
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
        let (d1, d2) = differentiate_joint(&x, dt, cutoff, second);
        for (k, row) in first.iter_mut().enumerate() {
            row[j] = d1[k];
        }
        if second {
            for (k, row) in other.iter_mut().enumerate() {
                row[j] = d2[k];
            }
        }
    }
    (first, other)
}

/// [`differentiate`] of one joint's samples `dt` apart (at least three): the first derivative
/// and, when `second`, the second (empty otherwise).
fn differentiate_joint(x: &[f64], dt: f64, cutoff: f64, second: bool) -> (Vec<f64>, Vec<f64>) {
    let rows = x.len();
    let smooth = zero_phase_low_pass(x, dt, cutoff);
    let first = (0..rows)
        .map(|k| match k {
            0 => (-3.0 * smooth[0] + 4.0 * smooth[1] - smooth[2]) / (2.0 * dt),
            k if k == rows - 1 => {
                (3.0 * smooth[k] - 4.0 * smooth[k - 1] + smooth[k - 2]) / (2.0 * dt)
            }
            k => (smooth[k + 1] - smooth[k - 1]) / (2.0 * dt),
        })
        .collect();
    let other = match second {
        true => (0..rows)
            .map(|k| {
                let c = k.clamp(1, rows - 2);
                (smooth[c + 1] - 2.0 * smooth[c] + smooth[c - 1]) / (dt * dt)
            })
            .collect(),
        false => Vec::new(),
    };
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
        // Evenly spaced, nothing repeated, full precision: nothing to report but the summary.
        assert!(!log.report.resampled);
        assert!(log.report.repeated_rows.is_empty());
        assert!(log.report.position_digits.unwrap() >= 15);
        assert_eq!(log.notes().len(), 1, "{:?}", log.notes());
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
        // Uneven stamps are read (on a uniform grid), up to a gap the filter cannot bridge:
        // half a period of its 20 Hz, 25 ms, here between lines 6 and 7 (0.04 and 0.07 s).
        let uneven = edit(&log_text(100, 100.0, false), 7, 0, "0.0505");
        assert!(
            read_log("a.csv", &uneven, 2, &filter)
                .unwrap()
                .report
                .resampled
        );
        let gap: String = (log_text(100, 100.0, false).lines())
            .enumerate()
            .filter(|(k, _)| ![6, 7].contains(k))
            .map(|(_, line)| format!("{line}\n"))
            .collect();
        let e = read_log("a.csv", &gap, 2, &filter).unwrap_err().to_string();
        assert!(
            e.starts_with("a.csv:7: 30.0 ms since the last row with a position of its own (line 6; a repeated row has none): the derivatives at 20 Hz need one at least every 25.0 ms"),
            "{e}"
        );
        assert!(
            read_log("a.csv", &gap, 2, &DerivativeFilter { cutoff_hz: 10.0 }).is_ok(),
            "a lower cut-off bridges it"
        );
        let short_row = edit(&good, 7, 13, "x,extra");
        assert!(read_log("a.csv", &short_row, 2, &filter)
            .unwrap_err()
            .line
            .is_some());
    }

    #[test]
    fn significant_digits_are_counted_from_the_text() {
        for (text, digits) in [
            ("1.23450", 6),
            ("-0.00120", 3),
            ("4e-3", 1),
            ("0", 0),
            ("-1.5E+2", 2),
            ("0.30000000000000004", 17),
        ] {
            assert_eq!(significant_digits(text), digits, "{text}");
        }
    }

    /// The synthetic motion of the warts tests: three joints, sines of 0.5, 0.8 and 1.3 Hz,
    /// two of them about offsets that keep |q| near 1 (so that six significant digits round
    /// by 1e-5 or 1e-6 rad). Per joint: q, qd, qdd at `t`.
    fn motion(t: f64) -> [[f64; 3]; 3] {
        let tau = 2.0 * std::f64::consts::PI;
        let joint = |offset: f64, amplitude: f64, hz: f64, phase: f64| {
            let (w, angle) = (tau * hz, tau * hz * t + phase);
            [
                offset + amplitude * angle.sin(),
                amplitude * w * angle.cos(),
                -amplitude * w * w * angle.sin(),
            ]
        };
        [
            joint(0.5, 0.8, 0.5, 0.0),
            joint(-1.2, 0.6, 0.8, 1.87),
            joint(0.0, 0.3, 1.3, 1.0),
        ]
    }

    /// The warts a real logger adds, each on or off.
    #[derive(Clone, Copy)]
    struct Warts {
        /// Steps of 0.7 to 1.3 ms, and 3 % of them late, 1.3 to 9 ms, instead of 1 ms.
        jitter: bool,
        /// The fraction of rows that repeat the row before's q (a missed cycle).
        repeated: f64,
        /// q written with this many significant digits, instead of in full.
        digits: Option<usize>,
    }

    const CLEAN: Warts = Warts {
        jitter: false,
        repeated: 0.0,
        digits: None,
    };

    const ALL_WARTS: Warts = Warts {
        jitter: true,
        repeated: 0.01,
        digits: Some(6),
    };

    /// A 10 s log of [`motion`] with `warts`: its text, the rows made to repeat, and the q
    /// as written (stale where repeated). The readings are real at every row: the sensor
    /// reads t, and tau_j is 100 times joint j's true qdd.
    fn warty_log(warts: Warts, seed: u64) -> (String, Vec<usize>, Vec<Vec<f64>>) {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let mut text = String::from("t,q1,q2,q3,fx,fy,fz,mx,my,mz,tau1,tau2,tau3\n");
        let (mut t, mut k) = (0.0, 0);
        let mut repeated = Vec::new();
        let mut written: Vec<Vec<f64>> = Vec::new();
        while t < 10.0 {
            let state = motion(t);
            let q: Vec<f64> = if k >= 2 && rng.random_bool(warts.repeated) {
                repeated.push(k);
                written[k - 1].clone()
            } else {
                (state.iter())
                    .map(|s| match warts.digits {
                        Some(d) => format!("{:.*e}", d - 1, s[0]).parse().unwrap(),
                        None => s[0],
                    })
                    .collect()
            };
            let tau: Vec<String> = state.iter().map(|s| (100.0 * s[2]).to_string()).collect();
            let q_text: Vec<String> = q.iter().map(f64::to_string).collect();
            text += &format!("{t},{},{t},0,0,0,0,0,{}\n", q_text.join(","), tau.join(","));
            written.push(q);
            k += 1;
            t = match warts.jitter {
                false => k as f64 / 1000.0,
                true if rng.random_bool(0.03) => t + rng.random_range(1.3e-3..9e-3),
                true => t + rng.random_range(0.7e-3..1.3e-3),
            };
        }
        (text, repeated, written)
    }

    /// Per joint: the RMS error of the estimated qd and qdd against the motion's, as
    /// fractions of their amplitudes, over the rows 0.2 s or more from the ends.
    fn derivative_errors(t: &[f64], qd: &[Vec<f64>], qdd: &[Vec<f64>]) -> [[f64; 2]; 3] {
        let rows: Vec<usize> = (0..t.len())
            .filter(|&k| t[k] > 0.2 && t[k] < t[t.len() - 1] - 0.2)
            .collect();
        let tau = 2.0 * std::f64::consts::PI;
        let amplitudes = [(0.8, 0.5), (0.6, 0.8), (0.3, 1.3)]
            .map(|(a, hz): (f64, f64)| [a * tau * hz, a * (tau * hz).powi(2)]);
        std::array::from_fn(|j| {
            std::array::from_fn(|order| {
                let estimate = [qd, qdd][order];
                let sum: f64 = (rows.iter())
                    .map(|&k| (estimate[k][j] - motion(t[k])[j][order + 1]).powi(2))
                    .sum();
                (sum / rows.len() as f64).sqrt() / amplitudes[j][order]
            })
        })
    }

    /// The alternative to resampling: each joint filtered as if its rows were `step` apart,
    /// then differentiated by central differences on the rows' real stamps (the end rows are
    /// left at zero; they are not scored).
    fn filtered_as_even(t: &[f64], q: &[Vec<f64>], step: f64) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
        let rows = t.len();
        let mut qd = vec![vec![0.0; 3]; rows];
        let mut qdd = vec![vec![0.0; 3]; rows];
        for j in 0..3 {
            let x: Vec<f64> = q.iter().map(|r| r[j]).collect();
            let y = zero_phase_low_pass(&x, step, 20.0);
            for k in 1..rows - 1 {
                let (h1, h2) = (t[k] - t[k - 1], t[k + 1] - t[k]);
                let spread = h1 * h2 * (h1 + h2);
                qd[k][j] =
                    (h1 * h1 * y[k + 1] - h2 * h2 * y[k - 1] + (h2 * h2 - h1 * h1) * y[k]) / spread;
                qdd[k][j] = 2.0 * (h1 * y[k + 1] - (h1 + h2) * y[k] + h2 * y[k - 1]) / spread;
            }
        }
        (qd, qdd)
    }

    fn worst(errors: &[[f64; 2]; 3], order: usize) -> f64 {
        errors.iter().map(|e| e[order]).fold(0.0, f64::max)
    }

    /// A 1 kHz log as a real logger writes it: stamps 0.7 to 9 ms apart, 1 % of the rows
    /// repeating the row before, q rounded to six significant digits (the old reader refused
    /// it: uneven steps). Its qd and qdd are the motion's to the rounding noise the report
    /// predicts (seed 1: qd within 2.1e-5 of its amplitude RMS as on the clean log, qdd
    /// within 5.2e-4 where the clean log's is 1.6e-5), where taking the stamps as even would
    /// miss qdd by 2.4 times its amplitude, filtering the rows as if even and differencing on
    /// their stamps by 27 to 70 times, and the repeated rows as written by a third.
    #[test]
    fn a_real_loggers_warts_leave_the_derivatives_of_the_motion() {
        let filter = DerivativeFilter::default();
        let (clean_text, _, _) = warty_log(CLEAN, 1);
        let clean = read_log("clean.csv", &clean_text, 3, &filter).unwrap();
        let clean_errors = derivative_errors(&clean.t, &clean.qd, &clean.qdd);
        assert!(worst(&clean_errors, 0) < 3e-5, "{clean_errors:?}");
        assert!(worst(&clean_errors, 1) < 3e-5, "{clean_errors:?}");
        for seed in 1..=3 {
            let (text, repeated, written) = warty_log(ALL_WARTS, seed);
            let log = read_log("warts.csv", &text, 3, &filter).unwrap();
            let report = &log.report;
            // What the reader found.
            let steps = report.time_steps;
            assert!(steps.min >= 0.7e-3 && steps.min < 0.71e-3, "{steps:?}");
            assert!(steps.max <= 9e-3 && steps.max > 8.5e-3, "{steps:?}");
            assert!((steps.median - 1e-3).abs() < 0.05e-3, "{steps:?}");
            assert!(report.resampled);
            assert_eq!(report.repeated_rows, repeated, "seed {seed}");
            assert!(repeated.len() > 60 && repeated.len() < 140);
            assert_eq!(report.position_digits, Some(6));
            assert_eq!(report.position_step, Some(1e-5));
            assert_eq!(report.cutoff_hz, Some(20.0));
            // The derivatives: qd as on the clean log, qdd to the rounding noise. Per joint
            // in rad/s^2, against the report's estimate for a rounding step of 1e-5 (joint 2
            // rounds by 1e-5 most of the time, joint 3 by 1e-6): the uneven stamps raise it
            // by up to 1.6 times the even stamps' (2.5e-3 to 3.6e-3).
            let errors = derivative_errors(&log.t, &log.qd, &log.qdd);
            assert!(worst(&errors, 0) < 5e-5, "{errors:?}");
            assert!(worst(&errors, 1) < 1e-3, "{errors:?}");
            let predicted = report.rounding_qdd_noise.unwrap();
            assert!((predicted - 4.83e-3).abs() < 0.01e-3, "{predicted}");
            let tau = 2.0 * std::f64::consts::PI;
            let qdd_rms: Vec<f64> = [(0.8, 0.5), (0.6, 0.8), (0.3, 1.3)]
                .iter()
                .zip(&errors)
                .map(|(&(a, hz), e): (&(f64, f64), _)| e[1] * a * (tau * hz).powi(2))
                .collect();
            assert!(qdd_rms.iter().all(|&e| e < 1.5 * predicted), "{qdd_rms:?}");
            assert!(qdd_rms[1] > 0.5 * predicted, "{qdd_rms:?}");
            // The repeated rows' q from the rows around them (as logged, a step stale),
            // their readings their own.
            let tau = log.tau.as_ref().unwrap();
            for &k in &repeated {
                let truth = motion(log.t[k]);
                for j in 0..3 {
                    assert!((log.q[k][j] - truth[j][0]).abs() < 2e-5, "{k}");
                    assert!((tau[k][j] - 100.0 * truth[j][2]).abs() < 1e-9, "{k}");
                }
                assert_eq!(log.wrench.as_ref().unwrap()[k][0], log.t[k]);
            }
            // The notes name each wart.
            let notes = log.notes().join("\n");
            for said in [
                "time steps 0.700 ms to",
                "the time steps are uneven",
                &format!("{} rows repeat the row before them", repeated.len()),
                "q has only 6 significant digits (rounding steps up to 1e-5): expect about 4.8e-3 rad/s^2 RMS",
            ] {
                assert!(notes.contains(said), "{said}: {notes}");
            }
            // What the old reader would have had, had it not refused: the stamps taken as
            // even; the filter run on the rows as if even, the differences on the stamps; or,
            // resampled, the repeated rows as written.
            let as_even = differentiate(&written, steps.median, 20.0, true);
            let as_even = derivative_errors(&log.t, &as_even.0, &as_even.1);
            assert!(worst(&as_even, 0) > 0.1, "{as_even:?}");
            assert!(worst(&as_even, 1) > 0.5, "{as_even:?}");
            let (qd, qdd) = filtered_as_even(&log.t, &log.q, steps.median);
            let filtered_as_even = derivative_errors(&log.t, &qd, &qdd);
            assert!(worst(&filtered_as_even, 0) > 0.1, "{filtered_as_even:?}");
            assert!(worst(&filtered_as_even, 1) > 10.0, "{filtered_as_even:?}");
            let grid = Grid::spanning(&log.t, steps.median);
            let stale = grid.differentiate(&log.t, &written, 20.0, true);
            let stale = derivative_errors(&log.t, &stale.0, &stale.1);
            assert!(worst(&stale, 1) > 100.0 * worst(&errors, 1), "{stale:?}");
        }
    }

    /// Each wart alone costs nothing on full-precision positions: uneven stamps and repeated
    /// rows leave the clean log's errors; six digits alone leave rounding noise under the
    /// estimate (2.5e-3 to 3.6e-3 rad/s^2 against 4.8e-3).
    #[test]
    fn each_wart_alone() {
        let filter = DerivativeFilter::default();
        let (clean_text, _, _) = warty_log(CLEAN, 2);
        let clean = read_log("clean.csv", &clean_text, 3, &filter).unwrap();
        let clean = derivative_errors(&clean.t, &clean.qd, &clean.qdd);
        for warts in [
            Warts {
                jitter: true,
                ..CLEAN
            },
            Warts {
                repeated: 0.01,
                ..CLEAN
            },
        ] {
            let (text, repeated, _) = warty_log(warts, 2);
            let log = read_log("one.csv", &text, 3, &filter).unwrap();
            assert_eq!(log.report.repeated_rows, repeated);
            assert_eq!(log.report.resampled, warts.jitter);
            let errors = derivative_errors(&log.t, &log.qd, &log.qdd);
            for order in 0..2 {
                assert!(
                    worst(&errors, order) < 1.1 * worst(&clean, order),
                    "{errors:?}"
                );
            }
        }
        let (text, _, _) = warty_log(
            Warts {
                digits: Some(6),
                ..CLEAN
            },
            2,
        );
        let log = read_log("one.csv", &text, 3, &filter).unwrap();
        let errors = derivative_errors(&log.t, &log.qd, &log.qdd);
        let joint2 = errors[1][1] * 0.6 * (2.0 * std::f64::consts::PI * 0.8f64).powi(2);
        let predicted = log.report.rounding_qdd_noise.unwrap();
        assert!(
            joint2 < predicted && joint2 > 0.5 * predicted,
            "{joint2} {predicted}"
        );
    }

    /// Rows equal to the row before are missed cycles only while the robot moves: not at
    /// rest, not as it starts or stops, nor a joint creeping by rounding steps; with qd
    /// logged, when it is not zero.
    #[test]
    fn only_a_moving_robots_repeated_rows_are_missed_cycles() {
        let filter = DerivativeFilter::default();
        let log_of = |q: &dyn Fn(usize) -> f64, qd: Option<&dyn Fn(usize) -> f64>| {
            let mut text = String::from(if qd.is_some() {
                "t,q1,qd1,tau1\n"
            } else {
                "t,q1,tau1\n"
            });
            for k in 0..400 {
                let rate = qd.map(|qd| format!("{},", qd(k))).unwrap_or_default();
                text += &format!("{},{},{rate}0\n", k as f64 / 1000.0, q(k));
            }
            read_log("rows.csv", &text, 1, &filter)
                .unwrap()
                .report
                .repeated_rows
        };
        // At rest until row 100, then moving at 1 mrad a row, row 200 missed: only it.
        let moving = |k: usize| k.saturating_sub(100) as f64 * 1e-3;
        let missed = |k: usize| moving(if k == 200 { 199 } else { k });
        assert_eq!(log_of(&missed, None), vec![200]);
        // Moving, at rest for rows 300 to 350, moving on: nothing (and the rest before row
        // 100 was nothing either).
        let resting = |k: usize| moving(if k < 300 { k } else { k.max(350) - 50 });
        assert!(log_of(&resting, None).is_empty());
        // Turning back after resting for rows 190 to 210: nothing.
        let turning = |k: usize| k.abs_diff(200).saturating_sub(10) as f64 * 1e-3;
        assert!(log_of(&turning, None).is_empty());
        // Turning back between rows 199 and 200, equal there, at the same speed: nothing.
        let turning = |k: usize| (k as f64 - 199.5).abs() * 1e-3;
        assert!(log_of(&turning, None).is_empty());
        // Creeping by rounding steps of 1e-4 at 0.4 of a step a row: nothing.
        assert!(log_of(&|k| (k as f64 * 0.4).floor() * 1e-4, None).is_empty());
        // Reversing: q = (k - 200)^2 rounded, several equal rows at the turn: nothing.
        assert!(log_of(
            &|k| ((k as f64 - 200.0).powi(2) * 1e-3).round() * 1e-3,
            None
        )
        .is_empty());
        // Two missed cycles in a row, and one two rows later: all three.
        let twice = |k: usize| {
            moving(if [250, 251].contains(&k) {
                249
            } else if k == 253 {
                252
            } else {
                k
            })
        };
        assert_eq!(log_of(&twice, None), vec![250, 251, 253]);
        // With qd logged: equal q and qd, qd not zero; at rest (qd zero) nothing.
        let speed = |k: usize| if k > 100 { 1.0 } else { 0.0 };
        assert_eq!(log_of(&missed, Some(&speed)), vec![200]);
        assert!(log_of(&|_| 0.5, Some(&|_| 0.0)).is_empty());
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
