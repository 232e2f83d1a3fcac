//! A robot model that lives at run time: loaded from a file or identified, evaluated by the
//! f64 recursion, and usable wherever a generated robot type is ([`RobotDynamics`]).

use crate::chain::Chain;
use crate::diagnostics::FileError;
use crate::joint_space;
use crate::kinematics::{capsule_points, joint_axis_values};
use crate::model::{JointKind, Robot};
use crate::newton_euler::{payload_regressor, reference, reference_with_payload, Dynamics};
use dh_core::{Capsule, JointAxis, Payload, PayloadRegressor, RobotDynamics, Wrench};
use std::fmt;
use std::path::Path;
use std::str::FromStr;

impl Robot {
    /// Reads and validates a robot file at run time, with the errors `dh_robot!` gives at
    /// compile time (`file:line:col: key.path: what is wrong`).
    /// A `.urdf` path is converted (`docs/urdf.md`), as is a robot file that refers to one.
    pub fn from_path(path: impl AsRef<Path>) -> Result<Robot, FileError> {
        let path = path.as_ref();
        let shown = path.to_string_lossy();
        crate::load_robot(&shown, path, &Default::default()).map(|loaded| loaded.robot)
    }

    /// Validates the text of a robot file; `file` names it in messages.
    pub fn parse(file: &str, text: &str) -> Result<Robot, FileError> {
        crate::description::parse_robot(file, text)
    }

    /// Validates the text of a robot file; messages name it `<string>`. (Also `str::parse`,
    /// through `FromStr`.)
    #[allow(clippy::should_implement_trait)]
    pub fn from_str(text: &str) -> Result<Robot, FileError> {
        Robot::parse("<string>", text)
    }
}

impl FromStr for Robot {
    type Err = FileError;
    fn from_str(text: &str) -> Result<Robot, FileError> {
        Robot::from_str(text)
    }
}

/// A robot's DOF is not the one asked for.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DofMismatch {
    pub robot: String,
    pub dof: usize,
    pub expected: usize,
}

impl fmt::Display for DofMismatch {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "robot `{}` has {} joints, not {}",
            self.robot, self.dof, self.expected
        )
    }
}

impl std::error::Error for DofMismatch {}

/// A [`Robot`] with `N` joints, evaluated by the f64 recursion: what a generated type computes,
/// for a model known only at run time (an identified robot, a file chosen by the user).
///
/// Each call allocates a little (the recursion's per-link state); generated code does not.
#[derive(Clone, Debug, PartialEq)]
pub struct RuntimeRobot<const N: usize> {
    robot: Robot,
    chain: Chain,
}

impl<const N: usize> RuntimeRobot<N> {
    pub fn new(robot: Robot) -> Result<Self, DofMismatch> {
        if robot.dof() != N {
            return Err(DofMismatch {
                robot: robot.name.clone(),
                dof: robot.dof(),
                expected: N,
            });
        }
        let chain = Chain::new(&robot);
        Ok(RuntimeRobot { robot, chain })
    }

    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    fn evaluate(&self, q: &[f64; N], qd: &[f64; N], qdd: &[f64; N]) -> Dynamics<f64> {
        reference(&self.chain, q, qd, qdd)
    }

    fn evaluate_with(
        &self,
        q: &[f64; N],
        qd: &[f64; N],
        qdd: &[f64; N],
        payload: &Payload,
    ) -> Dynamics<f64> {
        reference_with_payload(&self.chain, q, qd, qdd, &payload.parameters())
    }
}

impl<const N: usize> TryFrom<Robot> for RuntimeRobot<N> {
    type Error = DofMismatch;
    fn try_from(robot: Robot) -> Result<Self, DofMismatch> {
        RuntimeRobot::new(robot)
    }
}

fn wrench_of(d: &Dynamics<f64>) -> Wrench {
    Wrench::new(d.force, d.moment)
}

impl<const N: usize> RobotDynamics<N> for RuntimeRobot<N> {
    fn name(&self) -> &str {
        &self.robot.name
    }

    fn joint_names(&self) -> [&str; N] {
        core::array::from_fn(|i| self.robot.joints[i].name.as_str())
    }

