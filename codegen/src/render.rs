//! Rendering: a recorded graph as the statements of a straight-line function body, each
//! shared or named node bound once by `let`, trigonometry first.

use crate::record::Recorded;
use crate::symbolic::{Graph, Id, Input, Op};
use std::collections::HashSet;

/// Precedence of an emitted expression: what may stand where without parentheses.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Precedence {
    Sum,
    Product,
    Unary,
    Atom,
}

/// One `let` of a function body; expressions as source text.
#[derive(Clone, Debug, PartialEq)]
pub enum Statement {
    /// `let name = value;`
    Let { name: String, value: String },
    /// `let (sin, cos) = sin_cos(argument);`
    SinCos {
        sin: String,
        cos: String,
        argument: String,
    },
    /// `let name = sin(argument);` (or `cos`): a lone sine or cosine.
    Trig {
        name: String,
        cosine: bool,
        argument: String,
    },
    /// `let name = tanh(argument);`: the drives' smooth Coulomb friction.
    Tanh { name: String, argument: String },
    /// `let ([sines], [cosines]) = sin_cos_array([arguments]);`: the leading trigonometry of a
    /// body in one call, so that the scalar type can evaluate it together. A name is `None`
    /// where the body needs only the other function of that argument.
    SinCosAll {
        sines: Vec<Option<String>>,
        cosines: Vec<Option<String>>,
        arguments: Vec<String>,
    },
}

impl Statement {
    /// The names this statement binds and the texts of what it reads.
    pub fn binds_and_reads(&self) -> (Vec<&str>, Vec<&str>) {
        match self {
            Statement::Let { name, value } => (vec![name.as_str()], vec![value.as_str()]),
            Statement::SinCos { sin, cos, argument } => {
                (vec![sin.as_str(), cos.as_str()], vec![argument.as_str()])
            }
            Statement::Trig { name, argument, .. } | Statement::Tanh { name, argument } => {
                (vec![name.as_str()], vec![argument.as_str()])
            }
            Statement::SinCosAll {
                sines,
                cosines,
                arguments,
            } => (
                sines
                    .iter()
                    .chain(cosines)
                    .flatten()
                    .map(String::as_str)
                    .collect(),
                arguments.iter().map(String::as_str).collect(),
            ),
        }
    }
}

/// A rendered function body: the named constants it uses, statements in order, then the
/// outputs' expressions.
#[derive(Clone, Debug, PartialEq)]
pub struct Body {
    /// `const NAME: f64 = value;`, in order of first use.
    pub constants: Vec<(String, f64)>,
    pub statements: Vec<Statement>,
    pub outputs: Vec<String>,
    /// Whether `q`, `qd`, `qdd`, the payload's parameters and `tau` are read.
    pub inputs_used: [bool; 5],
}

/// Renders a recorded graph, each product and sum as written.
pub fn render(recorded: &Recorded) -> Body {
    FunctionBody::build(recorded, false)
}

/// Renders a recorded graph for a body compiled in copies (`dh_core::dispatch`): a sum or
/// difference with a product that is not bound by name, `a + x * y`, `a - x * y` or
/// `x * y - b`, as one `__F::mul_add(x, y, a)` (`mul_add(-x, y, a)`, `mul_add(x, y, -b)`),
/// `__F` being the copy's `Fusion`; `mul_add_constant` where `y` is one of the robot's
/// constants. Unfused, each gives the same bits as the plain text (a negation is exact, and
/// IEEE addition commutes); fused, one rounding and one instruction instead of two.
pub fn render_fused(recorded: &Recorded) -> Body {
    FunctionBody::build(recorded, true)
}

