//! Recording: the symbolic recursion run once per generated function, into one simplified,
//! hash-consed graph with its outputs; operation counts read off that graph.

use crate::api::{Function, Output};
use crate::symbolic::{Expr, Graph, Id, Input, Op};
use dh_core::inertia::PARAMETERS;
use dh_model::joint_space::MassMatrixMethod;
use dh_model::recordings::{Inputs, Options};
use dh_model::{Chain, Robot};
use std::cell::RefCell;
use std::collections::HashSet;
use std::fmt;
use std::rc::Rc;

/// Operations one call of a generated function performs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct OpCount {
    pub multiplications: usize,
    /// Additions and subtractions.
    pub additions: usize,
    pub negations: usize,
    pub divisions: usize,
    /// Calls of `sin_cos` (or of a lone `sin` or `cos`).
    pub sin_cos: usize,
    /// Calls of `tanh` (the drives' Coulomb friction).
    pub tanh: usize,
}

/// `count` and the noun, plural unless the count is one ("1 negation", "2 negations").
fn counted(count: usize, noun: &str) -> String {
    match count {
        1 => format!("1 {noun}"),
        _ => format!("{count} {noun}s"),
    }
}

impl fmt::Display for OpCount {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}, {}, {}, ",
            counted(self.multiplications, "multiplication"),
            counted(self.additions, "addition"),
            counted(self.negations, "negation")
        )?;
        if self.divisions > 0 {
            write!(f, "{}, ", counted(self.divisions, "division"))?;
        }
        write!(f, "{} sin/cos", self.sin_cos)?;
        if self.tanh > 0 {
            write!(f, ", {} tanh", self.tanh)?;
        }
        Ok(())
    }
}

/// The recorded, simplified expression graph of one function and its outputs in order
/// (force xyz, moment xyz, then joint torques, as the function wants them).
pub struct Recorded {
    pub graph: Rc<RefCell<Graph>>,
    pub outputs: Vec<Id>,
    /// What each output is (`force_x`, `tau3`, ...): unnamed shared parts take their name.
    pub output_names: Vec<String>,
}

impl Recorded {
    /// Evaluates the graph numerically, exactly as the emitted code computes (no payload).
    pub fn evaluate(&self, q: &[f64], qd: &[f64], qdd: &[f64]) -> Vec<f64> {
        self.evaluate_with_payload(q, qd, qdd, &[0.0; PARAMETERS])
    }

    /// Evaluates the graph with a payload's ten parameters.
    pub fn evaluate_with_payload(
        &self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        payload: &[f64; PARAMETERS],
    ) -> Vec<f64> {
        self.evaluate_at(|input| match input {
            Input::Q(i) => q[i],
            Input::Qd(i) => qd[i],
            Input::Qdd(i) => qdd[i],
            Input::Payload(k) => payload[k],
            Input::Tau(_) => f64::NAN,
        })
    }

    /// Evaluates the graph with any inputs.
    pub fn evaluate_at(&self, input: impl Fn(Input) -> f64) -> Vec<f64> {
        self.graph.borrow().evaluate(&self.outputs, input)
    }

    pub fn count(&self) -> OpCount {
        let graph = self.graph.borrow();
        let needed = graph.reachable(&self.outputs);
        let mut count = OpCount::default();
        let mut trig_arguments = HashSet::new();
        for id in (0..graph.len()).filter(|&i| needed[i]) {
            match graph.op(id as Id) {
                Op::Mul(..) => count.multiplications += 1,
                Op::Add(..) | Op::Sub(..) => count.additions += 1,
                Op::Neg(..) => count.negations += 1,
                Op::Div(..) => count.divisions += 1,
                Op::Sin(x) | Op::Cos(x) => {
                    trig_arguments.insert(x);
                }
                Op::Tanh(_) => count.tanh += 1,
                Op::Const(_) | Op::Param(_) | Op::NegParam(_) | Op::Input(_) => {}
            }
        }
        count.sin_cos = trig_arguments.len();
        count
    }
}

/// How many joints down from the flange a payload may be regrouped, at most: each depth is
/// recorded and the cheapest kept.
pub const PAYLOAD_DEPTHS: usize = 8;

/// Records one function symbolically, keeping the cheapest recording (fewest
/// multiplications, then additions) of the equivalent ones: for a payload function every
/// regroup depth up to [`PAYLOAD_DEPTHS`], for a recording that reads M(q) every
/// [`MassMatrixMethod`].
pub fn record(robot: &Robot, chain: &Chain, function: Function) -> Recorded {
    let depths = match function.with_payload() {
        true => 0..=PAYLOAD_DEPTHS.min(chain.dof()),
        false => 0..=0,
    };
    let mut best: Option<(Recorded, OpCount)> = None;
    let mut consider = |candidate: Recorded| {
        let count = candidate.count();
        let cheaper = best.as_ref().is_none_or(|(_, b)| {
            (count.multiplications, count.additions) < (b.multiplications, b.additions)
        });
        if cheaper {
            best = Some((candidate, count));
        }
    };
    for depth in depths {
        let [first, others @ ..] = MassMatrixMethod::ALL;
        let options = Options::new(depth, first);
        consider(record_with(robot, chain, function, &options));
        // The other methods only where the recording read the method.
        if options.read_mass_matrix() {
            for method in others {
                consider(record_with(
                    robot,
                    chain,
                    function,
                    &Options::new(depth, method),
                ));
            }
        }
    }
    best.expect("at least one recording").0
}

