//! How large the values of one sample (a robot's joint state and its base wrench) may be before
//! it is refused as no robot's: identification, the payload estimator and `dh payload` refuse
//! the same samples, so one absurd row cannot turn an estimate into an overflow (one `fx =
//! 1e300` gave a payload of 1e299 kg, one `qd = 1e100` made every later estimate unsolvable).
//! The collision and joint monitors have their own, configurable limits (`Limits`).

use core::fmt;

/// Plausibility limits on one sample, each in magnitude.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SampleLimits {
    /// |q|, rad (m for prismatic joints).
    pub position: f64,
    /// |qd|, rad/s (m/s).
    pub velocity: f64,
    /// |qdd|, rad/s^2 (m/s^2).
    pub acceleration: f64,
    /// Each wrench component, N or N*m.
    pub wrench: f64,
}

/// Far beyond any robot (10^4 rad is some 1600 turns, 10^10 N a thousand times a rocket
/// engine's thrust), yet small enough that the products the dynamics form stay finite.
pub const SAMPLE_LIMITS: SampleLimits = SampleLimits {
    position: 1e4,
    velocity: 1e4,
    acceleration: 1e6,
    wrench: 1e10,
};

/// The first value of a sample that is not finite or beyond its limit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Implausible {
    /// `q`, `qd`, `qdd`, or the wrench component (`fx` .. `mz`).
    pub what: &'static str,
    /// The joint (from 0) for `q`, `qd` and `qdd`; the component for the wrench.
    pub index: usize,
    pub value: f64,
    pub limit: f64,
}

impl fmt::Display for Implausible {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let name = self.what;
        match name {
            "q" | "qd" | "qdd" => write!(f, "{name}{}", self.index + 1)?,
            _ => f.write_str(name)?,
        }
        if self.value.is_finite() {
            write!(
                f,
                " = {:e} is beyond the plausibility limit {:e}",
                self.value, self.limit
            )
        } else {
            write!(f, " = {} is not finite", self.value)
        }
    }
}

/// The wrench components' names, in the order of [`Wrench::to_array`](crate::Wrench::to_array).
pub const WRENCH_COMPONENTS: [&str; 6] = ["fx", "fy", "fz", "mx", "my", "mz"];

impl SampleLimits {
    /// Every value of the joint state finite and within its limit, or the first that is not.
    pub fn check_state(&self, q: &[f64], qd: &[f64], qdd: &[f64]) -> Result<(), Implausible> {
        let parts = [
            ("q", q, self.position),
            ("qd", qd, self.velocity),
            ("qdd", qdd, self.acceleration),
        ];
        for (what, values, limit) in parts {
            first_beyond(values, limit).map_or(Ok(()), |(index, value)| {
                Err(Implausible {
                    what,
                    index,
                    value,
                    limit,
                })
            })?;
        }
        Ok(())
    }

    /// Every wrench component finite and within the limit, or the first that is not.
    pub fn check_wrench(&self, wrench: &[f64; 6]) -> Result<(), Implausible> {
        first_beyond(wrench, self.wrench).map_or(Ok(()), |(index, value)| {
            Err(Implausible {
                what: WRENCH_COMPONENTS[index],
                index,
                value,
                limit: self.wrench,
            })
        })
    }

    /// The joint state and the wrench, in that order.
    pub fn check(
        &self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        wrench: &[f64; 6],
    ) -> Result<(), Implausible> {
        self.check_state(q, qd, qdd)?;
        self.check_wrench(wrench)
    }
}

fn first_beyond(values: &[f64], limit: f64) -> Option<(usize, f64)> {
    values
        .iter()
        .enumerate()
        .find(|(_, v)| !v.is_finite() || v.abs() > limit)
        .map(|(i, v)| (i, *v))
}

#[cfg(test)]
mod tests {
    use super::*;
    extern crate std;
    use std::string::ToString;

    #[test]
    fn the_first_value_beyond_its_limit_is_named() {
        let ok = [0.5, -1.0];
        assert_eq!(SAMPLE_LIMITS.check(&ok, &ok, &ok, &[1e10; 6]), Ok(()));
        let fast = [0.0, -2e4];
        let refused = SAMPLE_LIMITS.check(&ok, &fast, &ok, &[0.0; 6]).unwrap_err();
        assert_eq!(
            refused,
            Implausible {
                what: "qd",
                index: 1,
                value: -2e4,
                limit: 1e4
            }
        );
        assert_eq!(
            refused.to_string(),
            "qd2 = -2e4 is beyond the plausibility limit 1e4"
        );
        let wrench = [0.0, 0.0, f64::NAN, 0.0, 0.0, 1e300];
        let refused = SAMPLE_LIMITS.check_wrench(&wrench).unwrap_err();
        assert_eq!(refused.to_string(), "fz = NaN is not finite");
    }
}
