//! The robot's momentum: what the base sensor's reading, less the weight, is the rate of
//! change of (with the opposite sign), so that a monitor can do without accelerations.

use core::fmt;
use core::iter::Sum;
use core::ops::{Add, AddAssign, Div, Mul, Neg, Sub, SubAssign};
use nalgebra::Vector3;

/// A linear momentum (N*s) and an angular momentum (N*m*s) in one frame, the angular
/// momentum about that frame's origin: the momentum's counterpart of a [`Wrench`](crate::Wrench),
/// moved between points the same way (`L_p = L - p x P`, as `m_p = m - p x f`).
///
/// As an array it is `[px, py, pz, lx, ly, lz]`. Its change over a time step is an impulse:
/// `(after - before) / dt` is the mean of the wrench that changed it
/// ([`rate_over`](Momentum::rate_over)).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Momentum {
    /// N*s.
    pub linear: Vector3<f64>,
    /// N*m*s, about the frame's origin.
    pub angular: Vector3<f64>,
}

impl Momentum {
    pub const ZERO: Momentum = Momentum::from_arrays([0.0; 3], [0.0; 3]);

    #[inline]
    pub const fn new(linear: Vector3<f64>, angular: Vector3<f64>) -> Momentum {
        Momentum { linear, angular }
    }

    #[inline]
    pub const fn from_arrays(linear: [f64; 3], angular: [f64; 3]) -> Momentum {
        Momentum {
            linear: Vector3::new(linear[0], linear[1], linear[2]),
            angular: Vector3::new(angular[0], angular[1], angular[2]),
        }
    }

    /// `[px, py, pz, lx, ly, lz]`.
    #[inline]
    pub fn to_array(&self) -> [f64; 6] {
        (*self).into()
    }

    #[inline]
    pub fn from_array(values: [f64; 6]) -> Momentum {
        values.into()
    }

    #[inline]
    pub fn is_finite(&self) -> bool {
        self.to_array().iter().all(|v| v.is_finite())
    }

    /// The same momentum with its angular part taken about a point `p` instead of the origin
    /// (coordinates in the same frame): `L_p = L - p x P`.
    #[inline]
    pub fn about(&self, p: &Vector3<f64>) -> Momentum {
        Momentum::new(self.linear, self.angular - p.cross(&self.linear))
    }

    /// The mean wrench over `dt` seconds that changes `self` into `after`:
    /// `(after - self) / dt`, force from the linear part, moment from the angular part.
    #[inline]
    pub fn rate_over(&self, after: &Momentum, dt: f64) -> crate::Wrench {
        let change = *after - *self;
        crate::Wrench::new(change.linear / dt, change.angular / dt)
    }
}

impl From<[f64; 6]> for Momentum {
    #[inline]
    fn from(v: [f64; 6]) -> Momentum {
        Momentum::from_arrays([v[0], v[1], v[2]], [v[3], v[4], v[5]])
    }
}

impl From<Momentum> for [f64; 6] {
    #[inline]
    fn from(h: Momentum) -> [f64; 6] {
        [
            h.linear.x,
            h.linear.y,
            h.linear.z,
            h.angular.x,
            h.angular.y,
            h.angular.z,
        ]
    }
}

impl Add for Momentum {
    type Output = Momentum;
    #[inline]
    fn add(self, other: Momentum) -> Momentum {
        Momentum::new(self.linear + other.linear, self.angular + other.angular)
    }
}

impl Sub for Momentum {
    type Output = Momentum;
    #[inline]
    fn sub(self, other: Momentum) -> Momentum {
        Momentum::new(self.linear - other.linear, self.angular - other.angular)
    }
}

impl AddAssign for Momentum {
    #[inline]
    fn add_assign(&mut self, other: Momentum) {
        *self = *self + other;
    }
}

impl SubAssign for Momentum {
    #[inline]
    fn sub_assign(&mut self, other: Momentum) {
        *self = *self - other;
    }
}

impl Neg for Momentum {
    type Output = Momentum;
    #[inline]
    fn neg(self) -> Momentum {
        Momentum::new(-self.linear, -self.angular)
    }
}

