//! A frame's pose in another frame: what forward kinematics returns for each link frame and
//! for the flange, in the sensor frame {S}.

use core::ops::Mul;
use nalgebra::{Matrix3, Vector3};

/// A rigid transform: the rotation and the origin of a frame {B} in a frame {A}, so that a
/// point with coordinates `p` in {B} has coordinates `rotation * p + origin` in {A}
/// ([`act`](Pose::act)). The columns of `rotation` are {B}'s axes written in {A}.
///
/// `a_in_s * b_in_a` is {B} in {S}; `b_in_a.inverse()` is {A} in {B}. The generated
/// `forward_kinematics(q)[i]` is frame {i+1} in {S}, `flange_pose(q)` the flange in {S}.
#[derive(Clone, Copy, PartialEq)]
pub struct Pose {
    /// {B}'s axes in {A}, as columns; orthonormal with determinant 1.
    pub rotation: Matrix3<f64>,
    /// {B}'s origin in {A}, m.
    pub origin: Vector3<f64>,
}

impl Pose {
    pub const IDENTITY: Pose = Pose::from_arrays(
        [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        [0.0; 3],
    );

    #[inline]
    pub const fn new(rotation: Matrix3<f64>, origin: Vector3<f64>) -> Pose {
        Pose { rotation, origin }
    }

    /// From the rotation's rows and the origin (m).
    #[inline]
    pub const fn from_arrays(rows: [[f64; 3]; 3], origin: [f64; 3]) -> Pose {
        let [r1, r2, r3] = rows;
        Pose {
            rotation: Matrix3::new(
                r1[0], r1[1], r1[2], r2[0], r2[1], r2[2], r3[0], r3[1], r3[2],
            ),
            origin: Vector3::new(origin[0], origin[1], origin[2]),
        }
    }

    /// The rotation's rows.
    #[inline]
    pub fn rotation_rows(&self) -> [[f64; 3]; 3] {
        core::array::from_fn(|r| core::array::from_fn(|k| self.rotation[(r, k)]))
    }

    /// The origin as an array, m.
    #[inline]
    pub fn origin_array(&self) -> [f64; 3] {
        [self.origin.x, self.origin.y, self.origin.z]
    }

    /// A point given in {B}, in {A}: `rotation * p + origin`.
    #[inline]
    pub fn act(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.rotation * p + self.origin
    }

    /// A direction (or any free vector: a force, a velocity) given in {B}, in {A}: the
    /// rotation alone.
    #[inline]
    pub fn rotate(&self, v: &Vector3<f64>) -> Vector3<f64> {
        self.rotation * v
    }

    /// {A} in {B}: the rotation transposed, the origin `-rotation^T origin`.
    #[inline]
    pub fn inverse(&self) -> Pose {
        let t = self.rotation.transpose();
        Pose::new(t, -(t * self.origin))
    }

    #[inline]
    pub fn is_finite(&self) -> bool {
        self.rotation
            .iter()
            .chain(self.origin.iter())
            .all(|v| v.is_finite())
    }
}

impl Default for Pose {
    fn default() -> Pose {
        Pose::IDENTITY
    }
}

/// `a * b`: `b`, given in `a`'s frame, in the frame `a` is given in ({B} in {A} times {C} in
/// {B} is {C} in {A}).
impl Mul for Pose {
    type Output = Pose;
    #[inline]
    fn mul(self, b: Pose) -> Pose {
        Pose::new(self.rotation * b.rotation, self.act(&b.origin))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn turn_z(angle: f64, origin: [f64; 3]) -> Pose {
        let (s, c) = angle.sin_cos();
        Pose::from_arrays([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]], origin)
    }

    #[test]
    fn composition_acts_as_one_after_the_other() {
        let a = turn_z(0.7, [1.0, -2.0, 0.5]);
        let b = turn_z(-1.9, [0.3, 0.0, 2.0]);
        let p = Vector3::new(0.2, -0.4, 1.1);
        assert!(((a * b).act(&p) - a.act(&b.act(&p))).norm() < 1e-15);
        assert!(((a * b).rotate(&p) - a.rotate(&b.rotate(&p))).norm() < 1e-15);
    }

    #[test]
    fn inverse_undoes() {
        let a = turn_z(0.7, [1.0, -2.0, 0.5]);
        let p = Vector3::new(0.2, -0.4, 1.1);
        assert!((a.inverse().act(&a.act(&p)) - p).norm() < 1e-15);
        let identity = a * a.inverse();
        assert!((identity.rotation - Matrix3::identity()).norm() < 1e-15);
        assert!(identity.origin.norm() < 1e-15);
        assert_eq!(Pose::default(), Pose::IDENTITY);
    }

    #[test]
    fn rotation_moves_free_vectors_without_the_origin() {
        // A quarter turn about z, 1 m along x: x of {B} is y of {A}.
        let a = turn_z(core::f64::consts::FRAC_PI_2, [1.0, 0.0, 0.0]);
        let x = Vector3::new(1.0, 0.0, 0.0);
        assert!((a.rotate(&x) - Vector3::new(0.0, 1.0, 0.0)).norm() < 1e-15);
        assert!((a.act(&x) - Vector3::new(1.0, 1.0, 0.0)).norm() < 1e-15);
    }
}
