//! Recording: the symbolic recursion run once per generated function, into one simplified,
//! hash-consed graph with its outputs; operation counts read off that graph.

use crate::symbolic::{Expr, Graph, Id, Input, Op};
use dh_core::inertia::PARAMETERS;
use dh_model::{
    inverse_dynamics, inverse_dynamics_with_payload, joint_space, joint_space::MassMatrixMethod,
    payload_regressor, Chain, Dynamics, Robot,
};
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
}

impl fmt::Display for OpCount {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} multiplications, {} additions, {} negations, ",
            self.multiplications, self.additions, self.negations
        )?;
        if self.divisions > 0 {
            write!(f, "{} divisions, ", self.divisions)?;
        }
        write!(f, "{} sin/cos", self.sin_cos)
    }
}

/// The functions `dh_robot!` generates.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Function {
    BaseWrench,
    GravityWrench,
    JointTorques,
    BaseWrenchAndJointTorques,
    BaseWrenchWithPayload,
    GravityWrenchWithPayload,
    JointTorquesWithPayload,
    BaseWrenchAndJointTorquesWithPayload,
    /// 6 x 10: the base wrench per unit of each payload parameter.
    PayloadRegressor,
    MassMatrix,
    BiasTorques,
    GravityTorques,
    ForwardDynamics,
    MassMatrixWithPayload,
    BiasTorquesWithPayload,
    GravityTorquesWithPayload,
    ForwardDynamicsWithPayload,
}

