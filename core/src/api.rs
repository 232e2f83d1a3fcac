//! The generated API, written once: every function that `dh_robot!` generates and
//! [`RobotDynamics`](crate::RobotDynamics) declares, as one table.
//!
//! [`robot_api!`](crate::robot_api) hands the table to a macro of the caller's. Each row is one
//! function:
//!
//! - `name`, and `with_payload`: the name of its variant with a payload fixed to the last link,
//!   where it has one (the same inputs, then `payload: &Payload`);
//! - `inputs`: joint vectors, each `&[f64; N]`, from `q`, `qd`, `qdd` and `tau` (an input left
//!   out is zero);
//! - `output`: the result's shape, one of `Wrench`, `Momentum`, `JointVector label`,
//!   `WrenchAndTorques`, `JointMatrix label`, `PayloadRegressor`, `Capsules`, `JointAxes`,
//!   `Poses`, `Pose`, `Jacobian` (6 x N), `LinearAngular` (six values, linear then angular)
//!   (`label` names the entries in generated code: `tau3`, `m2_1`);
//! - `kind`: `NewtonEuler` (one pass of the recursion), `JointSpace` (straight-line only up to
//!   the generator's joint limit, the trait's default beyond it), `Regressor` or `Kinematics`;
//! - `variants`: `f32, batch` where `dh_robot!(.., f32, batch)` also emits `<name>_f32` and
//!   `<name>_batch`;
//! - `default`: the function of [`defaults`] that the trait falls back on, where there is one;
//! - `doc`: its documentation, for the trait and for generated code alike.
//!
//! Every field is present in every row, in this order; lists and the fields that may be
//! absent (`with_payload`, `variants`, `default`) are in brackets, empty where absent, so
//! that each reader matches a row with one pattern.
//!
//! Its readers (`docs/architecture.md`): this crate defines the trait and its `&R` impl from
//! it; `dh-model` implements the trait for its runtime model (each row's recording, over
//! `f64`); `dh-codegen` renders the generated functions, their trait impl and the stub for a
//! robot file with errors; the facade lists the rows in `dh_dynamics::generated`; a test
//! builds a model with only the required methods; the Python module (`python/`) makes each row
//! a method over numpy arrays. Adding a function is a row here, its
//! recording in `dh-model` (`algorithms/recordings.rs`), and tests.

