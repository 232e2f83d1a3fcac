//! The validated robot model: everything in SI units and radians, checked for physical sense.

use crate::angle::Angle;
use crate::frames::{rot_x, rot_y, rot_z};
pub use dh_core::Capsule;
use nalgebra::{Matrix3, Vector3};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Convention {
    /// Craig: `T(i-1 -> i) = RotX(alpha_{i-1}) TransX(a_{i-1}) RotZ(theta_i) TransZ(d_i)`.
    Modified,
    /// `T(i-1 -> i) = RotZ(theta_i) TransZ(d_i) TransX(a_i) RotX(alpha_i)`.
    Standard,
}

impl Convention {
    pub fn as_str(self) -> &'static str {
        match self {
            Convention::Modified => "modified",
            Convention::Standard => "standard",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    Revolute,
    Prismatic,
}

/// Symmetric inertia tensor about the centre of mass, in kg*m^2.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Inertia {
    pub xx: f64,
    pub yy: f64,
    pub zz: f64,
    pub xy: f64,
    pub xz: f64,
    pub yz: f64,
}

impl Inertia {
    pub fn matrix(&self) -> Matrix3<f64> {
        Matrix3::new(
            self.xx, self.xy, self.xz, self.xy, self.yy, self.yz, self.xz, self.yz, self.zz,
        )
    }

    /// The entries of a symmetric tensor (its upper triangle).
    pub fn from_matrix(m: &Matrix3<f64>) -> Inertia {
        Inertia {
            xx: m[(0, 0)],
            yy: m[(1, 1)],
            zz: m[(2, 2)],
            xy: m[(0, 1)],
            xz: m[(0, 2)],
            yz: m[(1, 2)],
        }
    }

    pub fn is_zero(&self) -> bool {
        self.matrix().iter().all(|&v| v == 0.0)
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Link {
    pub mass: f64,
    pub com: Vector3<f64>,
    pub inertia: Inertia,
    /// The link's outer surface, in the link's frame.
    pub capsule: Option<Capsule>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    pub name: String,
    pub kind: JointKind,
    pub alpha: Angle,
    pub a: f64,
    pub d: f64,
    pub theta: Angle,
    pub link: Link,
    /// Format 1.1: what the joint may do (for excitation trajectories); none by default.
    pub limits: JointLimits,
    /// Format 1.2: the drive's rotor inertia and friction; zero by default.
    pub drive: Drive,
}

/// A joint's drive, in SI units (`docs/robot-file.md`): what the motor adds to the torque the
/// links need, `drive_torques = joint_torques + armature * qdd + friction(qd)`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Drive {
    /// Reflected rotor inertia, kg*m^2 (kg for a prismatic joint).
    pub armature: f64,
    pub friction: Friction,
}

/// `tau_f = viscous * qd + coulomb * tanh(qd / smoothing) + offset`: N*m*s/rad, N*m, N*m and
/// rad/s (N*s/m, N, N and m/s for a prismatic joint).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Friction {
    pub viscous: f64,
    pub coulomb: f64,
    pub offset: f64,
    /// The speed over which Coulomb friction turns (the tanh's scale), > 0.
    pub smoothing: f64,
}

impl Friction {
    /// The default smoothing, rad/s (m/s).
    pub const SMOOTHING: f64 = 0.01;

    /// The friction torque at speed `qd`.
    pub fn torque(&self, qd: f64) -> f64 {
        crate::drive::friction_torque(self, &qd)
    }
}

impl Default for Friction {
    fn default() -> Self {
        Friction {
            viscous: 0.0,
            coulomb: 0.0,
            offset: 0.0,
            smoothing: Friction::SMOOTHING,
        }
    }
}

impl Drive {
    /// No armature and no friction: a file without `drive:`.
    pub fn is_none(&self) -> bool {
        *self == Drive::default()
    }
}

/// A joint's limits in SI units (rad or m, per second, per second squared), each optional.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct JointLimits {
    /// Lowest and highest position of q (the joint variable, offsets not included).
    pub position: Option<(f64, f64)>,
    pub velocity: Option<f64>,
    pub acceleration: Option<f64>,
}

impl JointLimits {
    pub fn is_empty(&self) -> bool {
        *self == JointLimits::default()
    }
}

/// A fixed frame's pose in another, as a robot file writes it (`origin`, `rpy`): the sensor
/// frame {S} in the base frame {0}, the tool frame in the last link frame {N}.
#[derive(Clone, Debug, PartialEq)]
pub struct FixedPose {
    pub origin: Vector3<f64>,
    /// roll, pitch, yaw: R = Rz(yaw) Ry(pitch) Rx(roll).
    pub rpy: [Angle; 3],
}

/// Pose of the sensor frame {S} in the base frame {0}.
pub type SensorPose = FixedPose;

impl FixedPose {
    pub fn identity() -> Self {
        FixedPose {
            origin: Vector3::zeros(),
            rpy: [Angle::ZERO; 3],
        }
    }

    /// Whether this is the identity, as an absent key means.
    pub fn is_identity(&self) -> bool {
        *self == FixedPose::identity()
    }

