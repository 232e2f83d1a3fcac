//! The drive model of the robot file (format 1.2): what each joint's motor adds to the torque
//! its links need, written once over any [`Scalar`] for the generated code, the runtime model
//! and the monitors' f64.

use crate::robot::{Drive, Friction};
use crate::scalar::{c, Scalar};

/// `viscous * qd + coulomb * tanh(qd / smoothing) + offset`; terms that are zero in the file
/// are left out, so generated code pays only for what the file has.
pub fn friction_torque<S: Scalar>(friction: &Friction, qd: &S) -> S {
    let mut tau = S::zero();
    if friction.viscous != 0.0 {
        tau += c::<S>(friction.viscous) * qd.clone();
    }
    if friction.coulomb != 0.0 {
        let turn = (qd.clone() * c(1.0 / friction.smoothing)).tanh();
        tau += c::<S>(friction.coulomb) * turn;
    }
    if friction.offset != 0.0 {
        tau += c(friction.offset);
    }
    tau
}

/// What the drive adds to a joint's torque: `armature * qdd + friction(qd)`.
pub fn drive_torque<S: Scalar>(drive: &Drive, qd: &S, qdd: &S) -> S {
    let mut tau = friction_torque(&drive.friction, qd);
    if drive.armature != 0.0 {
        tau += c::<S>(drive.armature) * qdd.clone();
    }
    tau
}
