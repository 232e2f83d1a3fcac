//! A log given as columns of numbers rather than CSV text (the Python module's arrays): the
//! text reader's checks of the values, then the same preparation (repeated rows, derivatives).
//! A row's "line" in messages and in [`Log::lines`] is its index.

use super::{prepare, DerivativeFilter, Derivatives, Located, Log, LogError, LogReport, WRENCH};

/// A log's columns, a row per time stamp; the derivatives and readings that were not logged
/// are `None` (at least one of `wrench` and `tau` is needed).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LogColumns {
    pub t: Vec<f64>,
    pub q: Vec<Vec<f64>>,
    pub qd: Option<Vec<Vec<f64>>>,
    pub qdd: Option<Vec<Vec<f64>>>,
    pub wrench: Option<Vec<[f64; 6]>>,
    pub tau: Option<Vec<Vec<f64>>>,
}

/// The log of a robot with `dof` joints from its columns; `file` names it in messages. The
/// checks of [`read_log`](super::read_log): every value finite, `t` increasing, `qdd` only
/// with `qd`, a sensor's readings or joint torques; then the same preparation.
pub fn log_from_columns(
    file: &str,
    columns: LogColumns,
    dof: usize,
    filter: &DerivativeFilter,
) -> Result<Log, LogError> {
    let at = Located { file };
    let rows = columns.t.len();
    let joint_columns = [
        ("q", Some(&columns.q)),
        ("qd", columns.qd.as_ref()),
        ("qdd", columns.qdd.as_ref()),
        ("tau", columns.tau.as_ref()),
    ];
    for (prefix, values) in joint_columns {
        let Some(values) = values else { continue };
        if values.len() != rows {
            return Err(at.error(
                None,
                format!("{prefix} has {} rows but t has {rows}", values.len()),
            ));
        }
        for (k, row) in values.iter().enumerate() {
            if row.len() != dof {
                return Err(at.error(
                    Some(k),
                    format!(
                        "{prefix} has {} values, not one per joint ({dof})",
                        row.len()
                    ),
                ));
            }
            if let Some(j) = row.iter().position(|v| !v.is_finite()) {
                return Err(not_finite(&at, k, &format!("{prefix}{}", j + 1), row[j]));
            }
        }
    }
    if let Some(wrench) = &columns.wrench {
        if wrench.len() != rows {
            return Err(at.error(
                None,
                format!("the wrench has {} rows but t has {rows}", wrench.len()),
            ));
        }
        for (k, row) in wrench.iter().enumerate() {
            if let Some(a) = row.iter().position(|v| !v.is_finite()) {
                return Err(not_finite(&at, k, WRENCH[a], row[a]));
            }
        }
    }
    if columns.qd.is_none() && columns.qdd.is_some() {
        return Err(at.error(
            None,
            "qdd is given but not qd: give qd too, or neither (both are then estimated from q)"
                .into(),
        ));
    }
    if columns.wrench.is_none() && columns.tau.is_none() {
        return Err(at.error(
            None,
            format!(
                "neither the sensor's readings (fx, fy, fz, mx, my, mz) nor the joint torques \
                 tau1..tau{dof} are given: give one of them (or both)"
            ),
        ));
    }
    for (k, &t) in columns.t.iter().enumerate() {
        if !t.is_finite() {
            return Err(not_finite(&at, k, "t", t));
        }
        if k > 0 && t <= columns.t[k - 1] {
            return Err(at.error(
                Some(k),
                format!(
                    "t = {t} s does not increase (the row before has {} s)",
                    columns.t[k - 1]
                ),
            ));
        }
    }
    let estimated = match (&columns.qd, &columns.qdd) {
        (Some(_), Some(_)) => Derivatives::Logged,
        (Some(_), None) => Derivatives::Acceleration,
        _ => Derivatives::Both,
    };
    let log = Log {
        lines: (0..rows).collect(),
        t: columns.t,
        q: columns.q,
        qd: columns.qd.unwrap_or_default(),
        qdd: columns.qdd.unwrap_or_default(),
        wrench: columns.wrench,
        tau: columns.tau,
        estimated,
        // Numbers carry no digits to count: no note on the rounding of q.
        report: LogReport::default(),
    };
    prepare(log, filter, &at)
}

