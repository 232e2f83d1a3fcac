//! Whether an inertia tensor is physically possible: the rule robot files and payloads share.

use core::fmt;
use nalgebra::Matrix3;

/// A violation smaller than the rounding of the digits written is accepted up to this fraction
/// of the largest principal moment (3 significant digits or more are trusted).
pub const ROUNDING_CAP: f64 = 1e-2;

/// Why an inertia tensor about a centre of mass is not physically possible.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum InertiaProblem {
    /// The smallest principal moment is negative.
    NegativeMoment { moments: [f64; 3], tolerance: f64 },
    /// The largest principal moment exceeds the sum of the other two.
    Triangle {
        moments: [f64; 3],
        excess: f64,
        tolerance: f64,
    },
}

impl fmt::Display for InertiaProblem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            InertiaProblem::NegativeMoment {
                moments: [a, b, c],
                tolerance,
            } => write!(
                f,
                "not physically possible: principal moment {a} is negative (principal moments {a}, {b}, {c}; rounding of the digits written explains up to {tolerance:e})"
            ),
            InertiaProblem::Triangle {
                moments: [a, b, c],
                excess,
                tolerance,
            } => write!(
                f,
                "not physically possible: principal moments {a}, {b}, {c} break the triangle inequality ({c} > {a} + {b}, by {excess:e}; rounding of the digits written explains up to {tolerance:e})"
            ),
        }
    }
}

/// The principal moments of a symmetric tensor, smallest first.
pub fn principal_moments(tensor: &Matrix3<f64>) -> [f64; 3] {
    let e = tensor.symmetric_eigenvalues();
    let mut p = [e[0], e[1], e[2]];
    p.sort_unstable_by(f64::total_cmp);
    p
}

/// Checks a symmetric inertia tensor about the centre of mass. Point masses (all zero) and thin
/// rods (one principal moment zero, the other two equal) pass. `rounding` is how far the
/// principal moments may be off because the values were rounded where they were written (0 for
/// exact values): a violation smaller than that, up to [`ROUNDING_CAP`] of the largest moment,
/// and never less than 1e-9 of it, is accepted.
pub fn check_inertia(tensor: &Matrix3<f64>, rounding: f64) -> Result<(), InertiaProblem> {
    let moments = principal_moments(tensor);
    let scale = moments.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let tolerance = (1e-9 * scale).max(rounding.min(ROUNDING_CAP * scale));
    if moments[0] < -tolerance {
        return Err(InertiaProblem::NegativeMoment { moments, tolerance });
    }
    let excess = moments[2] - (moments[0] + moments[1]);
    if excess > tolerance {
        return Err(InertiaProblem::Triangle {
            moments,
            excess,
            tolerance,
        });
    }
    Ok(())
}
