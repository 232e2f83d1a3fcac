//! The trait that every robot model implements: the types `dh_robot!` generates (unit structs,
//! so `&self` costs nothing) and runtime models loaded from a file or identified.

use crate::{Capsule, JointAxis, Payload, Wrench};

/// The payload's share of the base wrench, linear in its ten parameters: `Y * p` with `p =`
/// [`Payload::parameters`] is what the payload adds to [`RobotDynamics::base_wrench`]. Rows are
/// `[fx, fy, fz, mx, my, mz]` in {S}.
pub type PayloadRegressor = nalgebra::SMatrix<f64, 6, 10>;

/// The mass matrix from joint torques: column j is `torques(e_j) - gravity` (the robot at rest,
/// joint j accelerating at 1). The fallback for robots too large for straight-line joint-space
/// code; generated types up to `dh_codegen`'s limit and runtime models (composite bodies)
/// override it.
#[allow(clippy::needless_range_loop)]
fn mass_matrix_from<const N: usize>(
    torques: impl Fn(&[f64; N]) -> [f64; N],
    gravity: [f64; N],
) -> [[f64; N]; N] {
    let mut m = [[0.0; N]; N];
    for j in 0..N {
        let mut unit = [0.0; N];
        unit[j] = 1.0;
        let column = torques(&unit);
        for i in j..N {
            m[i][j] = column[i] - gravity[i];
            m[j][i] = m[i][j];
        }
    }
    m
}

/// M x = tau - bias by LDL^T (M symmetric positive definite): L below the diagonal and D on it
/// overwrite a copy of M.
// Index loops: the factorisation reads rows and columns of the same matrix.
#[allow(clippy::needless_range_loop)]
fn solve_ldl<const N: usize>(m: &[[f64; N]; N], tau: &[f64; N], bias: &[f64; N]) -> [f64; N] {
    let mut l = *m;
    for j in 0..N {
        for k in 0..j {
            l[j][j] -= l[j][k] * l[j][k] * l[k][k];
        }
        for i in j + 1..N {
            let mut v = l[i][j];
            for k in 0..j {
                v -= l[i][k] * l[j][k] * l[k][k];
            }
            l[i][j] = v / l[j][j];
        }
    }
    let mut x: [f64; N] = core::array::from_fn(|i| tau[i] - bias[i]);
    for i in 0..N {
        for k in 0..i {
            x[i] -= l[i][k] * x[k];
        }
    }
    for i in 0..N {
        x[i] /= l[i][i];
    }
    for i in (0..N).rev() {
        for k in i + 1..N {
            x[i] -= l[k][i] * x[k];
        }
    }
    x
}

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
    /// Each joint's axis in {S} at `q`: the Jacobian of a contact point, for fitting a contact
    /// to the drives' torques as well as the base wrench.
    fn joint_axes(&self, q: &[f64; N]) -> [JointAxis; N];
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
    /// The joint-space mass matrix M(q).
    fn mass_matrix(&self, q: &[f64; N]) -> [[f64; N]; N] {
        mass_matrix_from(
            |qdd| self.joint_torques(q, &[0.0; N], qdd),
            self.gravity_torques(q),
        )
    }
    /// [`mass_matrix`](Self::mass_matrix) with `payload` fixed to the last link.
    fn mass_matrix_with_payload(&self, q: &[f64; N], payload: &Payload) -> [[f64; N]; N] {
        mass_matrix_from(
            |qdd| self.joint_torques_with_payload(q, &[0.0; N], qdd, payload),
            self.gravity_torques_with_payload(q, payload),
        )
    }
    /// Coriolis, centrifugal and gravity torques: `joint_torques(q, qd, 0)`.
    fn bias_torques(&self, q: &[f64; N], qd: &[f64; N]) -> [f64; N] {
        self.joint_torques(q, qd, &[0.0; N])
    }
    /// [`bias_torques`](Self::bias_torques) with `payload` fixed to the last link.
    fn bias_torques_with_payload(
        &self,
        q: &[f64; N],
        qd: &[f64; N],
        payload: &Payload,
    ) -> [f64; N] {
        self.joint_torques_with_payload(q, qd, &[0.0; N], payload)
    }
    /// Gravity torques: `joint_torques(q, 0, 0)`.
    fn gravity_torques(&self, q: &[f64; N]) -> [f64; N] {
        self.joint_torques(q, &[0.0; N], &[0.0; N])
    }
    /// [`gravity_torques`](Self::gravity_torques) with `payload` fixed to the last link.
    fn gravity_torques_with_payload(&self, q: &[f64; N], payload: &Payload) -> [f64; N] {
        self.joint_torques_with_payload(q, &[0.0; N], &[0.0; N], payload)
    }
    /// Joint accelerations from torques `tau`: M(q)^-1 (tau - bias).
    fn forward_dynamics(&self, q: &[f64; N], qd: &[f64; N], tau: &[f64; N]) -> [f64; N] {
        solve_ldl(&self.mass_matrix(q), tau, &self.bias_torques(q, qd))
    }
    /// [`forward_dynamics`](Self::forward_dynamics) with `payload` fixed to the last link.
    fn forward_dynamics_with_payload(
        &self,
        q: &[f64; N],
        qd: &[f64; N],
        tau: &[f64; N],
        payload: &Payload,
    ) -> [f64; N] {
        solve_ldl(
            &self.mass_matrix_with_payload(q, payload),
            tau,
            &self.bias_torques_with_payload(q, qd, payload),
        )
    }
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
    fn joint_axes(&self, q: &[f64; N]) -> [JointAxis; N] {
        (**self).joint_axes(q)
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
    #[inline]
    fn mass_matrix(&self, q: &[f64; N]) -> [[f64; N]; N] {
        (**self).mass_matrix(q)
    }
    #[inline]
    fn mass_matrix_with_payload(&self, q: &[f64; N], payload: &Payload) -> [[f64; N]; N] {
        (**self).mass_matrix_with_payload(q, payload)
    }
    #[inline]
    fn bias_torques(&self, q: &[f64; N], qd: &[f64; N]) -> [f64; N] {
        (**self).bias_torques(q, qd)
    }
    #[inline]
    fn bias_torques_with_payload(
        &self,
        q: &[f64; N],
        qd: &[f64; N],
        payload: &Payload,
    ) -> [f64; N] {
        (**self).bias_torques_with_payload(q, qd, payload)
    }
    #[inline]
    fn gravity_torques(&self, q: &[f64; N]) -> [f64; N] {
        (**self).gravity_torques(q)
    }
    #[inline]
    fn gravity_torques_with_payload(&self, q: &[f64; N], payload: &Payload) -> [f64; N] {
        (**self).gravity_torques_with_payload(q, payload)
    }
    #[inline]
    fn forward_dynamics(&self, q: &[f64; N], qd: &[f64; N], tau: &[f64; N]) -> [f64; N] {
        (**self).forward_dynamics(q, qd, tau)
    }
    #[inline]
    fn forward_dynamics_with_payload(
        &self,
        q: &[f64; N],
        qd: &[f64; N],
        tau: &[f64; N],
        payload: &Payload,
    ) -> [f64; N] {
        (**self).forward_dynamics_with_payload(q, qd, tau, payload)
    }
}
