//! Turns the symbolic recursion into straight-line Rust: one simplified, hash-consed graph per
//! generated function, dead nodes dropped, named `let` bindings for everything shared.

use crate::model::Robot;
use crate::newton_euler::{inverse_dynamics, Chain, Dynamics};
use crate::symbolic::{Expr, Graph, Id, Input, Op};
use proc_macro2::TokenStream;
use quote::{format_ident, quote};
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

    fn static_only(self) -> bool {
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
/// (force xyz, torque xyz, then joint torques, as the function wants them).
pub struct Recorded {
    pub graph: Rc<RefCell<Graph>>,
    pub outputs: Vec<Id>,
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
                Op::Const(_) | Op::Input(_) => {}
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
        torque,
        joint_torques,
    } = inverse_dynamics(chain, &q, &qd, &qdd);
    let mut outputs = Vec::new();
    if function.wants_wrench() {
        outputs.extend(force.iter().chain(torque.iter()).map(|e| e.id_in(&graph)));
    }
    if function.wants_torques() {
        outputs.extend(joint_torques.iter().map(|e| e.id_in(&graph)));
    }
    Recorded { graph, outputs }
}

/// Operation counts of every generated function of a robot.
pub fn op_counts(robot: &Robot) -> Vec<(Function, OpCount)> {
    let chain = Chain::new(robot);
    Function::ALL
        .iter()
        .map(|&f| (f, record(&chain, f).count()))
        .collect()
}

/// Precedence of an emitted expression: what may stand where without parentheses.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Precedence {
    Sum,
    Product,
    Unary,
    Atom,
}

struct FunctionBody<'g> {
    graph: &'g Graph,
    names: Vec<Option<String>>,
}

