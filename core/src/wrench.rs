//! A force and a moment in one frame: the value the base sensor reads and the dynamics predict.

use core::iter::Sum;
use core::ops::{Add, AddAssign, Div, Index, IndexMut, Mul, Neg, Sub, SubAssign};
use nalgebra::{Vector3, Vector6};

/// An axis of a wrench: three force components, then three moment components.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Axis {
    Fx,
    Fy,
    Fz,
    Mx,
    My,
    Mz,
}

impl Axis {
    pub const ALL: [Axis; 6] = [Axis::Fx, Axis::Fy, Axis::Fz, Axis::Mx, Axis::My, Axis::Mz];

    /// Position in `[fx, fy, fz, mx, my, mz]`.
    #[inline]
    pub const fn index(self) -> usize {
        self as usize
    }

    /// `fx` ... `mz`, as in log headers.
    #[inline]
    pub const fn name(self) -> &'static str {
        match self {
            Axis::Fx => "fx",
            Axis::Fy => "fy",
            Axis::Fz => "fz",
            Axis::Mx => "mx",
            Axis::My => "my",
            Axis::Mz => "mz",
        }
    }

    #[inline]
    pub const fn is_force(self) -> bool {
        self.index() < 3
    }
}

/// A force (N) and a moment (N*m) in one frame, the moment about that frame's origin.
///
/// As an array or a `Vector6` it is `[fx, fy, fz, mx, my, mz]`.
#[derive(Clone, Copy, Default, PartialEq)]
pub struct Wrench {
    pub force: Vector3<f64>,
    pub moment: Vector3<f64>,
}

impl Wrench {
    pub const ZERO: Wrench = Wrench::from_arrays([0.0; 3], [0.0; 3]);

    #[inline]
    pub const fn new(force: Vector3<f64>, moment: Vector3<f64>) -> Wrench {
        Wrench { force, moment }
    }

    #[inline]
    pub const fn from_arrays(force: [f64; 3], moment: [f64; 3]) -> Wrench {
        Wrench {
            force: Vector3::new(force[0], force[1], force[2]),
            moment: Vector3::new(moment[0], moment[1], moment[2]),
        }
    }

    /// `[fx, fy, fz, mx, my, mz]`.
    #[inline]
    pub fn to_array(&self) -> [f64; 6] {
        (*self).into()
    }

    #[inline]
    pub fn from_array(values: [f64; 6]) -> Wrench {
        values.into()
    }

    /// Each component through `f`.
    #[inline]
    pub fn map(&self, f: impl FnMut(f64) -> f64) -> Wrench {
        Wrench::from_array(self.to_array().map(f))
    }

    #[inline]
    pub fn is_finite(&self) -> bool {
        self.to_array().iter().all(|v| v.is_finite())
    }

    /// The same wrench with its moment taken about a point `p` instead of the origin
    /// (coordinates in the same frame): `m_p = m - p x f`.
    #[inline]
    pub fn moment_about(&self, p: &Vector3<f64>) -> Wrench {
        Wrench::new(self.force, self.moment - p.cross(&self.force))
    }
}

impl From<[f64; 6]> for Wrench {
    #[inline]
    fn from(v: [f64; 6]) -> Wrench {
        Wrench::from_arrays([v[0], v[1], v[2]], [v[3], v[4], v[5]])
    }
}

impl From<Wrench> for [f64; 6] {
    #[inline]
    fn from(w: Wrench) -> [f64; 6] {
        [
            w.force.x, w.force.y, w.force.z, w.moment.x, w.moment.y, w.moment.z,
        ]
    }
}

impl From<Vector6<f64>> for Wrench {
    #[inline]
    fn from(v: Vector6<f64>) -> Wrench {
        Wrench::from_arrays([v[0], v[1], v[2]], [v[3], v[4], v[5]])
    }
}

impl From<Wrench> for Vector6<f64> {
    #[inline]
    fn from(w: Wrench) -> Vector6<f64> {
        Vector6::from(w.to_array())
    }
}

impl Index<usize> for Wrench {
    type Output = f64;
    /// `w[0..3]` is the force, `w[3..6]` the moment. Panics past 5, as arrays do.
    #[inline]
    fn index(&self, k: usize) -> &f64 {
        match k {
            0..=2 => &self.force[k],
            _ => &self.moment[k - 3],
        }
    }
}

impl IndexMut<usize> for Wrench {
    #[inline]
    fn index_mut(&mut self, k: usize) -> &mut f64 {
        match k {
            0..=2 => &mut self.force[k],
            _ => &mut self.moment[k - 3],
        }
    }
}

