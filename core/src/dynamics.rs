//! The trait that every robot model implements: the types `dh_robot!` generates (unit structs,
//! so `&self` costs nothing) and runtime models loaded from a file or identified.

use crate::{Capsule, Payload, Wrench};

/// The payload's share of the base wrench, linear in its ten parameters: `Y * p` with `p =`
/// [`Payload::parameters`] is what the payload adds to [`RobotDynamics::base_wrench`]. Rows are
/// `[fx, fy, fz, mx, my, mz]` in {S}.
pub type PayloadRegressor = nalgebra::SMatrix<f64, 6, 10>;

/// Rigid-body dynamics of a serial robot with `N` joints, for base-sensor compensation.
///
/// Units are SI: joint positions in rad (m for prismatic joints), velocities and accelerations
/// per second and per second squared; wrenches in {S}, the sensor frame, with the moment about
/// its origin.
pub trait RobotDynamics<const N: usize> {
    /// `name` in the robot file.
    fn name(&self) -> &str;
    /// Joint names from the base to the flange.
    fn joint_names(&self) -> [&str; N];
    /// Mass of all links, the base link included, kg.
    fn total_mass(&self) -> f64;
    /// Wrench that the robot exerts on the sensor, in {S}, moment about the origin of {S}.
    fn base_wrench(&self, q: &[f64; N], qd: &[f64; N], qdd: &[f64; N]) -> Wrench;
    /// The base wrench with `qd = qdd = 0`.
    fn gravity_wrench(&self, q: &[f64; N]) -> Wrench;
    /// Joint torques (forces for prismatic joints) that produce this motion.
    fn joint_torques(&self, q: &[f64; N], qd: &[f64; N], qdd: &[f64; N]) -> [f64; N];
    /// Both from one pass of the recursion.
    fn base_wrench_and_joint_torques(
        &self,
        q: &[f64; N],
        qd: &[f64; N],
        qdd: &[f64; N],
    ) -> (Wrench, [f64; N]);
    /// Each link's capsule in {S} at `q` (`None` where the file gives none).
    fn capsules(&self, q: &[f64; N]) -> [Option<Capsule>; N];
    /// [`base_wrench`](Self::base_wrench) with `payload` fixed to the last link.
    fn base_wrench_with_payload(
        &self,
        q: &[f64; N],
        qd: &[f64; N],
        qdd: &[f64; N],
        payload: &Payload,
    ) -> Wrench;
    /// [`gravity_wrench`](Self::gravity_wrench) with `payload` fixed to the last link.
    fn gravity_wrench_with_payload(&self, q: &[f64; N], payload: &Payload) -> Wrench;
    /// [`joint_torques`](Self::joint_torques) with `payload` fixed to the last link.
    fn joint_torques_with_payload(
        &self,
        q: &[f64; N],
        qd: &[f64; N],
        qdd: &[f64; N],
        payload: &Payload,
    ) -> [f64; N];
    /// Both with `payload`, from one pass.
    fn base_wrench_and_joint_torques_with_payload(
        &self,
        q: &[f64; N],
        qd: &[f64; N],
        qdd: &[f64; N],
        payload: &Payload,
    ) -> (Wrench, [f64; N]);
    /// What a payload adds to the base wrench, per unit of each of its ten parameters.
    fn payload_regressor(&self, q: &[f64; N], qd: &[f64; N], qdd: &[f64; N]) -> PayloadRegressor;
}

impl<R: RobotDynamics<N> + ?Sized, const N: usize> RobotDynamics<N> for &R {
    fn name(&self) -> &str {
        (**self).name()
    }
    fn joint_names(&self) -> [&str; N] {
        (**self).joint_names()
    }
    fn total_mass(&self) -> f64 {
        (**self).total_mass()
    }
    #[inline]
    fn base_wrench(&self, q: &[f64; N], qd: &[f64; N], qdd: &[f64; N]) -> Wrench {
        (**self).base_wrench(q, qd, qdd)
    }
    #[inline]
    fn gravity_wrench(&self, q: &[f64; N]) -> Wrench {
        (**self).gravity_wrench(q)
    }
    #[inline]
    fn joint_torques(&self, q: &[f64; N], qd: &[f64; N], qdd: &[f64; N]) -> [f64; N] {
        (**self).joint_torques(q, qd, qdd)
    }
    #[inline]
    fn base_wrench_and_joint_torques(
        &self,
        q: &[f64; N],
        qd: &[f64; N],
        qdd: &[f64; N],
    ) -> (Wrench, [f64; N]) {
        (**self).base_wrench_and_joint_torques(q, qd, qdd)
    }
    fn capsules(&self, q: &[f64; N]) -> [Option<Capsule>; N] {
        (**self).capsules(q)
    }
    #[inline]
    fn base_wrench_with_payload(
        &self,
        q: &[f64; N],
        qd: &[f64; N],
        qdd: &[f64; N],
        payload: &Payload,
    ) -> Wrench {
        (**self).base_wrench_with_payload(q, qd, qdd, payload)
    }
    #[inline]
    fn gravity_wrench_with_payload(&self, q: &[f64; N], payload: &Payload) -> Wrench {
        (**self).gravity_wrench_with_payload(q, payload)
    }
    #[inline]
    fn joint_torques_with_payload(
        &self,
        q: &[f64; N],
        qd: &[f64; N],
        qdd: &[f64; N],
        payload: &Payload,
    ) -> [f64; N] {
        (**self).joint_torques_with_payload(q, qd, qdd, payload)
    }
    #[inline]
    fn base_wrench_and_joint_torques_with_payload(
        &self,
        q: &[f64; N],
        qd: &[f64; N],
        qdd: &[f64; N],
        payload: &Payload,
    ) -> (Wrench, [f64; N]) {
        (**self).base_wrench_and_joint_torques_with_payload(q, qd, qdd, payload)
    }
    #[inline]
    fn payload_regressor(&self, q: &[f64; N], qd: &[f64; N], qdd: &[f64; N]) -> PayloadRegressor {
        (**self).payload_regressor(q, qd, qdd)
    }
}
