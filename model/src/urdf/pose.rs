//! Rigid transforms between URDF frames, with exact entries for quarter turns.

use super::xml::Origin;
use super::ANGLE_TOLERANCE_RAD;
use crate::angle::Angle;
use crate::frames::{rot_x, rot_y, rot_z};
use nalgebra::{Matrix3, Vector3};

/// A rigid transform: `rotation` and `origin` of a frame in another.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    pub rotation: Matrix3<f64>,
    pub origin: Vector3<f64>,
}

impl Pose {
    pub fn identity() -> Pose {
        Pose {
            rotation: Matrix3::identity(),
            origin: Vector3::zeros(),
        }
    }

    /// `<origin xyz rpy>`: R = Rz(yaw) Ry(pitch) Rx(roll), angles within
    /// [`ANGLE_TOLERANCE_RAD`] of a quarter turn taken as one (exact zeros in R).
    pub fn of_origin(origin: &Origin) -> Pose {
        let [(sr, cr), (sp, cp), (sy, cy)] = origin
            .rpy
            .map(|a| Angle::from_radians_within(a, ANGLE_TOLERANCE_RAD).sin_cos());
        Pose {
            rotation: rot_z(sy, cy) * rot_y(sp, cp) * rot_x(sr, cr),
            origin: origin.xyz,
        }
    }

    /// This frame followed by `child`, given in this frame.
    pub fn then(&self, child: &Pose) -> Pose {
        Pose {
            rotation: self.rotation * child.rotation,
            origin: self.origin + self.rotation * child.origin,
        }
    }

    pub fn inverse(&self) -> Pose {
        let t = self.rotation.transpose();
        Pose {
            rotation: t,
            origin: -(t * self.origin),
        }
    }

    pub fn point(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.origin + self.rotation * p
    }
}

/// Rotation by `angle` about a unit axis (Rodrigues), exact for quarter turns about x, y, z.
pub fn axis_rotation(axis: &Vector3<f64>, angle: Angle) -> Matrix3<f64> {
    let (s, c) = angle.sin_cos();
    let k = axis.cross_matrix();
    Matrix3::identity() + k * s + k * k * (1.0 - c)
}