/// Calls `$callback! { rows }` with the table of the generated API (see the [module
/// docs](crate::api)).
#[doc(hidden)]
#[macro_export]
macro_rules! robot_api {
    ($callback:ident) => {
        $callback! {
            {
                name: base_wrench,
                with_payload: [base_wrench_with_payload],
                inputs: [q, qd, qdd],
                output: [Wrench],
                kind: NewtonEuler,
                variants: [f32, batch],
                default: [],
                doc: "Wrench that the robot exerts on the sensor, in {S}, moment about the origin of \
                      {S}, for joint positions `q`, velocities `qd` and accelerations `qdd` (SI). \
                      The compensated sensor reading is `raw - base_wrench(q, qd, qdd)`",
            }
            {
                name: gravity_wrench,
                with_payload: [gravity_wrench_with_payload],
                inputs: [q],
                output: [Wrench],
                kind: NewtonEuler,
                variants: [f32, batch],
                default: [],
                doc: "The base wrench with `qd = qdd = 0`: the static (gravity) load on the sensor",
            }
            {
                name: base_momentum,
                with_payload: [base_momentum_with_payload],
                inputs: [q, qd],
                output: [Momentum],
                kind: NewtonEuler,
                variants: [f32, batch],
                default: [],
                doc: "The robot's linear momentum (N*s) and its angular momentum about the origin \
                      of {S} (N*m*s), both in {S}, for joint positions `q` and velocities `qd`: \
                      `base_wrench(q, qd, qdd) - gravity_wrench(q)` is minus its rate of change, \
                      so that the sensor's integral over a period can be held against its change \
                      without accelerations. It is minus the base wrench of the robot without \
                      gravity accelerating at `qd` from rest, so the generated code is the \
                      recursion's, velocities where accelerations stand (`wd<i>`, `vd<i>`)",
            }
            {
                name: joint_torques,
                with_payload: [joint_torques_with_payload],
                inputs: [q, qd, qdd],
                output: [JointVector tau],
                kind: NewtonEuler,
                variants: [f32, batch],
                default: [],
                doc: "Joint torques (N*m; forces in N for prismatic joints) that produce this \
                      motion, without friction",
            }
            {
                name: drive_torques,
                with_payload: [drive_torques_with_payload],
                inputs: [q, qd, qdd],
                output: [JointVector tau],
                kind: NewtonEuler,
                variants: [f32, batch],
                default: [],
                doc: "The torques the drives deliver for this motion (N*m; N for prismatic \
                      joints): `joint_torques` plus each joint's drive from the robot file, \
                      `armature * qdd + viscous * qd + coulomb * tanh(qd / smoothing) + \
                      offset`; what a controller logs as its joints' torques",
            }
            {
                name: base_wrench_and_joint_torques,
                with_payload: [base_wrench_and_joint_torques_with_payload],
                inputs: [q, qd, qdd],
                output: [WrenchAndTorques],
                kind: NewtonEuler,
                variants: [f32, batch],
                default: [],
                doc: "`base_wrench` and `joint_torques` from one pass of the recursion, for \
                      callers that need both",
            }
            {
                name: payload_regressor,
                with_payload: [],
                inputs: [q, qd, qdd],
                output: [PayloadRegressor],
                kind: Regressor,
                variants: [],
                default: [],
                doc: "What a payload adds to `base_wrench` per unit of each of its ten \
                      parameters: `base_wrench_with_payload(q, qd, qdd, &p)` is \
                      `base_wrench(q, qd, qdd)` plus this matrix times `p.parameters()` (rows \
                      fx, fy, fz, mx, my, mz in {S})",
            }
            {
                name: mass_matrix,
                with_payload: [mass_matrix_with_payload],
                inputs: [q],
                output: [JointMatrix m],
                kind: JointSpace,
                variants: [],
                default: [mass_matrix],
                doc: "The joint-space mass matrix M(q), symmetric positive definite: the joint \
                      torques of a unit acceleration of each joint at rest, without gravity",
            }
            {
                name: bias_torques,
                with_payload: [bias_torques_with_payload],
                inputs: [q, qd],
                output: [JointVector bias],
                kind: JointSpace,
                variants: [],
                default: [bias_torques],
                doc: "Coriolis, centrifugal and gravity torques: `joint_torques(q, qd, 0)`",
            }
            {
                name: coriolis_torques,
                with_payload: [coriolis_torques_with_payload],
                inputs: [q, qd],
                output: [JointVector c],
                kind: JointSpace,
                variants: [],
                default: [coriolis_torques],
                doc: "Coriolis and centrifugal torques C(q, qd) qd: `bias_torques(q, qd)` without \
                      gravity, what motion costs the drives beyond holding the robot up",
            }
            {
                name: gravity_torques,
                with_payload: [gravity_torques_with_payload],
                inputs: [q],
                output: [JointVector g],
                kind: JointSpace,
                variants: [],
                default: [gravity_torques],
                doc: "The torques that hold the robot still against gravity: \
                      `joint_torques(q, 0, 0)`",
            }
            {
                name: forward_dynamics,
                with_payload: [forward_dynamics_with_payload],
                inputs: [q, qd, tau],
                output: [JointVector qdd],
                kind: JointSpace,
                variants: [],
                default: [forward_dynamics],
                doc: "The joint accelerations that torques `tau` give (no friction): M(q)^-1 \
                      (tau - bias_torques(q, qd)), by a straight-line LDL^T factorisation of M",
            }
            {
                name: drive_forward_dynamics,
                with_payload: [drive_forward_dynamics_with_payload],
                inputs: [q, qd, tau],
                output: [JointVector qdd],
                kind: JointSpace,
                variants: [],
                default: [drive_forward_dynamics],
                doc: "The joint accelerations that drive torques `tau` give, the inverse of \
                      `drive_torques`: (M(q) + diag(armature))^-1 (tau - friction(qd) - \
                      bias_torques(q, qd)), by a straight-line LDL^T factorisation",
            }
            {
                name: capsules,
                with_payload: [],
                inputs: [q],
                output: [Capsules],
                kind: Kinematics,
                variants: [],
                default: [],
                doc: "Each link's capsule (from the robot file) in {S} at joint positions `q`, \
                      `None` for links without one: the robot's surface for contact \
                      localisation",
            }
            {
                name: joint_axes,
                with_payload: [],
                inputs: [q],
                output: [JointAxes],
                kind: Kinematics,
                variants: [],
                default: [],
                doc: "Each joint's axis in {S} at joint positions `q`: a force `F` at a point `p` \
                      of a link that joint i moves gives it the torque \
                      `joint_axes(q)[i].lever(p).dot(F)`",
            }
            {
                name: forward_kinematics,
                with_payload: [],
                inputs: [q],
                output: [Poses],
                kind: Kinematics,
                variants: [],
                default: [],
                doc: "Each link frame in {S} at joint positions `q`: element i is frame {i+1} \
                      of the robot file (rotation, and origin in m), the frame in which link \
                      i+1's centre of mass, inertia and capsule are given",
            }
            {
                name: flange_pose,
                with_payload: [],
                inputs: [q],
                output: [Pose],
                kind: Kinematics,
                variants: [],
                default: [],
                doc: "The flange in {S} at joint positions `q`: the last link frame {N} \
                      composed with the robot file's fixed `tool` pose (the identity without \
                      one; for a URDF, the tip link's frame)",
            }
            {
                name: flange_jacobian,
                with_payload: [],
                inputs: [q],
                output: [Jacobian],
                kind: Kinematics,
                variants: [],
                default: [],
                doc: "The flange's geometric Jacobian at joint positions `q`: rows 0-2 the \
                      linear velocity of the flange's origin, rows 3-5 the angular velocity, \
                      both in {S}, per unit of each joint's velocity (`[row][joint]`), so that \
                      the flange's twist is `J qd`",
            }
            {
                name: flange_jacobian_dot_qd,
                with_payload: [],
                inputs: [q, qd],
                output: [LinearAngular],
                kind: Kinematics,
                variants: [],
                default: [],
                doc: "The acceleration bias `dJ/dt qd` of the flange at joint positions `q` \
                      and velocities `qd`: the classical acceleration of the flange's origin \
                      (m/s^2), then the angular acceleration (rad/s^2), both in {S}, when \
                      `qdd = 0`; the flange accelerates at `J qdd + flange_jacobian_dot_qd`",
            }
        }
    };
}