impl FunctionBody<'_> {
    /// `let` statements and the output expressions, as source text.
    fn build(recorded: &Recorded) -> (String, Vec<String>, [bool; 3]) {
        let graph = recorded.graph.borrow();
        let needed = graph.reachable(&recorded.outputs);
        let mut uses = vec![0u32; graph.len()];
        for id in (0..graph.len()).filter(|&i| needed[i]) {
            match graph.op(id as Id) {
                Op::Add(a, b) | Op::Sub(a, b) | Op::Mul(a, b) => {
                    uses[a as usize] += 1;
                    uses[b as usize] += 1;
                }
                Op::Neg(a) | Op::Sin(a) | Op::Cos(a) => uses[a as usize] += 1,
                Op::Const(_) | Op::Input(_) => {}
            }
        }
        for &o in &recorded.outputs {
            uses[o as usize] += 1;
        }
        let mut taken = HashSet::new();
        let mut counter = 0;
        let mut names = vec![None; graph.len()];
        for id in (0..graph.len()).filter(|&i| needed[i]) {
            let op = graph.op(id as Id);
            if matches!(op, Op::Const(_) | Op::Input(_)) {
                continue;
            }
            let hint = graph.name(id as Id);
            let trig = matches!(op, Op::Sin(_) | Op::Cos(_));
            if hint.is_none() && uses[id] <= 1 && !trig {
                continue;
            }
            let base = match hint {
                Some(h) => h.to_owned(),
                None => {
                    counter += 1;
                    format!("t{counter}")
                }
            };
            let mut name = base.clone();
            let mut k = 2;
            while !taken.insert(name.clone()) {
                name = format!("{base}_{k}");
                k += 1;
            }
            names[id] = Some(name);
        }
        let body = FunctionBody {
            graph: &graph,
            names,
        };
        let mut statements = String::new();
        let mut done = vec![false; graph.len()];
        // Library calls clobber every float register: make them first, while nothing else is
        // live, instead of spilling the whole working set around each one. A trig node whose
        // argument needs other bound nodes (a joint offset that is no quarter turn needs only
        // q and a constant) keeps its place.
        let trig_first: Vec<usize> = (0..graph.len())
            .filter(|&id| needed[id] && matches!(graph.op(id as Id), Op::Sin(x) | Op::Cos(x) if body.depends_only_on_inputs(x)))
            .collect();
        let mut inputs_used = [false; 3];
        for id in trig_first.iter().copied().chain(0..graph.len()) {
            if needed[id] {
                if let Op::Input(input) = graph.op(id as Id) {
                    inputs_used[match input {
                        Input::Q(_) => 0,
                        Input::Qd(_) => 1,
                        Input::Qdd(_) => 2,
                    }] = true;
                }
            }
            if done[id] || body.names[id].is_none() {
                continue;
            }
            done[id] = true;
            let name = body.names[id].as_deref().unwrap_or_default();
            match graph.op(id as Id) {
                Op::Sin(x) | Op::Cos(x) => {
                    let argument = body.render(x, Precedence::Atom);
                    let partner = (0..graph.len()).find(|&j| {
                        j != id
                            && needed[j]
                            && matches!((graph.op(id as Id), graph.op(j as Id)),
                                (Op::Sin(a), Op::Cos(b)) | (Op::Cos(a), Op::Sin(b)) if a == b)
                    });
                    match partner {
                        Some(j) => {
                            done[j] = true;
                            let other = body.names[j].as_deref().unwrap_or_default();
                            let (s, c) = if matches!(graph.op(id as Id), Op::Sin(_)) {
                                (name, other)
                            } else {
                                (other, name)
                            };
                            statements
                                .push_str(&format!("let ({s}, {c}) = {argument}.sin_cos();\n"));
                        }
                        None => {
                            let f = if matches!(graph.op(id as Id), Op::Sin(_)) {
                                "sin"
                            } else {
                                "cos"
                            };
                            statements.push_str(&format!("let {name} = {argument}.{f}();\n"));
                        }
                    }
                }
                _ => {
                    let value = body.render_op(id as Id).0;
                    statements.push_str(&format!("let {name} = {value};\n"));
                }
            }
        }
        let outputs = recorded
            .outputs
            .iter()
            .map(|&o| body.render(o, Precedence::Sum))
            .collect();
        (statements, outputs, inputs_used)
    }

    /// Whether a node is computed from inputs and constants alone, with no bound name.
    fn depends_only_on_inputs(&self, id: Id) -> bool {
        match self.graph.op(id) {
            Op::Const(_) | Op::Input(_) => true,
            _ if self.names[id as usize].is_some() => false,
            Op::Add(a, b) | Op::Sub(a, b) | Op::Mul(a, b) => {
                self.depends_only_on_inputs(a) && self.depends_only_on_inputs(b)
            }
            Op::Neg(a) | Op::Sin(a) | Op::Cos(a) => self.depends_only_on_inputs(a),
        }
    }

    /// A node as an operand that needs at least `min` precedence.
    fn render(&self, id: Id, min: Precedence) -> String {
        let (text, precedence) = match &self.names[id as usize] {
            Some(name) => (name.clone(), Precedence::Atom),
            None => self.render_op(id),
        };
        if precedence < min {
            format!("({text})")
        } else {
            text
        }
    }

    fn render_op(&self, id: Id) -> (String, Precedence) {
        use Precedence::*;
        match self.graph.op(id) {
            Op::Const(bits) => {
                let v = f64::from_bits(bits);
                if !v.is_finite() {
                    // Validation keeps inputs small enough that this never happens; stay total.
                    (format!("(f64::from_bits({bits:#x}))"), Atom)
                } else if v < 0.0 {
                    (format!("-{:?}", -v), Unary)
                } else {
                    (format!("{v:?}"), Atom)
                }
            }
            Op::Input(Input::Q(i)) => (format!("q[{i}]"), Atom),
            Op::Input(Input::Qd(i)) => (format!("qd[{i}]"), Atom),
            Op::Input(Input::Qdd(i)) => (format!("qdd[{i}]"), Atom),
            // Operands keep the graph's association: a right operand that is itself a sum
            // (or a product, under *) is parenthesised.
            Op::Add(a, b) => (
                format!("{} + {}", self.render(a, Sum), self.render(b, Product)),
                Sum,
            ),
            Op::Sub(a, b) => (
                format!("{} - {}", self.render(a, Sum), self.render(b, Product)),
                Sum,
            ),
            Op::Mul(a, b) => (
                format!("{} * {}", self.render(a, Product), self.render(b, Unary)),
                Product,
            ),
            Op::Neg(a) => (format!("-{}", self.render(a, Unary)), Unary),
            // Never inlined (always bound by `let`), but render something valid regardless.
            Op::Sin(a) => (format!("{}.sin()", self.render(a, Atom)), Atom),
            Op::Cos(a) => (format!("{}.cos()", self.render(a, Atom)), Atom),
        }
    }
}

/// Where the robot file came from, for the doc comment and for cargo's rebuild tracking.
pub struct Source<'a> {
    /// As written in the macro call.
    pub display_path: &'a str,
    /// Absolute path to `include_bytes!`, so editing the file triggers a rebuild.
    pub track: Option<&'a str>,
}

