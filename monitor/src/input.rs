//! The checks every sample passes before a monitor looks at it: each input finite and within
//! its plausibility limit, and what was computed from it finite.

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
