//! Why the monitor refused a sample or a setting. A refused sample changes no state.

/// Which input of a sample an error is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Input {
    Time,
    Wrench,
    Position,
    Velocity,
    Acceleration,
    /// The drive torque ([`crate::JointMonitor`]).
    Torque,
}

/// Which of the monitor's intermediate results was not a finite number.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    /// The predicted base wrench or the compensated reading.
    Compensation,
    /// The thresholds (they grow with the predicted dynamic wrench).
    Threshold,
    /// The low-pass filtered reading.
    Filter,
    /// The bias, after following drift.
    Bias,
    /// A contact's impulse or pose.
    Impulse,
    /// An observer's model values or residual: the joint monitor's mass matrix, bias torques
    /// or residual; the base momentum monitor's momentum, gravity wrench or residual.
    Observer,
}

/// Why a sample or a setting was refused. A refused sample changes no state: detection,
/// filters and any contact are as they were ([`MonitorError::Gap`] says how a real gap is
/// told from a lone outlier).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MonitorError {
    /// An input held NaN or an infinity.
    NonFinite(Input),
    /// An input was beyond its plausibility limit ([`crate::collision::Limits`]).
    Implausible {
        input: Input,
        value: f64,
        limit: f64,
    },
    /// The inputs were finite and plausible, but a result computed from them was not (an
    /// overflow): the sample was dropped.
    NonFiniteResult(Stage),
    /// The sample is not newer than the last one accepted, by at most the gap limit (stale or
    /// repeated).
    NotNewer { last: f64, now: f64 },
    /// More than the gap limit since the last sample (`seconds` > 0), or further back in time
    /// than it (`seconds` < 0). The sample changes nothing: a lone stale or future-stamped one
    /// is forgotten when the next sample in line comes. When the next sample instead continues
    /// from it (newer, within the limit), the gap was real (a stall, a restarted clock): the
    /// monitor starts over there, filter, debounce and contact afresh.
    Gap { seconds: f64, max: f64 },
    /// A setting is out of range: which one.
    InvalidConfig(&'static str),
    /// `tare` was given no samples.
    NoTareSamples,
}

impl core::fmt::Display for MonitorError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            MonitorError::NonFinite(input) => write!(f, "{input:?} is not finite"),
            MonitorError::Implausible {
                input,
                value,
                limit,
            } => write!(
                f,
                "{input:?} holds {value:e}, beyond its plausibility limit of {limit:e}"
            ),
            MonitorError::NonFiniteResult(stage) => {
                write!(f, "the {stage:?} overflowed; the sample was dropped")
            }
            MonitorError::NotNewer { last, now } => {
                write!(f, "sample at {now} s is not newer than {last} s")
            }
            MonitorError::Gap { seconds, max } if *seconds < 0.0 => write!(
                f,
                "{} s before the last sample (the clock went back by more than {max} s)",
                -seconds
            ),
            MonitorError::Gap { seconds, max } => {
                write!(f, "{seconds} s since the last sample (at most {max} s)")
            }
            MonitorError::InvalidConfig(what) => write!(f, "invalid setting: {what}"),
            MonitorError::NoTareSamples => f.write_str("tare needs at least one sample"),
        }
    }
}

impl core::error::Error for MonitorError {}