/// What the trait computes where an implementation leaves a function out: generated types
/// beyond the generator's joint limit, whose joint-space code would grow with the cube of the
/// DOF. Each takes the payload, if any, and the function's inputs.
pub mod defaults {
    use crate::{Payload, RobotDynamics};

    /// Joint torques with or without the payload.
    fn torques<R: RobotDynamics<N> + ?Sized, const N: usize>(
        robot: &R,
        payload: Option<&Payload>,
        q: &[f64; N],
        qd: &[f64; N],
        qdd: &[f64; N],
    ) -> [f64; N] {
        match payload {
            Some(payload) => robot.joint_torques_with_payload(q, qd, qdd, payload),
            None => robot.joint_torques(q, qd, qdd),
        }
    }

    /// Column j of M is `torques(e_j) - gravity`: the robot at rest, joint j accelerating at 1.
    pub fn mass_matrix<R: RobotDynamics<N> + ?Sized, const N: usize>(
        robot: &R,
        payload: Option<&Payload>,
        q: &[f64; N],
    ) -> [[f64; N]; N] {
        let gravity = match payload {
            Some(payload) => robot.gravity_torques_with_payload(q, payload),
            None => robot.gravity_torques(q),
        };
        acceleration_columns(&gravity, |unit| torques(robot, payload, q, &[0.0; N], unit))
    }

