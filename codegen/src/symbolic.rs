//! Symbolic scalars. Every operation is simplified as it is recorded (constant folding,
//! 0*x, 1*x, x+0, -(-x), sign normalisation) and hash-consed into one [`Graph`], so a
//! subexpression that the recursion builds twice exists once.

use dh_model::Scalar;
use std::cell::RefCell;
use std::collections::HashMap;
use std::fmt;
use std::ops::{Add, AddAssign, Mul, MulAssign, Neg, Sub, SubAssign};
use std::rc::Rc;

pub type Id = u32;

/// A run-time input of a generated function.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Input {
    Q(usize),
    Qd(usize),
    Qdd(usize),
    /// One of the payload's ten inertial parameters about {N} (`Payload::parameters`).
    Payload(usize),
    /// A joint torque (N*m; force in N for a prismatic joint), for forward dynamics.
    Tau(usize),
}

impl Input {
    /// Which argument of a generated function holds this input.
    pub fn argument(self) -> usize {
        match self {
            Input::Q(_) => 0,
            Input::Qd(_) => 1,
            Input::Qdd(_) => 2,
            Input::Payload(_) => 3,
            Input::Tau(_) => 4,
        }
    }
}

/// One node; children always have smaller ids, so id order is a topological order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Op {
    /// The bits of a finite f64.
    Const(u64),
    /// A named constant of the model (an inertial parameter): index into the parameters.
    Param(u32),
    /// The negated value of a negative named constant: what sign normalisation multiplies by.
    NegParam(u32),
    Input(Input),
    Add(Id, Id),
    Sub(Id, Id),
    Mul(Id, Id),
    Div(Id, Id),
    Neg(Id),
    Sin(Id),
    Cos(Id),
    Tanh(Id),
}

#[derive(Default, Debug)]
pub struct Graph {
    ops: Vec<Op>,
    names: Vec<Option<String>>,
    index: HashMap<Op, Id>,
    /// Named constants: name and value.
    params: Vec<(String, f64)>,
}

impl Graph {
    pub fn new() -> Rc<RefCell<Graph>> {
        Rc::new(RefCell::new(Graph::default()))
    }

    pub fn op(&self, id: Id) -> Op {
        self.ops[id as usize]
    }

    pub fn name(&self, id: Id) -> Option<&str> {
        self.names[id as usize].as_deref()
    }

    pub fn len(&self) -> usize {
        self.ops.len()
    }

    pub fn is_empty(&self) -> bool {
        self.ops.is_empty()
    }

    fn intern(&mut self, op: Op) -> Id {
        if let Some(&id) = self.index.get(&op) {
            return id;
        }
        let id = Id::try_from(self.ops.len()).expect("expression graph larger than u32 ids");
        self.ops.push(op);
        self.names.push(None);
        self.index.insert(op, id);
        id
    }

    pub fn constant(&mut self, value: f64) -> Id {
        // -0.0 and 0.0 are one constant: nothing downstream distinguishes them.
        let value = if value == 0.0 { 0.0 } else { value };
        self.intern(Op::Const(value.to_bits()))
    }

    pub fn input(&mut self, input: Input) -> Id {
        self.intern(Op::Input(input))
    }

    /// A named constant. A name already taken by another value gets a suffix (`_2`), so a
    /// name always stands for one value.
    pub fn parameter(&mut self, value: f64, name: &str) -> Id {
        let bits = value.to_bits();
        let mut candidate = name.to_owned();
        let mut k = 1;
        let index = loop {
            match self.params.iter().position(|(n, _)| *n == candidate) {
                Some(i) if self.params[i].1.to_bits() == bits => break i,
                Some(_) => {
                    k += 1;
                    candidate = format!("{name}_{k}");
                }
                None => {
                    self.params.push((candidate, value));
                    break self.params.len() - 1;
                }
            }
        };
        self.intern(Op::Param(index as u32))
    }

    /// Name and value of a named constant.
    pub fn param(&self, index: u32) -> (&str, f64) {
        let (name, value) = &self.params[index as usize];
        (name, *value)
    }