    /// Rotation from this frame's coordinates to the other's ({S} to {0}, the tool to {N}),
    /// with exact entries for quarter turns.
    pub fn rotation(&self) -> Matrix3<f64> {
        let [(sr, cr), (sp, cp), (sy, cy)] = self.rpy.map(Angle::sin_cos);
        let (rz, ry, rx) = (rot_z(sy, cy), rot_y(sp, cp), rot_x(sr, cr));
        rz * ry * rx
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Robot {
    /// `name` as written in the file.
    pub name: String,
    /// UpperCamelCase of `name`: the generated type's name.
    pub type_name: String,
    pub description: Option<String>,
    pub convention: Convention,
    /// m/s^2 in {0}.
    pub gravity: Vector3<f64>,
    pub sensor: SensorPose,
    /// The flange's pose in the last link frame {N} (format 1.2 `tool`; identity without).
    pub tool: FixedPose,
    pub base: Option<Link>,
    pub joints: Vec<Joint>,
}

impl Robot {
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    pub fn total_mass(&self) -> f64 {
        self.base.as_ref().map_or(0.0, |b| b.mass)
            + self.joints.iter().map(|j| j.link.mass).sum::<f64>()
    }
}

pub const STANDARD_GRAVITY: f64 = 9.80665;

/// UpperCamelCase of a robot name (`kuka_kr1000_titan` -> `KukaKr1000Titan`), or why it makes
/// no Rust type name.
pub fn type_name_of(name: &str) -> Result<String, String> {
    if name.is_empty() {
        return Err("the name is empty; it must make a Rust type name".into());
    }
    if let Some(bad) = name
        .chars()
        .find(|c| !(c.is_ascii_alphanumeric() || *c == '_' || *c == '-'))
    {
        return Err(format!(
            "`{name}` makes no Rust identifier: `{bad}` is not allowed (use ASCII letters, digits, `_` or `-`)"
        ));
    }
    let camel: String = name
        .split(['_', '-'])
        .filter(|part| !part.is_empty())
        .map(|part| {
            let mut chars = part.chars();
            let first = chars.next().map(|c| c.to_ascii_uppercase());
            first.into_iter().chain(chars).collect::<String>()
        })
        .collect();
    match camel.chars().next() {
        None => Err(format!(
            "`{name}` makes no Rust identifier: it has no letters or digits"
        )),
        Some(c) if !c.is_ascii_alphabetic() => Err(format!(
            "`{name}` makes no Rust identifier: `{camel}` must start with a letter"
        )),
        _ if camel == "Self" => Err(format!("`{name}` makes `Self`, a Rust keyword")),
        _ => Ok(camel),
    }
}

/// Why an inertia tensor about the COM is physically impossible, if it is (the rule of
/// `dh_core::check_inertia`, which payloads share). Point masses (all zero) and thin rods (one
/// principal moment zero, the other two equal) are allowed.
///
/// `rounding` is how far the principal moments may be off because the file rounded the
/// entries (half a unit in each one's last digit, summed): a violation smaller than that, up to
/// [`ROUNDING_CAP`](dh_core::inertia::ROUNDING_CAP) of the largest moment, is accepted (a thin plate written
/// `xx: 0.000833, yy: 0.000833, zz: 0.00167`), a larger one refused.
pub fn inertia_problem(inertia: &Inertia, rounding: f64) -> Option<String> {
    dh_core::check_inertia(&inertia.matrix(), rounding)
        .err()
        .map(|problem| problem.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn type_names() {
        assert_eq!(
            type_name_of("kuka_kr1000_titan").unwrap(),
            "KukaKr1000Titan"
        );
        assert_eq!(type_name_of("puma-560").unwrap(), "Puma560");
        assert_eq!(type_name_of("UR5e").unwrap(), "UR5e");
        assert!(type_name_of("").is_err());
        assert!(type_name_of("560arm").is_err());
        assert!(type_name_of("my robot").is_err());
        assert!(type_name_of("self").is_err());
        assert!(type_name_of("__").is_err());
    }

    #[test]
    fn inertia_checks() {
        let ok = Inertia {
            xx: 2.0,
            yy: 3.0,
            zz: 4.0,
            ..Default::default()
        };
        assert!(inertia_problem(&ok, 0.0).is_none());
        let rod = Inertia {
            xx: 0.0,
            yy: 1.0,
            zz: 1.0,
            ..Default::default()
        };
        assert!(inertia_problem(&rod, 0.0).is_none());
        assert!(inertia_problem(&Inertia::default(), 0.0).is_none());
        let negative = Inertia {
            xx: -1.0,
            yy: 3.0,
            zz: 4.0,
            ..Default::default()
        };
        assert!(inertia_problem(&negative, 0.0)
            .unwrap()
            .contains("negative"));
        let triangle = Inertia {
            xx: 1.0,
            yy: 1.0,
            zz: 3.0,
            ..Default::default()
        };
        assert!(inertia_problem(&triangle, 0.0)
            .unwrap()
            .contains("triangle"));
        // Products of inertia can make a diagonal-looking tensor impossible.
        let product = Inertia {
            xx: 1.0,
            yy: 1.0,
            zz: 1.0,
            xy: 1.5,
            ..Default::default()
        };
        assert!(inertia_problem(&product, 0.0).unwrap().contains("negative"));
    }

    #[test]
    fn sensor_rotation_is_exact_for_quarter_turns() {
        let pose = SensorPose {
            origin: Vector3::zeros(),
            rpy: [Angle::ZERO, Angle::ZERO, Angle::from_degrees(90.0)],
        };
        assert_eq!(
            pose.rotation(),
            Matrix3::new(0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0)
        );
    }
}