    /// The symmetric matrix of the qdd coefficients of torques affine in qdd: column j is
    /// `at_unit(e_j) - at_rest`, the lower triangle taken and mirrored.
    #[allow(clippy::needless_range_loop)]
    fn acceleration_columns<const N: usize>(
        at_rest: &[f64; N],
        at_unit: impl Fn(&[f64; N]) -> [f64; N],
    ) -> [[f64; N]; N] {
        let mut m = [[0.0; N]; N];
        for j in 0..N {
            let mut unit = [0.0; N];
            unit[j] = 1.0;
            let column = at_unit(&unit);
            for i in j..N {
                m[i][j] = column[i] - at_rest[i];
                m[j][i] = m[i][j];
            }
        }
        m
    }

    /// `joint_torques(q, qd, 0)`.
    pub fn bias_torques<R: RobotDynamics<N> + ?Sized, const N: usize>(
        robot: &R,
        payload: Option<&Payload>,
        q: &[f64; N],
        qd: &[f64; N],
    ) -> [f64; N] {
        torques(robot, payload, q, qd, &[0.0; N])
    }

    /// `bias_torques - gravity_torques`.
    pub fn coriolis_torques<R: RobotDynamics<N> + ?Sized, const N: usize>(
        robot: &R,
        payload: Option<&Payload>,
        q: &[f64; N],
        qd: &[f64; N],
    ) -> [f64; N] {
        let bias = torques(robot, payload, q, qd, &[0.0; N]);
        let gravity = torques(robot, payload, q, &[0.0; N], &[0.0; N]);
        core::array::from_fn(|i| bias[i] - gravity[i])
    }

    /// `joint_torques(q, 0, 0)`.
    pub fn gravity_torques<R: RobotDynamics<N> + ?Sized, const N: usize>(
        robot: &R,
        payload: Option<&Payload>,
        q: &[f64; N],
    ) -> [f64; N] {
        torques(robot, payload, q, &[0.0; N], &[0.0; N])
    }

    /// M(q)^-1 (tau - bias), by [`solve_ldl`](crate::ldl::solve_ldl).
    pub fn forward_dynamics<R: RobotDynamics<N> + ?Sized, const N: usize>(
        robot: &R,
        payload: Option<&Payload>,
        q: &[f64; N],
        qd: &[f64; N],
        tau: &[f64; N],
    ) -> [f64; N] {
        let m = match payload {
            Some(payload) => robot.mass_matrix_with_payload(q, payload),
            None => robot.mass_matrix(q),
        };
        let bias = match payload {
            Some(payload) => robot.bias_torques_with_payload(q, qd, payload),
            None => robot.bias_torques(q, qd),
        };
        let rhs: [f64; N] = core::array::from_fn(|i| tau[i] - bias[i]);
        crate::ldl::solve_ldl(&m, &rhs)
    }

    /// Drive torques with or without the payload.
    fn drive<R: RobotDynamics<N> + ?Sized, const N: usize>(
        robot: &R,
        payload: Option<&Payload>,
        q: &[f64; N],
        qd: &[f64; N],
        qdd: &[f64; N],
    ) -> [f64; N] {
        match payload {
            Some(payload) => robot.drive_torques_with_payload(q, qd, qdd, payload),
            None => robot.drive_torques(q, qd, qdd),
        }
    }

    /// `drive_torques` is affine in qdd: its columns at rest less its value at `qdd = 0` are
    /// M + diag(armature), and `drive_torques(q, qd, 0)` is the bias with friction.
    pub fn drive_forward_dynamics<R: RobotDynamics<N> + ?Sized, const N: usize>(
        robot: &R,
        payload: Option<&Payload>,
        q: &[f64; N],
        qd: &[f64; N],
        tau: &[f64; N],
    ) -> [f64; N] {
        let zero = [0.0; N];
        let at_rest = drive(robot, payload, q, &zero, &zero);
        let m = acceleration_columns(&at_rest, |unit| drive(robot, payload, q, &zero, unit));
        let bias = drive(robot, payload, q, qd, &zero);
        let rhs: [f64; N] = core::array::from_fn(|i| tau[i] - bias[i]);
        crate::ldl::solve_ldl(&m, &rhs)
    }
}
