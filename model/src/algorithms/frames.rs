//! The frame math of D-H chains, each piece once, over [`Scalar`] so that the recursion, the
//! kinematics and the generated code share it: elementary rotations, the step between joint
//! frames, the quarter-turn rule for joint offsets, and the change from {0} to the sensor
//! frame {S}.

use crate::angle::Angle;
use crate::robot::SensorPose;
use crate::scalar::{c, constant_matrix, constant_vector, cross, mat_mul, mat_vec, Scalar};
use nalgebra::{Matrix3, Vector3};

/// Rotation about x by the angle whose sine and cosine are `s`, `co`.
pub fn rot_x<S: Scalar>(s: S, co: S) -> Matrix3<S> {
    Matrix3::new(
        c(1.0),
        c(0.0),
        c(0.0),
        c(0.0),
        co.clone(),
        -s.clone(),
        c(0.0),
        s,
        co,
    )
}

/// Rotation about y.
pub fn rot_y<S: Scalar>(s: S, co: S) -> Matrix3<S> {
    Matrix3::new(
        co.clone(),
        c(0.0),
        s.clone(),
        c(0.0),
        c(1.0),
        c(0.0),
        -s,
        c(0.0),
        co,
    )
}

/// Rotation about z.
pub fn rot_z<S: Scalar>(s: S, co: S) -> Matrix3<S> {
    Matrix3::new(
        co.clone(),
        -s.clone(),
        c(0.0),
        s,
        co,
        c(0.0),
        c(0.0),
        c(0.0),
        c(1.0),
    )
}

/// Sine and cosine of a constant angle (exact for quarter turns), as scalars.
pub fn angle_sin_cos<S: Scalar>(angle: Angle) -> (S, S) {
    let (s, co) = angle.sin_cos();
    (c(s), c(co))
}

/// `RotX(angle)` of a constant angle.
pub fn rot_x_of(angle: Angle) -> Matrix3<f64> {
    let (s, co) = angle.sin_cos();
    rot_x(s, co)
}

/// `RotZ(angle)` of a constant angle.
pub fn rot_z_of(angle: Angle) -> Matrix3<f64> {
    let (s, co) = angle.sin_cos();
    rot_z(s, co)
}

/// sin and cos of `q + offset` for a revolute joint: for a quarter-turn offset an exact
/// permutation of sin q and cos q (no multiplication, no rounding), otherwise the sine and
/// cosine of the sum. Named `s{link}`, `c{link}` in generated code.
pub fn joint_sin_cos<S: Scalar>(q: &S, offset: Angle, link: usize) -> (S, S) {
    let name = |s: S, what: &str| s.named(|| format!("{what}{link}"));
    let (s, co) = match offset.quarter_turns() {
        Some(_) => q.sin_cos(),
        None => (q.clone() + c(offset.radians())).sin_cos(),
    };
    let (s, co) = (name(s, "s"), name(co, "c"));
    match offset.quarter_turns() {
        Some(1) => (co, -s),
        Some(2) => (-s, -co),
        Some(3) => (-co, s),
        _ => (s, co),
    }
}

/// The rotation `RotX(alpha) RotZ(theta)` from a joint frame to the next (modified D-H), as
/// sines and cosines, applied without forming the matrix: the products the recursion needs.
pub struct StepRotation<S> {
    pub sin_alpha: S,
    pub cos_alpha: S,
    pub sin_theta: S,
    pub cos_theta: S,
}

impl<S: Scalar> StepRotation<S> {
    /// Parent coordinates -> child coordinates: `RotZ(theta)^T RotX(alpha)^T v`.
    pub fn to_child(&self, v: &Vector3<S>) -> Vector3<S> {
        let (sa, ca, st, ct) = (
            &self.sin_alpha,
            &self.cos_alpha,
            &self.sin_theta,
            &self.cos_theta,
        );
        let y = ca.clone() * v.y.clone() + sa.clone() * v.z.clone();
        let z = ca.clone() * v.z.clone() - sa.clone() * v.y.clone();
        Vector3::new(
            ct.clone() * v.x.clone() + st.clone() * y.clone(),
            ct.clone() * y - st.clone() * v.x.clone(),
            z,
        )
    }

    /// Child coordinates -> parent coordinates: `RotX(alpha) RotZ(theta) v`.
    pub fn to_parent(&self, v: &Vector3<S>) -> Vector3<S> {
        let (sa, ca, st, ct) = (
            &self.sin_alpha,
            &self.cos_alpha,
            &self.sin_theta,
            &self.cos_theta,
        );
        let x = ct.clone() * v.x.clone() - st.clone() * v.y.clone();
        let y = st.clone() * v.x.clone() + ct.clone() * v.y.clone();
        Vector3::new(
            x,
            ca.clone() * y.clone() - sa.clone() * v.z.clone(),
            sa.clone() * y + ca.clone() * v.z.clone(),
        )
    }

    /// Origin of the child frame in the parent frame for `RotX(alpha) TransX(a) RotZ(theta)
    /// TransZ(d)`: `(a, -sin(alpha) d, cos(alpha) d)`.
    pub fn child_origin(&self, a: f64, d: S) -> Vector3<S> {
        Vector3::new(
            c(a),
            -(self.sin_alpha.clone() * d.clone()),
            self.cos_alpha.clone() * d,
        )
    }
}