/// The run of trigonometry that opens a body, as one [`Statement::SinCosAll`] when it holds
/// at least two angles (one angle keeps its plain call).
fn merge_leading_trig(statements: Vec<Statement>) -> Vec<Statement> {
    let run = statements
        .iter()
        .take_while(|s| matches!(s, Statement::SinCos { .. } | Statement::Trig { .. }))
        .count();
    if run < 2 {
        return statements;
    }
    let (mut sines, mut cosines, mut arguments) = (Vec::new(), Vec::new(), Vec::new());
    let mut rest = statements.into_iter();
    for statement in rest.by_ref().take(run) {
        let (sin, cos, argument) = match statement {
            Statement::SinCos { sin, cos, argument } => (Some(sin), Some(cos), argument),
            Statement::Trig {
                name,
                cosine,
                argument,
            } => match cosine {
                true => (None, Some(name), argument),
                false => (Some(name), None, argument),
            },
            Statement::Let { .. } | Statement::Tanh { .. } | Statement::SinCosAll { .. } => {
                unreachable!("counted above")
            }
        };
        sines.push(sin);
        cosines.push(cos);
        arguments.push(argument);
    }
    let mut merged = vec![Statement::SinCosAll {
        sines,
        cosines,
        arguments,
    }];
    merged.extend(rest);
    merged
}

/// A node's operands.
fn operands(op: Op) -> Vec<Id> {
    match op {
        Op::Add(a, b) | Op::Sub(a, b) | Op::Mul(a, b) | Op::Div(a, b) => vec![a, b],
        Op::Neg(a) | Op::Sin(a) | Op::Cos(a) | Op::Tanh(a) => vec![a],
        Op::Const(_) | Op::Param(_) | Op::NegParam(_) | Op::Input(_) => vec![],
    }
}

/// How often each node is read: by the needed nodes and as an output.
fn use_counts(graph: &Graph, needed: &[bool], outputs: &[Id]) -> Vec<u32> {
    let mut uses = vec![0u32; graph.len()];
    for id in (0..graph.len()).filter(|&i| needed[i]) {
        for operand in operands(graph.op(id as Id)) {
            uses[operand as usize] += 1;
        }
    }
    for &o in outputs {
        uses[o as usize] += 1;
    }
    uses
}

/// For each node, the name of its first named user: a node that must be bound but has no
/// name of its own is named after it, as a part (ids are a topological order: every user has
/// a larger id).
fn part_owners(graph: &Graph, needed: &[bool], recorded: &Recorded) -> Vec<Option<String>> {
    let mut owner: Vec<Option<String>> = vec![None; graph.len()];
    for (&o, name) in recorded.outputs.iter().zip(&recorded.output_names) {
        owner[o as usize].get_or_insert_with(|| name.clone());
    }
    for id in (0..graph.len()).rev().filter(|&i| needed[i]) {
        let Some(name) = graph
            .name(id as Id)
            .map(str::to_owned)
            .or_else(|| owner[id].clone())
        else {
            continue;
        };
        // Later (smaller-id) users overwrite: the first user in the body wins.
        for child in operands(graph.op(id as Id)) {
            owner[child as usize] = Some(name.clone());
        }
    }
    owner
}