    /// The value of a constant or a named constant: both fold with other known values.
    fn value(&self, id: Id) -> Option<f64> {
        match self.op(id) {
            Op::Const(bits) => Some(f64::from_bits(bits)),
            Op::Param(i) => Some(self.params[i as usize].1),
            Op::NegParam(i) => Some(-self.params[i as usize].1),
            _ => None,
        }
    }

    /// For a negative constant or named constant, its magnitude as a node: products are
    /// normalised to `-(|c| x)`, so that `c x` and `-c x` share one product.
    fn magnitude_of_negative(&mut self, id: Id) -> Option<Id> {
        match self.op(id) {
            Op::Const(bits) if f64::from_bits(bits) < 0.0 => {
                Some(self.constant(-f64::from_bits(bits)))
            }
            Op::Param(i) if self.params[i as usize].1 < 0.0 => Some(self.intern(Op::NegParam(i))),
            _ => None,
        }
    }

    fn negated(&self, id: Id) -> Option<Id> {
        match self.op(id) {
            Op::Neg(x) => Some(x),
            _ => None,
        }
    }

    pub fn add(&mut self, a: Id, b: Id) -> Id {
        match (self.value(a), self.value(b)) {
            (Some(x), Some(y)) => return self.constant(x + y),
            (Some(0.0), _) => return b,
            (_, Some(0.0)) => return a,
            _ => {}
        }
        if let Some(y) = self.negated(b) {
            return self.sub(a, y);
        }
        if let Some(x) = self.negated(a) {
            return self.sub(b, x);
        }
        self.intern(Op::Add(a.min(b), a.max(b)))
    }

    pub fn sub(&mut self, a: Id, b: Id) -> Id {
        match (self.value(a), self.value(b)) {
            (Some(x), Some(y)) => return self.constant(x - y),
            (_, Some(0.0)) => return a,
            (Some(0.0), _) => return self.neg(b),
            _ => {}
        }
        if a == b {
            return self.constant(0.0);
        }
        if let Some(y) = self.negated(b) {
            return self.add(a, y);
        }
        if let Some(x) = self.negated(a) {
            // -x - b = -(x + b), exactly: IEEE rounding is symmetric in sign.
            let sum = self.add(x, b);
            return self.neg(sum);
        }
        self.intern(Op::Sub(a, b))
    }

    pub fn mul(&mut self, a: Id, b: Id) -> Id {
        match (self.value(a), self.value(b)) {
            (Some(x), Some(y)) => return self.constant(x * y),
            (Some(x), _) | (_, Some(x)) if x == 0.0 => return self.constant(0.0),
            (Some(1.0), _) => return b,
            (_, Some(1.0)) => return a,
            _ => {}
        }
        if let Some(positive) = self.magnitude_of_negative(a) {
            let product = self.mul(positive, b);
            return self.neg(product);
        }
        if let Some(positive) = self.magnitude_of_negative(b) {
            let product = self.mul(a, positive);
            return self.neg(product);
        }
        if let Some(x) = self.negated(a) {
            let product = self.mul(x, b);
            return self.neg(product);
        }
        if let Some(y) = self.negated(b) {
            let product = self.mul(a, y);
            return self.neg(product);
        }
        self.intern(Op::Mul(a.min(b), a.max(b)))
    }

    pub fn div(&mut self, a: Id, b: Id) -> Id {
        match (self.value(a), self.value(b)) {
            (Some(x), Some(y)) => return self.constant(x / y),
            (Some(0.0), _) => return self.constant(0.0),
            (_, Some(1.0)) => return a,
            _ => {}
        }
        if let Some(x) = self.negated(a) {
            let quotient = self.div(x, b);
            return self.neg(quotient);
        }
        self.intern(Op::Div(a, b))
    }

    pub fn neg(&mut self, a: Id) -> Id {
        match self.op(a) {
            Op::Const(bits) => self.constant(-f64::from_bits(bits)),
            Op::Param(i) | Op::NegParam(i) => {
                let v = self.value(a).unwrap_or(self.params[i as usize].1);
                self.constant(-v)
            }
            Op::Neg(x) => x,
            // -(x - y) = y - x exactly.
            Op::Sub(x, y) => self.sub(y, x),
            _ => self.intern(Op::Neg(a)),
        }
    }

    pub fn sin(&mut self, a: Id) -> Id {
        match self.value(a) {
            Some(x) => self.constant(x.sin()),
            None => self.intern(Op::Sin(a)),
        }
    }

