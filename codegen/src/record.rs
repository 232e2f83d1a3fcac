//! Recording: the symbolic recursion run once per generated function, into one simplified,
//! hash-consed graph with its outputs; operation counts read off that graph.

use crate::symbolic::{Expr, Graph, Id, Input, Op};
use dh_model::{inverse_dynamics, Chain, Dynamics, Robot};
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
    /// Calls of `sin_cos` (or of a lone `sin` or `cos`).
    pub sin_cos: usize,
}

impl fmt::Display for OpCount {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} multiplications, {} additions, {} negations, {} sin/cos",
            self.multiplications, self.additions, self.negations, self.sin_cos
        )
    }
}

/// The functions `dh_robot!` generates.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Function {
    BaseWrench,
    GravityWrench,
    JointTorques,
    BaseWrenchAndJointTorques,
}

impl Function {
    pub const ALL: [Function; 4] = [
        Function::BaseWrench,
        Function::GravityWrench,
        Function::JointTorques,
        Function::BaseWrenchAndJointTorques,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Function::BaseWrench => "base_wrench",
            Function::GravityWrench => "gravity_wrench",
            Function::JointTorques => "joint_torques",
            Function::BaseWrenchAndJointTorques => "base_wrench_and_joint_torques",
        }
    }

    pub fn static_only(self) -> bool {
        self == Function::GravityWrench
    }

    fn wants_wrench(self) -> bool {
        self != Function::JointTorques
    }

    fn wants_torques(self) -> bool {
        matches!(
            self,
            Function::JointTorques | Function::BaseWrenchAndJointTorques
        )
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
    /// Evaluates the graph numerically, exactly as the emitted code computes.
    pub fn evaluate(&self, q: &[f64], qd: &[f64], qdd: &[f64]) -> Vec<f64> {
        self.graph
            .borrow()
            .evaluate(&self.outputs, |input| match input {
                Input::Q(i) => q[i],
                Input::Qd(i) => qd[i],
                Input::Qdd(i) => qdd[i],
            })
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
                Op::Sin(x) | Op::Cos(x) => {
                    trig_arguments.insert(x);
                }
                Op::Const(_) | Op::Param(_) | Op::NegParam(_) | Op::Input(_) => {}
            }
        }
        count.sin_cos = trig_arguments.len();
        count
    }
}

/// Runs the recursion symbolically for one function.
pub fn record(chain: &Chain, function: Function) -> Recorded {
    let graph = Graph::new();
    let n = chain.dof();
    let inputs = |make: fn(usize) -> Input| -> Vec<Expr> {
        (0..n).map(|i| Expr::input(&graph, make(i))).collect()
    };
    let q = inputs(Input::Q);
    let (qd, qdd) = if function.static_only() {
        (vec![Expr::Const(0.0); n], vec![Expr::Const(0.0); n])
    } else {
        (inputs(Input::Qd), inputs(Input::Qdd))
    };
    let Dynamics {
        force,
        moment,
        joint_torques,
    } = inverse_dynamics(chain, &q, &qd, &qdd);
    let mut outputs = Vec::new();
    let mut output_names = Vec::new();
    if function.wants_wrench() {
        outputs.extend(force.iter().chain(moment.iter()).map(|e| e.id_in(&graph)));
        for part in ["force", "moment"] {
            output_names.extend(["x", "y", "z"].map(|axis| format!("{part}_{axis}")));
        }
    }
    if function.wants_torques() {
        outputs.extend(joint_torques.iter().map(|e| e.id_in(&graph)));
        output_names.extend((1..=n).map(|i| format!("tau{i}")));
    }
    Recorded {
        graph,
        outputs,
        output_names,
    }
}

/// Operation counts of every generated function of a robot.
pub fn op_counts(robot: &Robot) -> Vec<(Function, OpCount)> {
    let chain = Chain::new(robot);
    Function::ALL
        .iter()
        .map(|&f| (f, record(&chain, f).count()))
        .collect()
}
