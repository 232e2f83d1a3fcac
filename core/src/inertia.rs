//! Whether an inertia tensor is physically possible: the rule robot files and payloads share.

use core::fmt;
use nalgebra::{Matrix3, Vector3};

/// A violation smaller than the rounding of the digits written is accepted up to this fraction
/// of the largest principal moment (3 significant digits or more are trusted).
pub const ROUNDING_CAP: f64 = 1e-2;

/// `m (|c|^2 E - c c^T)`: what a point mass m at c adds to an inertia about the origin
/// (parallel-axis theorem).
pub fn parallel_axis(c: &Vector3<f64>, m: f64) -> Matrix3<f64> {
    (Matrix3::identity() * c.dot(c) - c * c.transpose()) * m
}

/// How many inertial parameters a rigid body has.
pub const PARAMETERS: usize = 10;

/// A body's ten inertial parameters, in which the dynamics are linear:
/// `[m, MSx, MSy, MSz, Jxx, Jxy, Jxz, Jyy, Jyz, Jzz]`, the first moment MS = m c and the
/// inertia J about the frame's origin.
pub fn inertial_parameters(
    mass: f64,
    first_moment: &Vector3<f64>,
    inertia_at_origin: &Matrix3<f64>,
) -> [f64; PARAMETERS] {
    let (h, j) = (first_moment, inertia_at_origin);
    [
        mass,
        h.x,
        h.y,
        h.z,
        j[(0, 0)],
        j[(0, 1)],
        j[(0, 2)],
        j[(1, 1)],
        j[(1, 2)],
        j[(2, 2)],
    ]
}

/// Mass, first moment and inertia about the origin from the ten parameters (the inverse of
/// [`inertial_parameters`]).
pub fn from_inertial_parameters(p: &[f64; PARAMETERS]) -> (f64, Vector3<f64>, Matrix3<f64>) {
    (
        p[0],
        Vector3::new(p[1], p[2], p[3]),
        Matrix3::new(p[4], p[5], p[6], p[5], p[7], p[8], p[6], p[8], p[9]),
    )
}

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parameters_round_trip_and_point_masses_obey_the_parallel_axis_rule() {
        let c = Vector3::new(0.0, 3.0, 4.0);
        // A point mass of 2 kg at (0, 3, 4): J = 2 (25 E - c c^T).
        let j = parallel_axis(&c, 2.0);
        assert_eq!(
            j,
            Matrix3::new(50.0, 0.0, 0.0, 0.0, 32.0, -24.0, 0.0, -24.0, 18.0)
        );
        let p = inertial_parameters(2.0, &(c * 2.0), &j);
        assert_eq!(p, [2.0, 0.0, 6.0, 8.0, 50.0, 0.0, 0.0, 32.0, -24.0, 18.0]);
        assert_eq!(from_inertial_parameters(&p), (2.0, c * 2.0, j));
    }
}
