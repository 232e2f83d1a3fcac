//! The generated API's table (`dh_core::api`, the one source of every generated function, of
//! `RobotDynamics` and of the runtime model), read into data: what each row is, its recording
//! (`dh_model::recordings`, over the symbolic scalar), and [`Function`], one row with or
//! without its payload.

use crate::symbolic::Expr;
use dh_model::recordings::{self, Inputs, Options};
use dh_model::{Chain, Robot};

/// A row's result, as the trait types it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Output {
    /// Force then moment in {S}.
    Wrench,
    /// Linear then angular momentum (about the origin of {S}) in {S}.
    Momentum,
    /// One value per joint, named `<label><joint>` in generated code.
    JointVector(&'static str),
    /// The wrench, then one torque per joint.
    WrenchAndTorques,
    /// N x N, row by row, named `<label><row>_<column>`.
    JointMatrix(&'static str),
    /// 6 x 10, row by row.
    PayloadRegressor,
    /// Each link's capsule or `None`: six values for each link that has one.
    Capsules,
    /// Each joint's axis: six values per joint.
    JointAxes,
    /// Each link frame's pose: twelve values per joint (the rotation row by row, the origin).
    Poses,
    /// One pose: twelve values.
    Pose,
    /// 6 x N, row by row: linear, then angular rows.
    Jacobian,
    /// Six values: a linear vector, then an angular one.
    LinearAngular,
}

/// How a row is computed, and so how it is generated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// One pass of the Newton-Euler recursion.
    NewtonEuler,
    /// Joint-space dynamics: straight-line up to [`JOINT_SPACE_MAX_DOF`] joints, the trait's
    /// defaults beyond.
    ///
    /// [`JOINT_SPACE_MAX_DOF`]: crate::record::JOINT_SPACE_MAX_DOF
    JointSpace,
    /// A regressor, linear in parameters.
    Regressor,
    /// Forward kinematics: one plain function, not compiled in copies (it is not on a hot
    /// path of its own).
    Kinematics,
}

/// A row's recording: its outputs, flat, for symbolic inputs.
pub type Recording = fn(&Robot, &Chain, &Inputs<Expr>, &Options) -> Vec<Expr>;

/// One row of the table.
#[derive(Debug)]
pub struct Row {
    pub name: &'static str,
    /// The payload variant's name, where the row has one.
    pub with_payload: Option<&'static str>,
    /// Joint vectors among `q`, `qd`, `qdd`, `tau`, in order.
    pub inputs: &'static [&'static str],
    pub output: Output,
    pub kind: Kind,
    /// Whether `f32` and `batch` variants exist.
    pub variants: bool,
    /// Whether the trait has a default for it (so a robot may leave it out).
    pub has_default: bool,
    pub doc: &'static str,
    pub record: Recording,
}

macro_rules! api_rows {
    ($({
        name: $name:ident,
        with_payload: [$($with_payload:ident)?],
        inputs: [$($input:ident),*],
        output: [$output:ident $($label:ident)?],
        kind: $kind:ident,
        variants: [$($variant:ident),*],
        default: [$($default:ident)?],
        doc: $doc:literal,
    })*) => {
        /// Every row, in the table's order.
        pub static ROWS: &[Row] = &[$(Row {
            name: stringify!($name),
            with_payload: api_rows!(@name $($with_payload)?),
            inputs: &[$(stringify!($input)),*],
            output: api_rows!(@output $output $($label)?),
            kind: Kind::$kind,
            variants: api_rows!(@any $($variant)*),
            has_default: api_rows!(@name $($default)?).is_some(),
            doc: $doc,
            record: recordings::$name::<Expr>,
        }),*];
    };
    (@any) => { false };
    (@any $($x:ident)+) => { true };
    (@name) => { Option::<&str>::None };
    (@name $name:ident) => { Some(stringify!($name)) };
    (@output $output:ident) => { Output::$output };
    (@output $output:ident $label:ident) => { Output::$output(stringify!($label)) };
}

dh_core::robot_api!(api_rows);

/// A generated function: a row, or its payload variant.
#[derive(Clone, Copy, Debug)]
pub struct Function {
    pub row: &'static Row,
    /// The payload's ten parameters are inputs (the row's `with_payload`).
    pub payload: bool,
}

impl PartialEq for Function {
    fn eq(&self, other: &Function) -> bool {
        self.name() == other.name()
    }
}

impl Eq for Function {}

impl Function {
    /// Every function: each row, then its payload variant.
    pub fn all() -> impl Iterator<Item = Function> {
        ROWS.iter().flat_map(|row| {
            let plain = Function {
                row,
                payload: false,
            };
            let with = row.with_payload.map(|_| Function { row, payload: true });
            std::iter::once(plain).chain(with)
        })
    }

    /// The function of this name.
    pub fn named(name: &str) -> Option<Function> {
        Function::all().find(|f| f.name() == name)
    }

    pub fn name(self) -> &'static str {
        match self.payload {
            true => self.row.with_payload.unwrap_or(self.row.name),
            false => self.row.name,
        }
    }

    /// Whether the payload's ten parameters are inputs.
    pub fn with_payload(self) -> bool {
        self.payload
    }

    /// The same function without the payload.
    pub fn without_payload(self) -> Function {
        Function {
            payload: false,
            ..self
        }
    }

    /// Whether this is one of the joint-space functions, left to the trait beyond the joint
    /// limit.
    pub fn joint_space(self) -> bool {
        self.row.kind == Kind::JointSpace
    }

    /// Whether joint vector `input` (`q`, `qd`, `qdd`, `tau`) is an argument.
    pub fn reads(self, input: &str) -> bool {
        self.row.inputs.contains(&input)
    }
}