impl Index<Axis> for Wrench {
    type Output = f64;
    #[inline]
    fn index(&self, axis: Axis) -> &f64 {
        &self[axis.index()]
    }
}

impl IndexMut<Axis> for Wrench {
    #[inline]
    fn index_mut(&mut self, axis: Axis) -> &mut f64 {
        &mut self[axis.index()]
    }
}

impl Add for Wrench {
    type Output = Wrench;
    #[inline]
    fn add(self, other: Wrench) -> Wrench {
        Wrench::new(self.force + other.force, self.moment + other.moment)
    }
}

impl Sub for Wrench {
    type Output = Wrench;
    /// `raw - base_wrench(..)` is the compensated reading.
    #[inline]
    fn sub(self, other: Wrench) -> Wrench {
        Wrench::new(self.force - other.force, self.moment - other.moment)
    }
}

impl AddAssign for Wrench {
    #[inline]
    fn add_assign(&mut self, other: Wrench) {
        *self = *self + other;
    }
}

impl SubAssign for Wrench {
    #[inline]
    fn sub_assign(&mut self, other: Wrench) {
        *self = *self - other;
    }
}

impl Neg for Wrench {
    type Output = Wrench;
    #[inline]
    fn neg(self) -> Wrench {
        Wrench::new(-self.force, -self.moment)
    }
}

impl Mul<f64> for Wrench {
    type Output = Wrench;
    /// Scales force and moment alike (a time step turns a wrench into an impulse).
    #[inline]
    fn mul(self, factor: f64) -> Wrench {
        Wrench::new(self.force * factor, self.moment * factor)
    }
}

impl Mul<Wrench> for f64 {
    type Output = Wrench;
    #[inline]
    fn mul(self, w: Wrench) -> Wrench {
        w * self
    }
}

impl Div<f64> for Wrench {
    type Output = Wrench;
    #[inline]
    fn div(self, divisor: f64) -> Wrench {
        Wrench::new(self.force / divisor, self.moment / divisor)
    }
}

impl Sum for Wrench {
    #[inline]
    fn sum<I: Iterator<Item = Wrench>>(iter: I) -> Wrench {
        iter.fold(Wrench::ZERO, Add::add)
    }
}

impl<'a> Sum<&'a Wrench> for Wrench {
    #[inline]
    fn sum<I: Iterator<Item = &'a Wrench>>(iter: I) -> Wrench {
        iter.copied().sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn operators_act_on_all_six_components() {
        let a = Wrench::from([1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        let b = Wrench::from([0.5, -1.0, 2.0, 0.0, 1.0, -3.0]);
        assert_eq!((a + b).to_array(), [1.5, 1.0, 5.0, 4.0, 6.0, 3.0]);
        assert_eq!((a - b).to_array(), [0.5, 3.0, 1.0, 4.0, 4.0, 9.0]);
        assert_eq!((-a).to_array(), [-1.0, -2.0, -3.0, -4.0, -5.0, -6.0]);
        assert_eq!((a * 2.0).to_array(), (2.0 * a).to_array());
        assert_eq!((a / 2.0).to_array(), [0.5, 1.0, 1.5, 2.0, 2.5, 3.0]);
        let mut c = a;
        c += b;
        c -= b;
        assert_eq!(c, a);
        assert_eq!([a, b, a].iter().sum::<Wrench>(), a + b + a);
        assert_eq!([a, b].into_iter().sum::<Wrench>(), a + b);
    }

    #[test]
    fn indices_and_conversions_agree() {
        let mut w = Wrench::from([1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        for axis in Axis::ALL {
            assert_eq!(w[axis], w[axis.index()]);
            assert_eq!(w[axis], (axis.index() + 1) as f64);
        }
        assert_eq!(w.moment.y, w[Axis::My]);
        w[Axis::Fz] = -1.0;
        assert_eq!(w.force.z, -1.0);
        let v: Vector6<f64> = w.into();
        assert_eq!(Wrench::from(v), w);
        let array: [f64; 6] = w.into();
        assert_eq!(Wrench::from_array(array), w);
        assert!(Axis::Fz.is_force() && !Axis::Mx.is_force());
    }

    #[test]
    fn moving_the_reference_point() {
        // 10 N along x applied at (0, 1, 0): moment about the origin is (0, 0, -10); about
        // the point of application it vanishes.
        let f = Vector3::new(10.0, 0.0, 0.0);
        let p = Vector3::new(0.0, 1.0, 0.0);
        let w = Wrench::new(f, p.cross(&f));
        assert_eq!(w.moment, Vector3::new(0.0, 0.0, -10.0));
        assert_eq!(w.moment_about(&p).moment, Vector3::zeros());
    }
}