    pub fn cos(&mut self, a: Id) -> Id {
        match self.value(a) {
            Some(x) => self.constant(x.cos()),
            None => self.intern(Op::Cos(a)),
        }
    }

    pub fn tanh(&mut self, a: Id) -> Id {
        match self.value(a) {
            Some(x) => self.constant(dh_core::Real::tanh(x)),
            None => self.intern(Op::Tanh(a)),
        }
    }

    /// Names a node for the generated code; the first name given wins.
    pub fn set_name(&mut self, id: Id, name: String) {
        if matches!(
            self.op(id),
            Op::Const(_) | Op::Param(_) | Op::NegParam(_) | Op::Input(_)
        ) {
            return;
        }
        let slot = &mut self.names[id as usize];
        if slot.is_none() {
            *slot = Some(name);
        }
    }

    /// Evaluates the nodes listed in `outputs` for the given inputs, in graph order, exactly as
    /// the emitted code's unfused (baseline) copy does (same operations, same association).
    pub fn evaluate(&self, outputs: &[Id], input: impl Fn(Input) -> f64) -> Vec<f64> {
        let needed = self.reachable(outputs);
        let mut values = vec![0.0; self.ops.len()];
        for id in 0..self.ops.len() {
            if !needed[id] {
                continue;
            }
            let v = |i: Id| values[i as usize];
            values[id] = match self.ops[id] {
                Op::Const(bits) => f64::from_bits(bits),
                Op::Param(i) => self.params[i as usize].1,
                Op::NegParam(i) => -self.params[i as usize].1,
                Op::Input(i) => input(i),
                Op::Add(a, b) => v(a) + v(b),
                Op::Sub(a, b) => v(a) - v(b),
                Op::Mul(a, b) => v(a) * v(b),
                Op::Div(a, b) => v(a) / v(b),
                Op::Neg(a) => -v(a),
                Op::Sin(a) => v(a).sin(),
                Op::Cos(a) => v(a).cos(),
                Op::Tanh(a) => dh_core::Real::tanh(v(a)),
            };
        }
        outputs.iter().map(|&o| values[o as usize]).collect()
    }

    /// Which nodes the outputs depend on (dead-code removal).
    pub fn reachable(&self, outputs: &[Id]) -> Vec<bool> {
        let mut needed = vec![false; self.ops.len()];
        for &o in outputs {
            needed[o as usize] = true;
        }
        for id in (0..self.ops.len()).rev() {
            if !needed[id] {
                continue;
            }
            match self.ops[id] {
                Op::Add(a, b) | Op::Sub(a, b) | Op::Mul(a, b) | Op::Div(a, b) => {
                    needed[a as usize] = true;
                    needed[b as usize] = true;
                }
                Op::Neg(a) | Op::Sin(a) | Op::Cos(a) | Op::Tanh(a) => needed[a as usize] = true,
                Op::Const(_) | Op::Param(_) | Op::NegParam(_) | Op::Input(_) => {}
            }
        }
        needed
    }
}

/// A symbolic scalar: a constant, a named constant (an inertial parameter, interned into a
/// graph when it meets a node), or a node of a shared graph.
#[derive(Clone)]
pub enum Expr {
    Const(f64),
    Param(f64, Rc<str>),
    Node(Rc<RefCell<Graph>>, Id),
}

impl Expr {
    pub fn input(graph: &Rc<RefCell<Graph>>, input: Input) -> Expr {
        let id = graph.borrow_mut().input(input);
        Expr::Node(graph.clone(), id)
    }

    /// The node id of this expression in `graph` (constants are interned on demand).
    pub fn id_in(&self, graph: &Rc<RefCell<Graph>>) -> Id {
        match self {
            Expr::Const(v) => graph.borrow_mut().constant(*v),
            Expr::Param(v, name) => graph.borrow_mut().parameter(*v, name),
            Expr::Node(g, id) => {
                assert!(Rc::ptr_eq(g, graph), "expression from another graph");
                *id
            }
        }
    }

