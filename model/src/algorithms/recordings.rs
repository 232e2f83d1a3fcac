//! One function per row of the generated API's table (`dh_core::api`), written over any
//! [`Scalar`]: with the generator's symbolic scalar it records the straight-line code that
//! `dh_robot!` emits, with `f64` it is what [`RuntimeRobot`](crate::RuntimeRobot) evaluates.
//! Each is named after its row and returns the row's outputs flat, in the order of its shape:
//! a wrench as force then moment, matrices row by row, capsules and axes joint by joint (six
//! values each, capsules only for links that have one), poses as the top three rows of their
//! homogeneous matrix `[R | o]`, row by row (twelve values each).

use crate::chain::Chain;
use crate::joint_space::{self, Carried, MassMatrixMethod};
use crate::kinematics::{
    capsule_points, flange_acceleration_bias, flange_in_sensor_frame, flange_jacobian_rows,
    joint_axis_values, link_frames_in_sensor_frame, Frame,
};
use crate::newton_euler::Dynamics;
use crate::robot::Robot;
use crate::scalar::Scalar;
use dh_core::inertia::PARAMETERS;
use std::cell::Cell;

/// A row's inputs: joint vectors (zeros where the row has no such input) and the payload's ten
/// parameters about {N} for a row's payload variant. Borrowed, so that the runtime model
/// evaluates a row without allocating its inputs.
#[derive(Clone, Debug)]
pub struct Inputs<'a, S> {
    pub q: &'a [S],
    pub qd: &'a [S],
    pub qdd: &'a [S],
    pub tau: &'a [S],
    pub payload: Option<[S; PARAMETERS]>,
}

impl<'a, S: Scalar> Inputs<'a, S> {
    /// Every joint vector `zeros` (which must be zero), no payload.
    pub fn zeros(zeros: &'a [S]) -> Self {
        Inputs {
            q: zeros,
            qd: zeros,
            qdd: zeros,
            tau: zeros,
            payload: None,
        }
    }
}

/// Choices that change a recording's cost but not its values (to rounding): the generator
/// records each and keeps the cheapest; the runtime model takes the defaults.
#[derive(Debug, Default)]
pub struct Options {
    /// How many joints down from the flange a payload is regrouped.
    pub payload_depth: usize,
    /// How M(q) is computed.
    pub mass_matrix: MassMatrixMethod,
    /// Whether the recording read `mass_matrix`, so that trying the other methods can matter.
    read_mass_matrix: Cell<bool>,
}

impl Options {
    pub fn new(payload_depth: usize, mass_matrix: MassMatrixMethod) -> Self {
        Options {
            payload_depth,
            mass_matrix,
            read_mass_matrix: Cell::new(false),
        }
    }

    /// Whether a recording with these options read the mass-matrix method.
    pub fn read_mass_matrix(&self) -> bool {
        self.read_mass_matrix.get()
    }

    fn method(&self) -> MassMatrixMethod {
        self.read_mass_matrix.set(true);
        self.mass_matrix
    }
}

/// The payload, if any, with the depth it is regrouped to.
fn carried<'a, S>(inputs: &'a Inputs<S>, options: &Options) -> Option<Carried<'a, S>> {
    (inputs.payload.as_ref()).map(|parameters| Carried {
        parameters,
        depth: options.payload_depth,
    })
}

fn recursion<S: Scalar>(chain: &Chain, inputs: &Inputs<S>, options: &Options) -> Dynamics<S> {
    let payload = carried(inputs, options);
    joint_space::dynamics(chain, inputs.q, inputs.qd, inputs.qdd, payload)
}

fn wrench<S: Scalar>(d: &Dynamics<S>) -> Vec<S> {
    d.force.iter().chain(d.moment.iter()).cloned().collect()
}

pub fn base_wrench<S: Scalar>(
    _robot: &Robot,
    chain: &Chain,
    inputs: &Inputs<S>,
    options: &Options,
) -> Vec<S> {
    wrench(&recursion(chain, inputs, options))
}