fn not_finite(at: &Located, row: usize, column: &str, value: f64) -> LogError {
    at.error(
        Some(row),
        format!("column `{column}`: `{value}` is not a finite number"),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::log::read_log;

    /// Two joints moving as sines at 1 kHz, with the sensor's readings.
    fn columns(rows: usize) -> LogColumns {
        let t: Vec<f64> = (0..rows).map(|k| k as f64 / 1000.0).collect();
        let pi = std::f64::consts::PI;
        LogColumns {
            q: (t.iter())
                .map(|&t| vec![(pi * t).sin(), 0.5 * (2.0 * pi * t).cos()])
                .collect(),
            wrench: Some(
                (0..rows)
                    .map(|k| [k as f64, 2.0, 3.0, 4.0, 5.0, 6.0])
                    .collect(),
            ),
            t,
            ..LogColumns::default()
        }
    }

    /// The same rows as text read as the text reader reads them: the same log but for the
    /// lines (indices here) and the digits of q (not counted for numbers).
    #[test]
    fn columns_are_read_as_their_text_is() {
        let columns = columns(2000);
        let mut text = String::from("t,q1,q2,fx,fy,fz,mx,my,mz\n");
        for (k, t) in columns.t.iter().enumerate() {
            let q = &columns.q[k];
            let w = columns.wrench.as_ref().unwrap()[k];
            text += &format!("{t:?},{:?},{:?},", q[0], q[1]);
            text += &w.map(|v| format!("{v:?}")).join(",");
            text += "\n";
        }
        let filter = DerivativeFilter::default();
        let from_text = read_log("a.csv", &text, 2, &filter).unwrap();
        let from_columns = log_from_columns("<arrays>", columns, 2, &filter).unwrap();
        assert_eq!(from_columns.estimated, Derivatives::Both);
        assert_eq!(from_columns.q, from_text.q);
        assert_eq!(from_columns.qd, from_text.qd);
        assert_eq!(from_columns.qdd, from_text.qdd);
        assert_eq!(from_columns.wrench, from_text.wrench);
        assert_eq!(from_columns.lines[..3], [0, 1, 2]);
        assert_eq!(from_columns.report.position_digits, None);
        assert_eq!(from_columns.report.cutoff_hz, from_text.report.cutoff_hz);
    }

    #[test]
    fn bad_columns_are_located() {
        let filter = DerivativeFilter::default();
        let message = |columns: LogColumns| {
            log_from_columns("<arrays>", columns, 2, &filter)
                .unwrap_err()
                .to_string()
        };
        let mut nan = columns(100);
        nan.q[7][1] = f64::NAN;
        assert_eq!(
            message(nan),
            "<arrays>:7: column `q2`: `NaN` is not a finite number"
        );
        let mut infinite = columns(100);
        infinite.wrench.as_mut().unwrap()[3][5] = f64::INFINITY;
        assert_eq!(
            message(infinite),
            "<arrays>:3: column `mz`: `inf` is not a finite number"
        );
        let mut backwards = columns(100);
        backwards.t[50] = backwards.t[49];
        assert!(message(backwards).starts_with("<arrays>:50: t = 0.049 s does not increase"));
        let mut short = columns(100);
        short.q.pop();
        assert_eq!(message(short), "<arrays>: q has 99 rows but t has 100");
        let mut narrow = columns(100);
        narrow.q[4].pop();
        assert_eq!(
            message(narrow),
            "<arrays>:4: q has 1 values, not one per joint (2)"
        );
        let mut unread = columns(100);
        unread.wrench = None;
        assert!(message(unread).contains("neither the sensor's readings"));
        let mut accelerations = columns(100);
        accelerations.qdd = Some(accelerations.q.clone());
        assert!(message(accelerations).contains("qdd is given but not qd"));
        assert!(message(columns(2)).contains("2 rows; identification needs many"));
    }
}