impl Function {
    pub const ALL: [Function; 17] = [
        Function::BaseWrench,
        Function::GravityWrench,
        Function::JointTorques,
        Function::BaseWrenchAndJointTorques,
        Function::BaseWrenchWithPayload,
        Function::GravityWrenchWithPayload,
        Function::JointTorquesWithPayload,
        Function::BaseWrenchAndJointTorquesWithPayload,
        Function::PayloadRegressor,
        Function::MassMatrix,
        Function::BiasTorques,
        Function::GravityTorques,
        Function::ForwardDynamics,
        Function::MassMatrixWithPayload,
        Function::BiasTorquesWithPayload,
        Function::GravityTorquesWithPayload,
        Function::ForwardDynamicsWithPayload,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Function::BaseWrench => "base_wrench",
            Function::GravityWrench => "gravity_wrench",
            Function::JointTorques => "joint_torques",
            Function::BaseWrenchAndJointTorques => "base_wrench_and_joint_torques",
            Function::BaseWrenchWithPayload => "base_wrench_with_payload",
            Function::GravityWrenchWithPayload => "gravity_wrench_with_payload",
            Function::JointTorquesWithPayload => "joint_torques_with_payload",
            Function::BaseWrenchAndJointTorquesWithPayload => {
                "base_wrench_and_joint_torques_with_payload"
            }
            Function::PayloadRegressor => "payload_regressor",
            Function::MassMatrix => "mass_matrix",
            Function::BiasTorques => "bias_torques",
            Function::GravityTorques => "gravity_torques",
            Function::ForwardDynamics => "forward_dynamics",
            Function::MassMatrixWithPayload => "mass_matrix_with_payload",
            Function::BiasTorquesWithPayload => "bias_torques_with_payload",
            Function::GravityTorquesWithPayload => "gravity_torques_with_payload",
            Function::ForwardDynamicsWithPayload => "forward_dynamics_with_payload",
        }
    }

    /// Whether this is one of the joint-space functions.
    pub fn joint_space(self) -> bool {
        matches!(
            self.without_payload(),
            Function::MassMatrix
                | Function::BiasTorques
                | Function::GravityTorques
                | Function::ForwardDynamics
        )
    }

    pub fn static_only(self) -> bool {
        matches!(
            self,
            Function::GravityWrench | Function::GravityWrenchWithPayload
        )
    }

    /// Whether the payload's ten parameters are inputs.
    pub fn with_payload(self) -> bool {
        self.without_payload() != self
    }

    /// The same function without the payload (itself for those without one, and for the
    /// regressor).
    pub fn without_payload(self) -> Function {
        match self {
            Function::BaseWrenchWithPayload => Function::BaseWrench,
            Function::GravityWrenchWithPayload => Function::GravityWrench,
            Function::JointTorquesWithPayload => Function::JointTorques,
            Function::BaseWrenchAndJointTorquesWithPayload => Function::BaseWrenchAndJointTorques,
            Function::MassMatrixWithPayload => Function::MassMatrix,
            Function::BiasTorquesWithPayload => Function::BiasTorques,
            Function::GravityTorquesWithPayload => Function::GravityTorques,
            Function::ForwardDynamicsWithPayload => Function::ForwardDynamics,
            other => other,
        }
    }

    fn wants_wrench(self) -> bool {
        !matches!(
            self.without_payload(),
            Function::JointTorques | Function::PayloadRegressor
        ) && !self.joint_space()
    }

    fn wants_torques(self) -> bool {
        matches!(
            self.without_payload(),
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
/// regroup depth up to [`PAYLOAD_DEPTHS`], for the mass matrix and forward dynamics every
/// [`MassMatrixMethod`].
pub fn record(chain: &Chain, function: Function) -> Recorded {
    let depths = match function.with_payload() {
        true => 0..=PAYLOAD_DEPTHS.min(chain.dof()),
        false => 0..=0,
    };
    let methods: &[MassMatrixMethod] = match function.without_payload() {
        Function::MassMatrix | Function::ForwardDynamics => &MassMatrixMethod::ALL,
        // The others do not use M: one recording.
        _ => &[MassMatrixMethod::CompositeBodies],
    };
    let mut best: Option<(Recorded, OpCount)> = None;
    for depth in depths {
        for &method in methods {
            let candidate = record_with(chain, function, depth, method);
            let count = candidate.count();
            let cheaper = best.as_ref().is_none_or(|(_, b)| {
                (count.multiplications, count.additions) < (b.multiplications, b.additions)
            });
            if cheaper {
                best = Some((candidate, count));
            }
        }
    }
    best.expect("at least one recording").0
}

/// One recording: the payload regrouped over `depth` joints (payload functions), M(q) by
/// `method` (joint-space functions).
pub fn record_with(
    chain: &Chain,
    function: Function,
    depth: usize,
    method: MassMatrixMethod,
) -> Recorded {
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
    let mut outputs = Vec::new();
    let mut output_names = Vec::new();
    if function.joint_space() {
        let payload: [Expr; PARAMETERS] =
            std::array::from_fn(|k| Expr::input(&graph, Input::Payload(k)));
        let carried = function.with_payload().then_some((&payload, depth));
        let (values, name): (Vec<Expr>, fn(usize) -> String) = match function.without_payload() {
            Function::MassMatrix => (
                joint_space::mass_matrix_by(method, chain, &q, carried).concat(),
                |k| format!("m{k}"),
            ),
            Function::BiasTorques => (joint_space::bias_torques(chain, &q, &qd, carried), |k| {
                format!("bias{}", k + 1)
            }),
            Function::GravityTorques => (joint_space::gravity_torques(chain, &q, carried), |k| {
                format!("g{}", k + 1)
            }),
            _ => {
                let tau: Vec<Expr> = (0..n).map(|i| Expr::input(&graph, Input::Tau(i))).collect();
                (
                    joint_space::forward_dynamics_by(method, chain, &q, &qd, &tau, carried),
                    |k| format!("qdd{}", k + 1),
                )
            }
        };
        for (k, value) in values.iter().enumerate() {
            outputs.push(value.id_in(&graph));
            output_names.push(match function.without_payload() {
                Function::MassMatrix => format!("m{}_{}", k / n + 1, k % n + 1),
                _ => name(k),
            });
        }
        return Recorded {
            graph,
            outputs,
            output_names,
        };
    }
    if function == Function::PayloadRegressor {
        let rows = payload_regressor(chain, &q, &qd, &qdd);
        for (r, row) in rows.iter().enumerate() {
            for (k, e) in row.iter().enumerate() {
                outputs.push(e.id_in(&graph));
                output_names.push(format!("y{}_{}", r + 1, k + 1));
            }
        }
        return Recorded {
            graph,
            outputs,
            output_names,
        };
    }
    let Dynamics {
        force,
        moment,
        joint_torques,
    } = if function.with_payload() {
        let payload: [Expr; PARAMETERS] =
            std::array::from_fn(|k| Expr::input(&graph, Input::Payload(k)));
        inverse_dynamics_with_payload(chain, &q, &qd, &qdd, &payload, depth)
    } else {
        inverse_dynamics(chain, &q, &qd, &qdd)
    };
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

/// Robots with more joints get no straight-line joint-space functions (their code grows with
/// the cube of the DOF): the `RobotDynamics` defaults compute them from `joint_torques`.
pub const JOINT_SPACE_MAX_DOF: usize = 24;

/// Operation counts of every generated function of a robot.
pub fn op_counts(robot: &Robot) -> Vec<(Function, OpCount)> {
    let chain = Chain::new(robot);
    Function::ALL
        .iter()
        .filter(|f| !f.joint_space() || robot.dof() <= JOINT_SPACE_MAX_DOF)
        .map(|&f| (f, record(&chain, f).count()))
        .collect()
}