/// `base_wrench` at rest: `qd` and `qdd` are zero.
pub fn gravity_wrench<S: Scalar>(
    robot: &Robot,
    chain: &Chain,
    inputs: &Inputs<S>,
    options: &Options,
) -> Vec<S> {
    base_wrench(robot, chain, inputs, options)
}

/// Linear momentum, then angular momentum about the origin of {S}, in {S}. Without gravity the
/// base wrench is minus the momentum's rate of change, `-A(q) qdd - dA/dt qd` for the momentum
/// `A(q) qd`; from rest (`qd = 0`) that is `-A(q) qdd`. So the momentum at `qd` is minus the
/// weightless base wrench of the acceleration `qd` from rest: the recursion's forward pass then
/// carries the links' velocities where it carries accelerations, and its backward pass sums
/// their momenta to {S}, the same operations as a pass written for velocities (every product
/// with the zero angular velocity folds away). The fixed base and the payload's share regrouped
/// onto it do not move, and without gravity they add nothing.
pub fn base_momentum<S: Scalar>(
    _robot: &Robot,
    chain: &Chain,
    inputs: &Inputs<S>,
    options: &Options,
) -> Vec<S> {
    let weightless = Chain {
        gravity: nalgebra::Vector3::zeros(),
        ..chain.clone()
    };
    let at_rest = vec![S::zero(); chain.dof()];
    let payload = carried(inputs, options);
    let d = joint_space::dynamics(&weightless, inputs.q, &at_rest, inputs.qd, payload);
    wrench(&d).into_iter().map(|v| -v).collect()
}

pub fn joint_torques<S: Scalar>(
    _robot: &Robot,
    chain: &Chain,
    inputs: &Inputs<S>,
    options: &Options,
) -> Vec<S> {
    recursion(chain, inputs, options).joint_torques
}

/// `joint_torques` plus each joint's drive (armature and friction).
pub fn drive_torques<S: Scalar>(
    robot: &Robot,
    chain: &Chain,
    inputs: &Inputs<S>,
    options: &Options,
) -> Vec<S> {
    let mut tau = recursion(chain, inputs, options).joint_torques;
    for (i, joint) in robot.joints.iter().enumerate() {
        tau[i] += crate::drive::drive_torque(&joint.drive, &inputs.qd[i], &inputs.qdd[i]);
    }
    tau
}

pub fn base_wrench_and_joint_torques<S: Scalar>(
    _robot: &Robot,
    chain: &Chain,
    inputs: &Inputs<S>,
    options: &Options,
) -> Vec<S> {
    let d = recursion(chain, inputs, options);
    let mut outputs = wrench(&d);
    outputs.extend(d.joint_torques);
    outputs
}

/// Six rows of ten, row by row.
pub fn payload_regressor<S: Scalar>(
    _robot: &Robot,
    chain: &Chain,
    inputs: &Inputs<S>,
    _options: &Options,
) -> Vec<S> {
    let rows = crate::newton_euler::payload_regressor(chain, inputs.q, inputs.qd, inputs.qdd);
    rows.into_iter().flatten().collect()
}

/// Row by row.
pub fn mass_matrix<S: Scalar>(
    _robot: &Robot,
    chain: &Chain,
    inputs: &Inputs<S>,
    options: &Options,
) -> Vec<S> {
    let payload = carried(inputs, options);
    joint_space::mass_matrix_by(options.method(), chain, inputs.q, payload).concat()
}

pub fn bias_torques<S: Scalar>(
    _robot: &Robot,
    chain: &Chain,
    inputs: &Inputs<S>,
    options: &Options,
) -> Vec<S> {
    joint_space::bias_torques(chain, inputs.q, inputs.qd, carried(inputs, options))
}

/// The bias torques of the same robot without gravity.
pub fn coriolis_torques<S: Scalar>(
    _robot: &Robot,
    chain: &Chain,
    inputs: &Inputs<S>,
    options: &Options,
) -> Vec<S> {
    let weightless = Chain {
        gravity: nalgebra::Vector3::zeros(),
        ..chain.clone()
    };
    let payload = carried(inputs, options);
    joint_space::bias_torques(&weightless, inputs.q, inputs.qd, payload)
}