impl Mul<f64> for Momentum {
    type Output = Momentum;
    #[inline]
    fn mul(self, factor: f64) -> Momentum {
        Momentum::new(self.linear * factor, self.angular * factor)
    }
}

impl Mul<Momentum> for f64 {
    type Output = Momentum;
    #[inline]
    fn mul(self, h: Momentum) -> Momentum {
        h * self
    }
}

impl Div<f64> for Momentum {
    type Output = Momentum;
    #[inline]
    fn div(self, divisor: f64) -> Momentum {
        Momentum::new(self.linear / divisor, self.angular / divisor)
    }
}

impl Sum for Momentum {
    #[inline]
    fn sum<I: Iterator<Item = Momentum>>(iter: I) -> Momentum {
        iter.fold(Momentum::ZERO, Add::add)
    }
}

/// `linear [px, py, pz] N*s, angular [lx, ly, lz] N*m*s`, each number with the formatter's
/// precision if one is given (`{:.3}`).
impl fmt::Display for Momentum {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let part = |f: &mut fmt::Formatter<'_>, v: &Vector3<f64>| -> fmt::Result {
            for (k, x) in v.iter().enumerate() {
                let separator = if k == 0 { "[" } else { ", " };
                match f.precision() {
                    Some(digits) => write!(f, "{separator}{x:.digits$}")?,
                    None => write!(f, "{separator}{x}")?,
                }
            }
            f.write_str("]")
        };
        f.write_str("linear ")?;
        part(f, &self.linear)?;
        f.write_str(" N*s, angular ")?;
        part(f, &self.angular)?;
        f.write_str(" N*m*s")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Wrench;

    #[test]
    fn operators_act_on_all_six_components() {
        let a = Momentum::from([1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        let b = Momentum::from([0.5, -1.0, 2.0, 0.0, 1.0, -3.0]);
        assert_eq!((a + b).to_array(), [1.5, 1.0, 5.0, 4.0, 6.0, 3.0]);
        assert_eq!((a - b).to_array(), [0.5, 3.0, 1.0, 4.0, 4.0, 9.0]);
        assert_eq!((-a).to_array(), [-1.0, -2.0, -3.0, -4.0, -5.0, -6.0]);
        assert_eq!((a * 2.0).to_array(), (2.0 * a).to_array());
        assert_eq!((a / 2.0).to_array(), [0.5, 1.0, 1.5, 2.0, 2.5, 3.0]);
        let mut c = a;
        c += b;
        c -= b;
        assert_eq!(c, a);
        assert_eq!([a, b, a].into_iter().sum::<Momentum>(), a + b + a);
        assert_eq!(Momentum::from_array(a.to_array()), a);
        assert!(a.is_finite() && !Momentum::from([f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0]).is_finite());
    }

    #[test]
    fn moving_the_reference_point_and_the_rate_of_change() {
        // 2 kg moving at 3 m/s along x through (0, 1, 0): about the origin it turns about -z
        // (L = r x p = (0, 0, -6)); about its own position it has no angular momentum.
        let p = Vector3::new(6.0, 0.0, 0.0);
        let r = Vector3::new(0.0, 1.0, 0.0);
        let h = Momentum::new(p, r.cross(&p));
        assert_eq!(h.angular, Vector3::new(0.0, 0.0, -6.0));
        assert_eq!(h.about(&r).angular, Vector3::zeros());
        // Its change over 0.5 s is the mean wrench that made it.
        let rate = Momentum::ZERO.rate_over(&h, 0.5);
        assert_eq!(
            rate,
            Wrench::from_arrays([12.0, 0.0, 0.0], [0.0, 0.0, -12.0])
        );
    }

    #[cfg(feature = "std")]
    #[test]
    fn displays_with_units_and_the_precision_asked_for() {
        extern crate std;
        use std::format;
        let h = Momentum::from([1.0, -2.5, 0.0, 0.126, 3.0, -1.0]);
        assert_eq!(
            format!("{h}"),
            "linear [1, -2.5, 0] N*s, angular [0.126, 3, -1] N*m*s"
        );
        assert_eq!(
            format!("{h:.2}"),
            "linear [1.00, -2.50, 0.00] N*s, angular [0.13, 3.00, -1.00] N*m*s"
        );
    }
}