    fn binary(
        self,
        other: Expr,
        fold: fn(f64, f64) -> f64,
        op: fn(&mut Graph, Id, Id) -> Id,
    ) -> Expr {
        let graph = match (&self, &other) {
            (Expr::Node(g, _), _) | (_, Expr::Node(g, _)) => g.clone(),
            _ => return Expr::Const(fold(self.known(), other.known())),
        };
        let (a, b) = (self.id_in(&graph), other.id_in(&graph));
        let id = op(&mut graph.borrow_mut(), a, b);
        Expr::Node(graph, id).simplified()
    }

    /// The value of a constant or a named constant (NaN for a node: never asked).
    fn known(&self) -> f64 {
        match self {
            Expr::Const(v) | Expr::Param(v, _) => *v,
            Expr::Node(..) => f64::NAN,
        }
    }

    fn unary(self, fold: fn(f64) -> f64, op: fn(&mut Graph, Id) -> Id) -> Expr {
        match self {
            Expr::Const(v) | Expr::Param(v, _) => Expr::Const(fold(v)),
            Expr::Node(graph, id) => {
                let result = op(&mut graph.borrow_mut(), id);
                Expr::Node(graph, result).simplified()
            }
        }
    }

    /// A node that folded to a constant becomes a plain constant again.
    fn simplified(self) -> Expr {
        match &self {
            Expr::Node(g, id) => match g.borrow().op(*id) {
                Op::Const(bits) => Expr::Const(f64::from_bits(bits)),
                _ => self.clone(),
            },
            Expr::Const(_) | Expr::Param(..) => self,
        }
    }
}

impl fmt::Debug for Expr {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Expr::Const(v) => write!(f, "{v}"),
            Expr::Param(v, name) => write!(f, "{name}={v}"),
            Expr::Node(g, id) => write!(f, "#{id}:{:?}", g.borrow().op(*id)),
        }
    }
}

impl PartialEq for Expr {
    fn eq(&self, other: &Self) -> bool {
        match (self, other) {
            (Expr::Const(a), Expr::Const(b)) => a == b,
            (Expr::Param(a, x), Expr::Param(b, y)) => a == b && x == y,
            (Expr::Node(g, a), Expr::Node(h, b)) => Rc::ptr_eq(g, h) && a == b,
            _ => false,
        }
    }
}

impl Add for Expr {
    type Output = Expr;
    fn add(self, other: Expr) -> Expr {
        self.binary(other, |a, b| a + b, Graph::add)
    }
}

impl Sub for Expr {
    type Output = Expr;
    fn sub(self, other: Expr) -> Expr {
        self.binary(other, |a, b| a - b, Graph::sub)
    }
}

impl Mul for Expr {
    type Output = Expr;
    fn mul(self, other: Expr) -> Expr {
        self.binary(other, |a, b| a * b, Graph::mul)
    }
}

impl std::ops::Div for Expr {
    type Output = Expr;
    fn div(self, other: Expr) -> Expr {
        self.binary(other, |a, b| a / b, Graph::div)
    }
}

impl Neg for Expr {
    type Output = Expr;
    fn neg(self) -> Expr {
        self.unary(|a| -a, Graph::neg)
    }
}

impl AddAssign for Expr {
    fn add_assign(&mut self, other: Expr) {
        *self = self.clone() + other;
    }
}

impl SubAssign for Expr {
    fn sub_assign(&mut self, other: Expr) {
        *self = self.clone() - other;
    }
}

impl MulAssign for Expr {
    fn mul_assign(&mut self, other: Expr) {
        *self = self.clone() * other;
    }
}

impl num_traits::Zero for Expr {
    fn zero() -> Self {
        Expr::Const(0.0)
    }
    fn is_zero(&self) -> bool {
        matches!(self, Expr::Const(v) if *v == 0.0)
    }
}

impl num_traits::One for Expr {
    fn one() -> Self {
        Expr::Const(1.0)
    }
}

impl Scalar for Expr {
    fn constant(value: f64) -> Self {
        Expr::Const(value)
    }

    /// Zero and +-1 stay plain constants, so that they fold away as before.
    fn parameter(value: f64, name: impl FnOnce() -> String) -> Self {
        if value == 0.0 || value.abs() == 1.0 || !value.is_finite() {
            Expr::Const(value)
        } else {
            Expr::Param(value, name().into())
        }
    }