    fn total_mass(&self) -> f64 {
        self.robot.total_mass()
    }

    fn base_wrench(&self, q: &[f64; N], qd: &[f64; N], qdd: &[f64; N]) -> Wrench {
        wrench_of(&self.evaluate(q, qd, qdd))
    }

    fn gravity_wrench(&self, q: &[f64; N]) -> Wrench {
        wrench_of(&self.evaluate(q, &[0.0; N], &[0.0; N]))
    }

    fn joint_torques(&self, q: &[f64; N], qd: &[f64; N], qdd: &[f64; N]) -> [f64; N] {
        let d = self.evaluate(q, qd, qdd);
        core::array::from_fn(|i| d.joint_torques[i])
    }

    fn base_wrench_and_joint_torques(
        &self,
        q: &[f64; N],
        qd: &[f64; N],
        qdd: &[f64; N],
    ) -> (Wrench, [f64; N]) {
        let d = self.evaluate(q, qd, qdd);
        (wrench_of(&d), core::array::from_fn(|i| d.joint_torques[i]))
    }

    fn capsules(&self, q: &[f64; N]) -> [Option<Capsule>; N] {
        let points = capsule_points::<f64>(&self.robot, q);
        core::array::from_fn(|i| {
            let radius = self.robot.joints[i].link.capsule.as_ref()?.radius;
            let p = points[i]?;
            Some(Capsule::new([p[0], p[1], p[2]], [p[3], p[4], p[5]], radius))
        })
    }

    fn joint_axes(&self, q: &[f64; N]) -> [JointAxis; N] {
        let values = joint_axis_values::<f64>(&self.robot, q);
        core::array::from_fn(|i| {
            let v = values[i];
            let revolute = self.robot.joints[i].kind == JointKind::Revolute;
            JointAxis::new([v[0], v[1], v[2]], [v[3], v[4], v[5]], revolute)
        })
    }

    fn base_wrench_with_payload(
        &self,
        q: &[f64; N],
        qd: &[f64; N],
        qdd: &[f64; N],
        payload: &Payload,
    ) -> Wrench {
        wrench_of(&self.evaluate_with(q, qd, qdd, payload))
    }

    fn gravity_wrench_with_payload(&self, q: &[f64; N], payload: &Payload) -> Wrench {
        wrench_of(&self.evaluate_with(q, &[0.0; N], &[0.0; N], payload))
    }

    fn joint_torques_with_payload(
        &self,
        q: &[f64; N],
        qd: &[f64; N],
        qdd: &[f64; N],
        payload: &Payload,
    ) -> [f64; N] {
        let d = self.evaluate_with(q, qd, qdd, payload);
        core::array::from_fn(|i| d.joint_torques[i])
    }

    fn base_wrench_and_joint_torques_with_payload(
        &self,
        q: &[f64; N],
        qd: &[f64; N],
        qdd: &[f64; N],
        payload: &Payload,
    ) -> (Wrench, [f64; N]) {
        let d = self.evaluate_with(q, qd, qdd, payload);
        (wrench_of(&d), core::array::from_fn(|i| d.joint_torques[i]))
    }

    fn payload_regressor(&self, q: &[f64; N], qd: &[f64; N], qdd: &[f64; N]) -> PayloadRegressor {
        let rows = payload_regressor(&self.chain, q, qd, qdd);
        PayloadRegressor::from_fn(|r, k| rows[r][k])
    }

    // Composite bodies instead of the trait's N + 1 passes of the recursion.
    fn mass_matrix(&self, q: &[f64; N]) -> [[f64; N]; N] {
        as_array(joint_space::mass_matrix(&self.chain, q, None))
    }

    fn mass_matrix_with_payload(&self, q: &[f64; N], payload: &Payload) -> [[f64; N]; N] {
        let parameters = payload.parameters();
        as_array(joint_space::mass_matrix(
            &self.chain,
            q,
            Some((&parameters, 0)),
        ))
    }
}

fn as_array<const N: usize>(m: Vec<Vec<f64>>) -> [[f64; N]; N] {
    core::array::from_fn(|i| core::array::from_fn(|j| m[i][j]))
}
