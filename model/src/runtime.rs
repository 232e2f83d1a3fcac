//! A robot model that lives at run time: loaded from a file or identified, evaluated by the
//! f64 recursion, and usable wherever a generated robot type is ([`RobotDynamics`]).

use crate::chain::Chain;
use crate::diagnostics::FileError;
use crate::recordings::{self, Inputs, Options};
use crate::robot::{JointKind, Robot};
use dh_core::inertia::PARAMETERS;
use dh_core::{
    Capsule, JointAxis, Momentum, Payload, PayloadRegressor, Pose, RobotDynamics, Wrench,
};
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
        crate::robot_file::read::parse_robot(file, text)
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
}

impl<const N: usize> TryFrom<Robot> for RuntimeRobot<N> {
    type Error = DofMismatch;
    fn try_from(robot: Robot) -> Result<Self, DofMismatch> {
        RuntimeRobot::new(robot)
    }
}

/// A row's flat outputs (see [`recordings`](crate::recordings)) as the trait's result type.
trait FromOutputs: Sized {
    fn from_outputs(values: &[f64], robot: &Robot) -> Self;
}

impl FromOutputs for Wrench {
    fn from_outputs(v: &[f64], _: &Robot) -> Self {
        Wrench::from_arrays([v[0], v[1], v[2]], [v[3], v[4], v[5]])
    }
}

impl FromOutputs for Momentum {
    fn from_outputs(v: &[f64], _: &Robot) -> Self {
        Momentum::from_arrays([v[0], v[1], v[2]], [v[3], v[4], v[5]])
    }
}

impl<const N: usize> FromOutputs for [f64; N] {
    fn from_outputs(v: &[f64], _: &Robot) -> Self {
        core::array::from_fn(|i| v[i])
    }
}

impl<const N: usize> FromOutputs for (Wrench, [f64; N]) {
    fn from_outputs(v: &[f64], robot: &Robot) -> Self {
        let (wrench, torques) = v.split_at(6);
        (
            Wrench::from_outputs(wrench, robot),
            <[f64; N]>::from_outputs(torques, robot),
        )
    }
}

/// Row by row: the joint-space matrices (N x N) and the Jacobian (6 x N).
impl<const ROWS: usize, const COLUMNS: usize> FromOutputs for [[f64; COLUMNS]; ROWS] {
    fn from_outputs(v: &[f64], _: &Robot) -> Self {
        core::array::from_fn(|i| core::array::from_fn(|j| v[i * COLUMNS + j]))
    }
}

impl FromOutputs for PayloadRegressor {
    fn from_outputs(v: &[f64], _: &Robot) -> Self {
        PayloadRegressor::from_fn(|r, k| v[r * PARAMETERS + k])
    }
}

impl<const N: usize> FromOutputs for [Option<Capsule>; N] {
    fn from_outputs(v: &[f64], robot: &Robot) -> Self {
        let mut next = v.chunks_exact(6);
        core::array::from_fn(|i| {
            let radius = robot.joints[i].link.capsule.as_ref()?.radius;
            let p = next.next()?;
            Some(Capsule::new([p[0], p[1], p[2]], [p[3], p[4], p[5]], radius))
        })
    }
}

impl<const N: usize> FromOutputs for [JointAxis; N] {
    fn from_outputs(v: &[f64], robot: &Robot) -> Self {
        core::array::from_fn(|i| {
            let v = &v[6 * i..6 * i + 6];
            let revolute = robot.joints[i].kind == JointKind::Revolute;
            JointAxis::new([v[0], v[1], v[2]], [v[3], v[4], v[5]], revolute)
        })
    }
}

impl FromOutputs for Pose {
    fn from_outputs(v: &[f64], _: &Robot) -> Self {
        // [R | o] row by row.
        Pose::from_arrays(
            [[v[0], v[1], v[2]], [v[4], v[5], v[6]], [v[8], v[9], v[10]]],
            [v[3], v[7], v[11]],
        )
    }
}

impl<const N: usize> FromOutputs for [Pose; N] {
    fn from_outputs(v: &[f64], robot: &Robot) -> Self {
        core::array::from_fn(|i| Pose::from_outputs(&v[12 * i..12 * i + 12], robot))
    }
}

/// `RobotDynamics` for the runtime model, a method per row of the API table: each row's
/// recording over `f64`, with the default options (composite bodies, the payload not
/// regrouped).
macro_rules! runtime_robot_dynamics {
    ($({
        name: $name:ident,
        with_payload: $with_payload:tt,
        inputs: $inputs:tt,
        output: $output:tt,
        kind: $kind:ident,
        variants: $variants:tt,
        default: $default:tt,
        doc: $doc:literal,
    })*) => {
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

            $(
                runtime_robot_dynamics!(@method $name $inputs $output);
                runtime_robot_dynamics!(@payload $with_payload $name $inputs $output);
            )*
        }
    };
    (@method $name:ident [$($input:ident),*] $output:tt) => {
        fn $name(&self, $($input: &[f64; N]),*) -> dh_core::__api_output_type!($output, N) {
            let zeros = [0.0; N];
            let mut inputs = Inputs::zeros(&zeros);
            $(inputs.$input = $input;)*
            let outputs = recordings::$name(&self.robot, &self.chain, &inputs, &Options::default());
            FromOutputs::from_outputs(&outputs, &self.robot)
        }
    };
    (@payload [] $($rest:tt)*) => {};
    (@payload [$with_payload:ident] $name:ident [$($input:ident),*] $output:tt) => {
        fn $with_payload(
            &self,
            $($input: &[f64; N],)*
            payload: &Payload,
        ) -> dh_core::__api_output_type!($output, N) {
            let zeros = [0.0; N];
            let mut inputs = Inputs::zeros(&zeros);
            $(inputs.$input = $input;)*
            inputs.payload = Some(payload.parameters());
            let outputs = recordings::$name(&self.robot, &self.chain, &inputs, &Options::default());
            FromOutputs::from_outputs(&outputs, &self.robot)
        }
    };
}

dh_core::robot_api!(runtime_robot_dynamics);