    fn sin_cos(&self) -> (Self, Self) {
        (
            self.clone().unary(f64::sin, Graph::sin),
            self.clone().unary(f64::cos, Graph::cos),
        )
    }

    fn tanh(&self) -> Self {
        self.clone().unary(dh_core::Real::tanh, Graph::tanh)
    }

    fn named(self, name: impl FnOnce() -> String) -> Self {
        if let Expr::Node(graph, id) = &self {
            graph.borrow_mut().set_name(*id, name());
        }
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vars() -> (Rc<RefCell<Graph>>, Expr, Expr) {
        let g = Graph::new();
        let x = Expr::input(&g, Input::Q(0));
        let y = Expr::input(&g, Input::Q(1));
        (g, x, y)
    }

    #[test]
    fn folds_identities_and_constants() {
        let (_, x, _) = vars();
        let zero = Expr::Const(0.0);
        let one = Expr::Const(1.0);
        assert_eq!(zero.clone() * x.clone(), Expr::Const(0.0));
        assert_eq!(one.clone() * x.clone(), x);
        assert_eq!(x.clone() + zero.clone(), x);
        assert_eq!(-(-x.clone()), x);
        assert_eq!(Expr::Const(2.0) * Expr::Const(3.5), Expr::Const(7.0));
        assert_eq!(x.clone() - x.clone(), Expr::Const(0.0));
        assert_eq!(Expr::Const(-1.0) * x.clone(), -x.clone());
    }

    #[test]
    fn shares_common_subexpressions_and_commutes() {
        let (g, x, y) = vars();
        let a = x.clone() * y.clone();
        let b = y.clone() * x.clone();
        assert_eq!(a, b);
        let before = g.borrow().len();
        let _again = (x.clone() * y.clone()) + (y.clone() * x.clone());
        assert_eq!(g.borrow().len(), before + 1, "only the sum is new");
    }

    #[test]
    fn pushes_negations_into_subtractions() {
        let (g, x, y) = vars();
        let e = x.clone() + (-y.clone());
        let id = e.id_in(&g);
        assert!(matches!(g.borrow().op(id), Op::Sub(_, _)));
        let n = -(x.clone() - y.clone());
        let id = n.id_in(&g);
        let yid = y.id_in(&g);
        assert!(matches!(g.borrow().op(id), Op::Sub(a, _) if a == yid));
    }

    #[test]
    fn evaluates_like_f64() {
        let (g, x, y) = vars();
        let e = (x.clone() * y.clone() - Expr::Const(2.0) * x.clone())
            .sin_cos()
            .0
            + y.clone();
        let id = e.id_in(&g);
        let value = g
            .borrow()
            .evaluate(&[id], |i| if i == Input::Q(0) { 0.7 } else { -1.3 })[0];
        let expected = (0.7f64 * -1.3 - 2.0 * 0.7).sin() + -1.3;
        assert_eq!(value, expected);
    }

    #[test]
    fn named_constants_fold_like_constants_and_keep_their_names() {
        let (g, x, _) = vars();
        let m = Expr::parameter(2.5, || "M1".into());
        // With a constant they fold; zero and one never become names.
        assert_eq!(m.clone() * Expr::Const(2.0), Expr::Const(5.0));
        assert_eq!(Expr::parameter(1.0, || "ONE".into()), Expr::Const(1.0));
        let product = (m.clone() * x.clone()).id_in(&g);
        assert!(matches!(g.borrow().op(product), Op::Mul(..)));
        // A negative one is normalised like a negative constant: -(|c| x), sharing |c| x.
        let negative = Expr::parameter(-2.5, || "XY1".into()) * x.clone();
        let id = negative.id_in(&g);
        let Op::Neg(inner) = g.borrow().op(id) else {
            panic!("not normalised: {:?}", g.borrow().op(id))
        };
        assert!(matches!(g.borrow().op(inner), Op::Mul(..)));
        let value = g.borrow().evaluate(&[id, product], |_| 4.0);
        assert_eq!(value, vec![-10.0, 10.0]);
        // One name, one value: another value under a taken name gets a suffix.
        let other = g.borrow_mut().parameter(3.0, "M1");
        let Op::Param(i) = g.borrow().op(other) else {
            panic!()
        };
        assert_eq!(g.borrow().param(i), ("M1_2", 3.0));
    }
}
