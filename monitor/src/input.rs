//! The checks every sample passes before a monitor looks at it: each input finite and within
//! its plausibility limit, its time after the last accepted sample's, and what was computed
//! from it finite.

use crate::error::{Input, MonitorError};

pub(crate) fn all_finite(values: &[f64]) -> bool {
    values.iter().all(|v| v.is_finite())
}

/// One input of a sample: every value finite, then every value within `limit` in magnitude.
pub(crate) fn check_input(values: &[f64], input: Input, limit: f64) -> Result<(), MonitorError> {
    if !all_finite(values) {
        return Err(MonitorError::NonFinite(input));
    }
    if let Some(&value) = values.iter().find(|v| v.abs() > limit) {
        return Err(MonitorError::Implausible {
            input,
            value,
            limit,
        });
    }
    Ok(())
}

/// Where a sample lies in time against the last accepted one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Timing {
    /// The first sample (since creation, a tare or a reset).
    First,
    /// The next sample, this many seconds after the last.
    Next(f64),
    /// The second in a row past the gap limit, continuing from the first: a new stretch of
    /// samples after a real gap, from which the monitor starts over.
    Restart,
}

/// A sample's time against the last accepted one's (`last`). A sample past the gap limit
/// either way is refused and changes nothing but `gap_from`, which remembers it: a lone stale
/// or future-stamped sample is then forgotten at the next sample in line, while a sample that
/// continues from it (newer, within the limit) confirms a real gap, and the monitor starts
/// over there.
pub(crate) fn timing(
    last: Option<f64>,
    t: f64,
    max: f64,
    gap_from: &mut Option<f64>,
) -> Result<Timing, MonitorError> {
    let Some(last) = last else {
        *gap_from = None;
        return Ok(Timing::First);
    };
    if t - last > max || last - t > max {
        if gap_from.is_some_and(|from| t > from && t - from <= max) {
            *gap_from = None;
            return Ok(Timing::Restart);
        }
        *gap_from = Some(t);
        return Err(MonitorError::Gap {
            seconds: t - last,
            max,
        });
    }
    if t <= last {
        return Err(MonitorError::NotNewer { last, now: t });
    }
    *gap_from = None;
    Ok(Timing::Next(t - last))
}