/// The name each bound node gets (`None`: written inline): its own, or a part of its owner's,
/// made unique. Named, shared and trigonometric nodes are bound; inputs and constants never.
fn bound_names(
    graph: &Graph,
    needed: &[bool],
    uses: &[u32],
    owners: &[Option<String>],
) -> Vec<Option<String>> {
    let mut taken = HashSet::new();
    let mut parts = std::collections::HashMap::<String, usize>::new();
    let mut names = vec![None; graph.len()];
    for id in (0..graph.len()).filter(|&i| needed[i]) {
        let op = graph.op(id as Id);
        if matches!(
            op,
            Op::Const(_) | Op::Param(_) | Op::NegParam(_) | Op::Input(_)
        ) {
            continue;
        }
        let hint = graph.name(id as Id);
        // Library calls are bound, each once.
        let trig = matches!(op, Op::Sin(_) | Op::Cos(_) | Op::Tanh(_));
        if hint.is_none() && uses[id] <= 1 && !trig {
            continue;
        }
        let base = match hint {
            Some(h) => h.to_owned(),
            None => {
                let whole = owners[id].clone().unwrap_or_else(|| "v".to_owned());
                let k = parts.entry(whole.clone()).or_insert(0);
                *k += 1;
                format!("{whole}_p{k}")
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
    names
}

/// Which of `q`, `qd`, `qdd`, the payload's parameters and `tau` the needed nodes read.
fn inputs_used(graph: &Graph, needed: &[bool]) -> [bool; 5] {
    let mut used = [false; 5];
    for id in (0..graph.len()).filter(|&id| needed[id]) {
        if let Op::Input(input) = graph.op(id as Id) {
            used[input.argument()] = true;
        }
    }
    used
}

/// The robot's named constants the needed nodes read, in order of first use.
fn constants_used(graph: &Graph, needed: &[bool]) -> Vec<(String, f64)> {
    let mut constants: Vec<(String, f64)> = Vec::new();
    for id in (0..graph.len()).filter(|&id| needed[id]) {
        if let Op::Param(i) | Op::NegParam(i) = graph.op(id as Id) {
            let (name, value) = graph.param(i);
            if !constants.iter().any(|(n, _)| n == name) {
                constants.push((name.to_owned(), value));
            }
        }
    }
    constants
}

struct FunctionBody<'g> {
    graph: &'g Graph,
    names: Vec<Option<String>>,
    /// Whether sums with a product are written as `__F::mul_add` ([`render_fused`]).
    fuse: bool,
}

impl FunctionBody<'_> {
    fn build(recorded: &Recorded, fuse: bool) -> Body {
        let graph = recorded.graph.borrow();
        let needed = graph.reachable(&recorded.outputs);
        let uses = use_counts(&graph, &needed, &recorded.outputs);
        let owners = part_owners(&graph, &needed, recorded);
        let body = FunctionBody {
            graph: &graph,
            names: bound_names(&graph, &needed, &uses, &owners),
            fuse,
        };
        let statements = merge_leading_trig(body.statements(&needed));
        let outputs = recorded
            .outputs
            .iter()
            .map(|&o| body.render(o, Precedence::Sum))
            .collect();
        Body {
            constants: constants_used(&graph, &needed),
            statements,
            outputs,
            inputs_used: inputs_used(&graph, &needed),
        }
    }

    /// The `let`s of every bound node, in id order but trigonometry first.
    fn statements(&self, needed: &[bool]) -> Vec<Statement> {
        let graph = self.graph;
        let mut statements = Vec::new();
        let mut done = vec![false; graph.len()];
        // Library calls clobber every float register: make them first, while nothing else is
        // live, instead of spilling the whole working set around each one. A trig node whose
        // argument needs other bound nodes (a joint offset that is no quarter turn needs only
        // q and a constant) keeps its place.
        let trig_first: Vec<usize> = (0..graph.len())
            .filter(|&id| needed[id] && matches!(graph.op(id as Id), Op::Sin(x) | Op::Cos(x) if self.depends_only_on_inputs(x)))
            .collect();
        for id in trig_first.iter().copied().chain(0..graph.len()) {
            if done[id] || self.names[id].is_none() {
                continue;
            }
            done[id] = true;
            let name = self.names[id].as_deref().unwrap_or_default();
            statements.push(match graph.op(id as Id) {
                Op::Sin(x) | Op::Cos(x) => self.trig_statement(id, x, needed, &mut done),
                Op::Tanh(x) => Statement::Tanh {
                    name: name.to_owned(),
                    argument: self.render(x, Precedence::Sum),
                },
                _ => Statement::Let {
                    name: name.to_owned(),
                    value: self.render_op(id as Id).0,
                },
            });
        }
        statements
    }

    /// The sine or cosine `id` of `x`, with the other function of `x` in one call when the
    /// body needs it too (marked done).
    fn trig_statement(&self, id: usize, x: Id, needed: &[bool], done: &mut [bool]) -> Statement {
        let graph = self.graph;
        let name = self.names[id].as_deref().unwrap_or_default();
        let argument = self.render(x, Precedence::Sum);
        let partner = (0..graph.len()).find(|&j| {
            j != id
                && needed[j]
                && matches!((graph.op(id as Id), graph.op(j as Id)),
                    (Op::Sin(a), Op::Cos(b)) | (Op::Cos(a), Op::Sin(b)) if a == b)
        });
        match partner {
            Some(j) => {
                done[j] = true;
                let other = self.names[j].as_deref().unwrap_or_default();
                let (s, c) = if matches!(graph.op(id as Id), Op::Sin(_)) {
                    (name, other)
                } else {
                    (other, name)
                };
                Statement::SinCos {
                    sin: s.to_owned(),
                    cos: c.to_owned(),
                    argument,
                }
            }
            None => Statement::Trig {
                name: name.to_owned(),
                cosine: matches!(graph.op(id as Id), Op::Cos(_)),
                argument,
            },
        }
    }

    /// Whether a node is computed from inputs and constants alone, with no bound name.
    fn depends_only_on_inputs(&self, id: Id) -> bool {
        match self.graph.op(id) {
            Op::Const(_) | Op::Param(_) | Op::NegParam(_) | Op::Input(_) => true,
            _ if self.names[id as usize].is_some() => false,
            Op::Add(a, b) | Op::Sub(a, b) | Op::Mul(a, b) | Op::Div(a, b) => {
                self.depends_only_on_inputs(a) && self.depends_only_on_inputs(b)
            }
            Op::Neg(a) | Op::Sin(a) | Op::Cos(a) | Op::Tanh(a) => self.depends_only_on_inputs(a),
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

    /// The magnitude of a negative constant operand, as text.
    fn negative_constant(&self, id: Id) -> Option<String> {
        match self.graph.op(id) {
            Op::Const(bits) if f64::from_bits(bits) < 0.0 && f64::from_bits(bits).is_finite() => {
                Some(format!("{:?}", -f64::from_bits(bits)))
            }
            _ => None,
        }
    }

    /// Whether a node is one of the robot's constants or a literal.
    fn is_constant(&self, id: Id) -> bool {
        matches!(
            self.graph.op(id),
            Op::Const(_) | Op::Param(_) | Op::NegParam(_)
        )
    }

    /// `(x, y, y is a constant)` if `id` is a product `x * y` written inline (not bound by
    /// name) of which at most one factor is a constant, the constant second.
    fn inline_product(&self, id: Id) -> Option<(Id, Id, bool)> {
        match self.graph.op(id) {
            Op::Mul(a, b) if self.names[id as usize].is_none() => {
                match (self.is_constant(a), self.is_constant(b)) {
                    (false, k) => Some((a, b, k)),
                    (true, false) => Some((b, a, true)),
                    (true, true) => None,
                }
            }
            _ => None,
        }
    }

    /// `a + b` (or `a - b`) as one `__F::mul_add`, if either operand is an inline product.
    fn fused_sum(&self, a: Id, b: Id, minus: bool) -> Option<String> {
        use Precedence::*;
        let negated = |x: Id| format!("-{}", self.render(x, Unary));
        // A constant addend stays a plain sum: in a batch it is an `f64` beside `Lanes`.
        if self.is_constant(a) || self.is_constant(b) {
            return None;
        }
        let (x, y, constant, addend) = if let Some((x, y, k)) = self.inline_product(b) {
            let x = match minus {
                true => negated(x),
                false => self.render(x, Sum),
            };
            (x, y, k, self.render(a, Sum))
        } else {
            let (x, y, k) = self.inline_product(a)?;
            let addend = match minus {
                true => negated(b),
                false => self.render(b, Sum),
            };
            (self.render(x, Sum), y, k, addend)
        };
        let function = if constant {
            "mul_add_constant"
        } else {
            "mul_add"
        };
        Some(format!(
            "__F::{function}({x}, {}, {addend})",
            self.render(y, Sum)
        ))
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
            Op::Param(i) => (self.graph.param(i).0.to_owned(), Atom),
            Op::NegParam(i) => (format!("(-{})", self.graph.param(i).0), Atom),
            Op::Input(Input::Q(i)) => (format!("q[{i}]"), Atom),
            Op::Input(Input::Qd(i)) => (format!("qd[{i}]"), Atom),
            Op::Input(Input::Qdd(i)) => (format!("qdd[{i}]"), Atom),
            Op::Input(Input::Payload(k)) => (format!("pl[{k}]"), Atom),
            Op::Input(Input::Tau(i)) => (format!("tau[{i}]"), Atom),
            // Operands keep the graph's association: a right operand that is itself a sum
            // (or a product, under *) is parenthesised.
            // `x + -c` is written `x - c` and `x - -c` is `x + c`: the same IEEE result.
            Op::Add(a, b) | Op::Sub(a, b) => {
                let minus = matches!(self.graph.op(id), Op::Sub(..));
                if let Some(fused) = self.fuse.then(|| self.fused_sum(a, b, minus)).flatten() {
                    return (fused, Atom);
                }
                let (sign, right) = match self.negative_constant(b) {
                    Some(magnitude) => (if minus { "+" } else { "-" }, magnitude),
                    None => (if minus { "-" } else { "+" }, self.render(b, Product)),
                };
                (format!("{} {sign} {right}", self.render(a, Sum)), Sum)
            }
            Op::Mul(a, b) => (
                format!("{} * {}", self.render(a, Product), self.render(b, Unary)),
                Product,
            ),
            Op::Div(a, b) => (
                format!("{} / {}", self.render(a, Product), self.render(b, Unary)),
                Product,
            ),
            Op::Neg(a) => (format!("-{}", self.render(a, Unary)), Unary),
            // Never inlined (always bound by `let`), but render something valid regardless.
            Op::Sin(a) => (format!("{}.sin()", self.render(a, Atom)), Atom),
            Op::Cos(a) => (format!("{}.cos()", self.render(a, Atom)), Atom),
            Op::Tanh(a) => (format!("{}.tanh()", self.render(a, Atom)), Atom),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::symbolic::Expr;

    /// Outputs over q[0..3] and a constant `K`, rendered plain and fused.
    fn rendered(outputs: impl Fn(&[Expr; 3], Expr) -> Vec<Expr>) -> (Vec<String>, Vec<String>) {
        let graph = Graph::new();
        let q = [0, 1, 2].map(|i| Expr::input(&graph, Input::Q(i)));
        let values = outputs(&q, Expr::Param(2.5, "K".into()));
        let recorded = Recorded {
            outputs: values.iter().map(|e| e.id_in(&graph)).collect(),
            output_names: (0..values.len()).map(|k| format!("out{k}")).collect(),
            graph,
        };
        (render(&recorded).outputs, render_fused(&recorded).outputs)
    }

    #[test]
    fn sums_with_an_inline_product_are_fused_with_the_constant_second() {
        let (plain, fused) = rendered(|[a, b, c], k| {
            vec![
                a.clone() + b.clone() * c.clone(),
                a.clone() - k.clone() * b.clone(),
                c.clone() * a.clone() - b.clone(),
            ]
        });
        assert_eq!(
            plain,
            [
                "q[0] + q[1] * q[2]",
                "q[0] - q[1] * K",
                "q[0] * q[2] - q[1]"
            ]
        );
        assert_eq!(
            fused,
            [
                "__F::mul_add(q[1], q[2], q[0])",
                "__F::mul_add_constant(-q[1], K, q[0])",
                "__F::mul_add(q[0], q[2], -q[1])",
            ]
        );
    }

    /// A constant addend, a product of which other values make use, and a sum without a
    /// product stay as they are.
    #[test]
    fn constant_addends_shared_products_and_plain_sums_are_not_fused() {
        let (plain, fused) = rendered(|[a, b, c], _| {
            let shared = a.clone() * b.clone();
            vec![
                b.clone() * c.clone() + Expr::Const(3.0),
                shared.clone() + c.clone(),
                shared - c.clone(),
                a.clone() + b.clone(),
            ]
        });
        assert_eq!(plain, fused);
        assert_eq!(fused[0], "q[1] * q[2] + 3.0");
        assert!(!fused[1].contains("mul_add"), "{}", fused[1]);
    }
}