/// One recording of `function` with `options`: its row's recording over symbolic inputs
/// (zeros for the joint vectors the row does not read), the outputs named after the row's
/// shape.
pub fn record_with(
    robot: &Robot,
    chain: &Chain,
    function: Function,
    options: &Options,
) -> Recorded {
    let graph = Graph::new();
    let n = chain.dof();
    let joint_vector = |name: &str, make: fn(usize) -> Input| -> Vec<Expr> {
        match function.reads(name) {
            true => (0..n).map(|i| Expr::input(&graph, make(i))).collect(),
            false => vec![Expr::Const(0.0); n],
        }
    };
    let (q, qd, qdd, tau) = (
        joint_vector("q", Input::Q),
        joint_vector("qd", Input::Qd),
        joint_vector("qdd", Input::Qdd),
        joint_vector("tau", Input::Tau),
    );
    let inputs = Inputs {
        q: &q,
        qd: &qd,
        qdd: &qdd,
        tau: &tau,
        payload: (function.with_payload())
            .then(|| std::array::from_fn(|k| Expr::input(&graph, Input::Payload(k)))),
    };
    let values = (function.row.record)(robot, chain, &inputs, options);
    Recorded {
        outputs: values.iter().map(|value| value.id_in(&graph)).collect(),
        output_names: output_names(function.row.output, robot),
        graph,
    }
}

/// What each output of a row's shape is called in generated code (`force_x`, `tau3`, `m2_1`):
/// unnamed shared parts take their name.
fn output_names(output: Output, robot: &Robot) -> Vec<String> {
    let n = robot.dof();
    let xyz = |label: &str, i: usize| ["x", "y", "z"].map(|axis| format!("{label}{i}_{axis}"));
    let wrench = || {
        ["force", "moment"]
            .into_iter()
            .flat_map(|part| ["x", "y", "z"].map(|axis| format!("{part}_{axis}")))
    };
    // `[R | o]` row by row: `rotation<i>_<row><column>` and `origin<i>_<axis>`.
    let pose = |i: &str| {
        let i = i.to_owned();
        (0..3).flat_map(move |r| {
            let row = (1..=3).map({
                let i = i.clone();
                move |k| format!("rotation{i}_{}{k}", r + 1)
            });
            row.chain(std::iter::once(format!("origin{i}_{}", ["x", "y", "z"][r])))
        })
    };
    match output {
        Output::Wrench => wrench().collect(),
        Output::Momentum => ["linear", "angular"]
            .into_iter()
            .flat_map(|part| ["x", "y", "z"].map(|axis| format!("{part}_{axis}")))
            .collect(),
        Output::JointVector(label) => (1..=n).map(|i| format!("{label}{i}")).collect(),
        Output::WrenchAndTorques => wrench().chain((1..=n).map(|i| format!("tau{i}"))).collect(),
        Output::JointMatrix(label) => (0..n * n)
            .map(|k| format!("{label}{}_{}", k / n + 1, k % n + 1))
            .collect(),
        Output::PayloadRegressor => (0..6 * PARAMETERS)
            .map(|k| format!("y{}_{}", k / PARAMETERS + 1, k % PARAMETERS + 1))
            .collect(),
        Output::Capsules => (robot.joints.iter().enumerate())
            .filter(|(_, joint)| joint.link.capsule.is_some())
            .flat_map(|(i, _)| xyz("from", i + 1).into_iter().chain(xyz("to", i + 1)))
            .collect(),
        Output::JointAxes => (1..=n)
            .flat_map(|i| xyz("point", i).into_iter().chain(xyz("direction", i)))
            .collect(),
        Output::Poses => (1..=n).flat_map(|i| pose(&i.to_string())).collect(),
        Output::Pose => pose("").collect(),
        Output::Jacobian => (0..6 * n)
            .map(|k| format!("j{}_{}", k / n + 1, k % n + 1))
            .collect(),
        Output::LinearAngular => ["linear", "angular"]
            .into_iter()
            .flat_map(|part| ["x", "y", "z"].map(|axis| format!("{part}_{axis}")))
            .collect(),
    }
}

/// Robots with more joints get no straight-line joint-space functions (their code grows with
/// the cube of the DOF): the `RobotDynamics` defaults compute them from `joint_torques`.
pub const JOINT_SPACE_MAX_DOF: usize = 24;

/// The functions generated for `robot`: every one, but the joint-space functions only up to
/// [`JOINT_SPACE_MAX_DOF`] joints.
pub fn generated_functions(robot: &Robot) -> impl Iterator<Item = Function> {
    let n = robot.dof();
    Function::all().filter(move |f| !f.joint_space() || n <= JOINT_SPACE_MAX_DOF)
}

/// Operation counts of every generated function of a robot.
pub fn op_counts(robot: &Robot) -> Vec<(Function, OpCount)> {
    let chain = Chain::new(robot);
    generated_functions(robot)
        .map(|f| (f, record(robot, &chain, f).count()))
        .collect()
}