/// The change from the base frame {0} to the sensor frame {S}.
#[derive(Clone, Debug, PartialEq)]
pub struct SensorFrame {
    /// {S} -> {0}.
    pub rotation: Matrix3<f64>,
    /// Origin of {S} in {0}.
    pub origin: Vector3<f64>,
}

impl SensorFrame {
    pub fn of(pose: &SensorPose) -> SensorFrame {
        SensorFrame {
            rotation: pose.rotation(),
            origin: pose.origin,
        }
    }

    /// A point given in {0}, in {S}.
    pub fn point<S: Scalar>(&self, p: &Vector3<S>) -> Vector3<S> {
        let r_t = constant_matrix::<S>(&self.rotation.transpose());
        mat_vec(&r_t, &(p.clone() - constant_vector(&self.origin)))
    }

    /// A frame's axes given in {0} (the columns of `rotation`), in {S}.
    pub fn rotation<S: Scalar>(&self, rotation: &Matrix3<S>) -> Matrix3<S> {
        mat_mul(&constant_matrix::<S>(&self.rotation.transpose()), rotation)
    }

    /// A direction given in {0}, in {S}.
    pub fn vector<S: Scalar>(&self, v: &Vector3<S>) -> Vector3<S> {
        mat_vec(&constant_matrix::<S>(&self.rotation.transpose()), v)
    }

    /// A wrench given in {0} with its moment about the origin of {0}: in {S}, moment about
    /// the origin of {S}.
    pub fn wrench<S: Scalar>(
        &self,
        force: &Vector3<S>,
        moment: &Vector3<S>,
    ) -> (Vector3<S>, Vector3<S>) {
        let moment_at_sensor = moment.clone() - cross(&constant_vector(&self.origin), force);
        let r_t = constant_matrix::<S>(&self.rotation.transpose());
        (mat_vec(&r_t, force), mat_vec(&r_t, &moment_at_sensor))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quarter_turn_offsets_are_exact_permutations() {
        for k in 0..4u8 {
            let offset = Angle::from_degrees(90.0 * f64::from(k));
            for q in [0.3, -1.2, 2.9] {
                let (s, co) = joint_sin_cos(&q, offset, 1);
                let angle = q + offset.radians();
                assert!((s - angle.sin()).abs() < 1e-15 && (co - angle.cos()).abs() < 1e-15);
                // Exactly the signed sine or cosine of q itself.
                let (sq, cq) = q.sin_cos();
                assert!([sq, -sq, cq, -cq].contains(&s) && [sq, -sq, cq, -cq].contains(&co));
            }
        }
        let (s, co) = joint_sin_cos(&0.3, Angle::from_degrees(30.0), 1);
        assert!((s - 0.3f64.to_radians().sin()).abs() > 0.1);
        assert_eq!((s, co), (0.3 + 30f64.to_radians()).sin_cos());
    }

    #[test]
    fn step_rotation_is_rot_x_times_rot_z() {
        let (alpha, theta) = (0.7f64, -1.9f64);
        let step = StepRotation {
            sin_alpha: alpha.sin(),
            cos_alpha: alpha.cos(),
            sin_theta: theta.sin(),
            cos_theta: theta.cos(),
        };
        let r = rot_x(alpha.sin(), alpha.cos()) * rot_z(theta.sin(), theta.cos());
        let v = Vector3::new(0.3, -2.0, 1.1);
        assert!((step.to_parent(&v) - r * v).norm() < 1e-15);
        assert!((step.to_child(&v) - r.transpose() * v).norm() < 1e-15);
        // The child origin is RotX(alpha) (a, 0, 0) + RotX(alpha) RotZ(theta) (0, 0, d).
        let (a, d) = (0.4, 0.25);
        let expected = rot_x(alpha.sin(), alpha.cos()) * Vector3::new(a, 0.0, 0.0)
            + r * Vector3::new(0.0, 0.0, d);
        assert!((step.child_origin(a, d) - expected).norm() < 1e-15);
    }

    #[test]
    fn sensor_change_moves_the_moment_and_rotates() {
        // {S} 1 m above {0}, turned 90 degrees about z.
        let frame = SensorFrame {
            rotation: rot_z(1.0, 0.0),
            origin: Vector3::new(0.0, 0.0, 1.0),
        };
        assert_eq!(
            frame.point(&Vector3::new(1.0, 0.0, 1.0)),
            Vector3::new(0.0, -1.0, 0.0)
        );
        // 10 N along x at the origin of {0}: about the origin of {S} (1 m above) that is a
        // moment of -r x F = (0, -10, 0) in {0}, i.e. (-10, 0, 0) in {S}; the force is
        // (0, -10, 0) in {S}.
        let (f, m) = frame.wrench(&Vector3::new(10.0, 0.0, 0.0), &Vector3::zeros());
        assert_eq!(f, Vector3::new(0.0, -10.0, 0.0));
        assert_eq!(m, Vector3::new(-10.0, 0.0, 0.0));
    }
}