pub fn gravity_torques<S: Scalar>(
    _robot: &Robot,
    chain: &Chain,
    inputs: &Inputs<S>,
    options: &Options,
) -> Vec<S> {
    joint_space::gravity_torques(chain, inputs.q, carried(inputs, options))
}

pub fn forward_dynamics<S: Scalar>(
    _robot: &Robot,
    chain: &Chain,
    inputs: &Inputs<S>,
    options: &Options,
) -> Vec<S> {
    let Inputs { q, qd, tau, .. } = inputs;
    let payload = carried(inputs, options);
    joint_space::forward_dynamics_by(options.method(), chain, q, qd, tau, payload)
}

/// The inverse of `drive_torques`.
pub fn drive_forward_dynamics<S: Scalar>(
    robot: &Robot,
    chain: &Chain,
    inputs: &Inputs<S>,
    options: &Options,
) -> Vec<S> {
    let Inputs { q, qd, tau, .. } = inputs;
    let payload = carried(inputs, options);
    let drives: Vec<crate::robot::Drive> = robot.joints.iter().map(|j| j.drive).collect();
    joint_space::forward_dynamics_with_drives_by(
        options.method(),
        chain,
        Some(&drives),
        q,
        qd,
        tau,
        payload,
    )
}

/// Each capsule's end points, [from x, y, z, to x, y, z], for the links that have one.
pub fn capsules<S: Scalar>(
    robot: &Robot,
    _chain: &Chain,
    inputs: &Inputs<S>,
    _options: &Options,
) -> Vec<S> {
    (capsule_points(robot, inputs.q).into_iter())
        .flatten()
        .flatten()
        .collect()
}

/// Each joint's axis: [point x, y, z, direction x, y, z].
pub fn joint_axes<S: Scalar>(
    robot: &Robot,
    _chain: &Chain,
    inputs: &Inputs<S>,
    _options: &Options,
) -> Vec<S> {
    (joint_axis_values(robot, inputs.q).into_iter())
        .flatten()
        .collect()
}

/// A pose's twelve values: the top three rows of its homogeneous matrix `[R | o]`, row by row
/// (each row of the rotation, then that coordinate of the origin).
fn pose_values<S: Scalar>((rotation, origin): &Frame<S>) -> impl Iterator<Item = S> + '_ {
    (0..3).flat_map(move |r| {
        let row = (0..3).map(move |k| rotation[(r, k)].clone());
        row.chain(std::iter::once(origin[r].clone()))
    })
}

/// Each link frame {i} in {S}, twelve values each.
pub fn forward_kinematics<S: Scalar>(
    robot: &Robot,
    _chain: &Chain,
    inputs: &Inputs<S>,
    _options: &Options,
) -> Vec<S> {
    let frames = link_frames_in_sensor_frame(robot, inputs.q);
    frames.iter().flat_map(pose_values).collect()
}

/// The flange in {S}: twelve values.
pub fn flange_pose<S: Scalar>(
    robot: &Robot,
    _chain: &Chain,
    inputs: &Inputs<S>,
    _options: &Options,
) -> Vec<S> {
    pose_values(&flange_in_sensor_frame(robot, inputs.q)).collect()
}

/// Six rows of one entry per joint, row by row.
pub fn flange_jacobian<S: Scalar>(
    robot: &Robot,
    _chain: &Chain,
    inputs: &Inputs<S>,
    _options: &Options,
) -> Vec<S> {
    flange_jacobian_rows(robot, inputs.q).concat()
}

/// Linear, then angular acceleration of the flange at `qdd = 0`.
pub fn flange_jacobian_dot_qd<S: Scalar>(
    robot: &Robot,
    chain: &Chain,
    inputs: &Inputs<S>,
    _options: &Options,
) -> Vec<S> {
    let bias = flange_acceleration_bias(robot, chain, inputs.q, inputs.qd);
    bias.iter().flat_map(|v| v.iter().cloned()).collect()
}