/// The whole expansion of `dh_robot!` for one robot. `krate` is the path to the facade crate
/// (`$crate` when called through the facade's macro).
pub fn generate(robot: &Robot, source: &Source, krate: &TokenStream) -> TokenStream {
    let chain = Chain::new(robot);
    let n = robot.dof();
    let type_name = format_ident!("{}", robot.type_name);
    let mut docs = vec![
        format!(
            "Dynamics of `{}`, generated by `dh_robot!` from `{}`.",
            robot.name, source.display_path
        ),
        String::new(),
    ];
    if let Some(d) = &robot.description {
        docs.push(d.clone());
        docs.push(String::new());
    }
    docs.push(format!(
        "{} convention, {} DOF, total mass {} kg.",
        robot.convention.as_str(),
        n,
        robot.total_mass()
    ));
    docs.push(String::new());
    docs.push("Operations per call:".to_owned());
    let mut functions = Vec::new();
    for function in Function::ALL {
        let recorded = record(&chain, function);
        let counts = recorded.count();
        docs.push(format!("- `{}`: {counts}", function.name()));
        functions.push(emit_function(function, &recorded, &counts, n, krate));
    }
    functions.push(emit_capsules(robot, krate));
    let joint_names = robot.joints.iter().map(|j| j.name.as_str());
    let name = &robot.name;
    let total_mass = proc_macro2::Literal::f64_unsuffixed(robot.total_mass());
    let n = proc_macro2::Literal::usize_unsuffixed(n);
    let track = source
        .track
        .map(|path| quote! { const _: &[u8] = include_bytes!(#path); });
    // A leading space, as `/// text` would have.
    let doc_lines = docs.iter().map(|line| {
        let line = format!(" {line}");
        quote! { #[doc = #line] }
    });
    quote! {
        #(#doc_lines)*
        #[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
        pub struct #type_name;

        #[allow(clippy::all, clippy::pedantic, clippy::nursery, unused_parens)]
        impl #type_name {
            /// Number of joints.
            pub const DOF: usize = #n;
            /// `name` in the robot file.
            pub const NAME: &'static str = #name;
            /// Joint names, from the base to the flange.
            pub const JOINT_NAMES: [&'static str; #n] = [#(#joint_names),*];
            /// Mass of all links, the base link included, kg.
            pub const TOTAL_MASS: f64 = #total_mass;
            #(#functions)*
        }

        impl #krate::RobotDynamics<#n> for #type_name {
            const NAME: &'static str = #name;
            const JOINT_NAMES: [&'static str; #n] = Self::JOINT_NAMES;
            const TOTAL_MASS: f64 = #total_mass;
            #[inline]
            fn base_wrench(q: &[f64; #n], qd: &[f64; #n], qdd: &[f64; #n]) -> #krate::Wrench {
                Self::base_wrench(q, qd, qdd)
            }
            #[inline]
            fn gravity_wrench(q: &[f64; #n]) -> #krate::Wrench {
                Self::gravity_wrench(q)
            }
            #[inline]
            fn joint_torques(q: &[f64; #n], qd: &[f64; #n], qdd: &[f64; #n]) -> [f64; #n] {
                Self::joint_torques(q, qd, qdd)
            }
            #[inline]
            fn base_wrench_and_joint_torques(
                q: &[f64; #n],
                qd: &[f64; #n],
                qdd: &[f64; #n],
            ) -> (#krate::Wrench, [f64; #n]) {
                Self::base_wrench_and_joint_torques(q, qd, qdd)
            }
            #[inline]
            fn capsules(q: &[f64; #n]) -> [Option<#krate::Capsule>; #n] {
                Self::capsules(q)
            }
        }

        #track
    }
}

fn emit_function(
    function: Function,
    recorded: &Recorded,
    counts: &OpCount,
    n: usize,
    krate: &TokenStream,
) -> TokenStream {
    let n = proc_macro2::Literal::usize_unsuffixed(n);
    let (statements, outputs, used) = FunctionBody::build(recorded);
    let statements: TokenStream = statements
        .parse()
        .expect("emitted statements are valid Rust");
    let outputs: Vec<TokenStream> = outputs
        .iter()
        .map(|o| o.parse().expect("emitted expressions are valid Rust"))
        .collect();
    let param = |name: &str, index: usize| {
        // A parameter the function does not read is named `_x`, so no warning reaches users.
        if used[index] {
            format_ident!("{name}")
        } else {
            format_ident!("_{name}")
        }
    };
    let (q, qd, qdd) = (param("q", 0), param("qd", 1), param("qdd", 2));
    let wrench = |o: &[TokenStream]| {
        let (f, t) = o.split_at(3);
        quote! { #krate::__private::Wrench::from_arrays([#(#f),*], [#(#t),*]) }
    };
    let cost = format!(" Cost: {counts}.");
    match function {
        Function::BaseWrench => {
            let w = wrench(&outputs);
            quote! {
                /// Wrench that the robot exerts on the sensor, in {S}, moment about the origin of
                /// {S}, for joint positions `q`, velocities `qd` and accelerations `qdd` (SI).
                ///
                /// The compensated sensor reading is `raw - base_wrench(q, qd, qdd)`.
                #[doc = #cost]
                #[inline]
                #[must_use]
                pub fn base_wrench(#q: &[f64; #n], #qd: &[f64; #n], #qdd: &[f64; #n]) -> #krate::Wrench {
                    #statements
                    #w
                }
            }
        }
        Function::GravityWrench => {
            let w = wrench(&outputs);
            quote! {
                /// The base wrench with `qd = qdd = 0`: the static (gravity) load on the sensor.
                #[doc = #cost]
                #[inline]
                #[must_use]
                pub fn gravity_wrench(#q: &[f64; #n]) -> #krate::Wrench {
                    #statements
                    #w
                }
            }
        }
        Function::JointTorques => quote! {
            /// Joint torques (N*m; forces in N for prismatic joints) that produce this motion,
            /// without friction.
            #[doc = #cost]
            #[inline]
            #[must_use]
            pub fn joint_torques(#q: &[f64; #n], #qd: &[f64; #n], #qdd: &[f64; #n]) -> [f64; #n] {
                #statements
                [#(#outputs),*]
            }
        },
        Function::BaseWrenchAndJointTorques => {
            let w = wrench(&outputs[..6]);
            let torques = &outputs[6..];
            quote! {
                /// `base_wrench` and `joint_torques` from one pass of the recursion, for callers
                /// that need both.
                #[doc = #cost]
                #[inline]
                #[must_use]
                pub fn base_wrench_and_joint_torques(
                    #q: &[f64; #n],
                    #qd: &[f64; #n],
                    #qdd: &[f64; #n],
                ) -> (#krate::Wrench, [f64; #n]) {
                    #statements
                    (#w, [#(#torques),*])
                }
            }
        }
    }
}

/// `capsules(q)`: each link's capsule in {S} at joint positions q, from straight-line
/// forward kinematics recorded on the same graph.
fn emit_capsules(robot: &Robot, krate: &TokenStream) -> TokenStream {
    let graph = Graph::new();
    let q: Vec<Expr> = (0..robot.dof())
        .map(|i| Expr::input(&graph, Input::Q(i)))
        .collect();
    let points = crate::kinematics::capsule_points(robot, &q);
    let outputs = points
        .iter()
        .flatten()
        .flat_map(|p| p.iter().map(|e| e.id_in(&graph)))
        .collect();
    let recorded = Recorded { graph, outputs };
    let (statements, outputs, used) = FunctionBody::build(&recorded);
    let statements: TokenStream = statements
        .parse()
        .expect("emitted statements are valid Rust");
    let mut values = outputs.iter().map(|o| {
        o.parse::<TokenStream>()
            .expect("emitted expressions are valid Rust")
    });
    let entries = robot.joints.iter().map(|joint| match &joint.link.capsule {
        Some(capsule) => {
            let p: Vec<TokenStream> = values.by_ref().take(6).collect();
            let (from, to) = p.split_at(3);
            let radius = proc_macro2::Literal::f64_unsuffixed(capsule.radius);
            quote! { Some(#krate::Capsule { from: [#(#from),*], to: [#(#to),*], radius: #radius }) }
        }
        None => quote! { None },
    });
    let n = proc_macro2::Literal::usize_unsuffixed(robot.dof());
    let q = if used[0] {
        format_ident!("q")
    } else {
        format_ident!("_q")
    };
    let cost = format!(" Cost: {}.", recorded.count());
    quote! {
        /// Each link's capsule (from the robot file) in {S} at joint positions `q`, `None`
        /// for links without one: the robot's surface for contact localisation.
        #[doc = #cost]
        #[inline]
        #[must_use]
        pub fn capsules(#q: &[f64; #n]) -> [Option<#krate::Capsule>; #n] {
            #statements
            [#(#entries),*]
        }
    }
}

/// The expansion formatted with prettyplease, for review and snapshots. Machine-independent:
/// the facade is `::dh_dynamics` and no absolute path is included.
pub fn pretty(robot: &Robot, display_path: &str) -> String {
    let tokens = generate(
        robot,
        &Source {
            display_path,
            track: None,
        },
        &quote! { ::dh_dynamics },
    );
    match syn::parse2::<syn::File>(tokens.clone()) {
        Ok(file) => prettyplease::unparse(&file),
        Err(error) => format!("// not parseable as a file: {error}\n{tokens}"),
    }
}
