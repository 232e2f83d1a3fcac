//! Where a batch body passes values through memory, so that the compiler vectorises all of it.
//!
//! A batch function is the one pass's straight-line code on [`Lanes`](dh_core::Lanes), and
//! LLVM's SLP vectoriser turns its lane-by-lane operations into SIMD instructions. It grows
//! each tree from a store up through the operands, and gives up (leaves the rest scalar, one
//! lane at a time, and pays shuffles to join it) at depth 12 (`-slp-recursion-max-depth`). The
//! stores of a straight-line body are few, its outputs', and a long chain of full-tensor terms
//! (the Panda's) goes far deeper, so much of such a batch would stay scalar.
//!
//! Passing a value through memory (`Real::through_memory`: for `Lanes` a `black_box` in a
//! cache-line aligned slot, nothing for `f64` and `f32`) ends a tree with a store and starts
//! the next at a load. [`choose`] sends a value through memory once the longest path of
//! operations back from it to an input, a constant or a value through memory is
//! [`MAX_DEPTH`] long. The values and their bits are unchanged; only the code's shape.

use crate::render::{Body, Statement};
use std::collections::{HashMap, HashSet};

/// The path length at which a value goes through memory. A heuristic, not a bound: a tree
/// then reaches at most `MAX_DEPTH - 1` plus its root expression's operations, and rendered
/// expressions are mostly 1 to 4 deep (a single-use value is inlined, so one can be deeper);
/// and a value shared by several trees counts in each. The figure was chosen by measuring the
/// batches' compiled copies for a range of it (BENCHMARKS.md's findings) and taking one inside
/// the range where every copy vectorised whole.
pub const MAX_DEPTH: usize = 9;

/// The names of `body`'s values to pass through memory: every sine and cosine (the kernel's
/// own operations would lengthen every path through them), and each value whose longest path
/// of operations back to an input, a constant or a value through memory is [`MAX_DEPTH`] or
/// more.
pub fn choose(body: &Body) -> HashSet<String> {
    let mut chosen = HashSet::new();
    // Operations since the last value through memory, of each name bound so far.
    let mut depth: HashMap<String, usize> = HashMap::new();
    for statement in &body.statements {
        match statement {
            Statement::Let { name, value } => {
                // Rendered by this crate, so syn parses it; were it not Rust, rustc would
                // refuse the emitted code anyway, and here it counts as a leaf.
                let d =
                    syn::parse_str::<syn::Expr>(value).map_or(0, |e| expression_depth(&e, &depth));
                let through = d >= MAX_DEPTH;
                if through {
                    chosen.insert(name.clone());
                }
                depth.insert(name.clone(), if through { 0 } else { d });
            }
            // Sines and cosines never enter `depth`: as leaves, they count 0.
            trigonometry => chosen.extend(
                trigonometry
                    .binds_and_reads()
                    .0
                    .into_iter()
                    .map(str::to_owned),
            ),
        }
    }
    chosen
}

/// The longest path of operations from `e`'s leaves (literals, inputs, constants, values
/// through memory) to its result. A `__F::mul_add(x, y, c)` counts as the multiplication and
/// the addition it is in an unfused copy (a negated operand is part of it, not a level of its
/// own), so fused text is cut where the plain text would be.
fn expression_depth(e: &syn::Expr, depth: &HashMap<String, usize>) -> usize {
    let unnegated = |e: &syn::Expr| -> usize {
        match e {
            syn::Expr::Unary(u) if matches!(u.op, syn::UnOp::Neg(_)) => {
                expression_depth(&u.expr, depth)
            }
            e => expression_depth(e, depth),
        }
    };
    match e {
        syn::Expr::Call(call) if is_mul_add(&call.func) && call.args.len() == 3 => {
            let d: Vec<usize> = call.args.iter().map(unnegated).collect();
            (2 + d[0].max(d[1])).max(1 + d[2])
        }
        syn::Expr::Binary(b) => {
            1 + expression_depth(&b.left, depth).max(expression_depth(&b.right, depth))
        }
        syn::Expr::Unary(u) => 1 + expression_depth(&u.expr, depth),
        syn::Expr::Paren(p) => expression_depth(&p.expr, depth),
        syn::Expr::Group(g) => expression_depth(&g.expr, depth),
        syn::Expr::Path(p) => p
            .path
            .get_ident()
            .and_then(|name| depth.get(&name.to_string()))
            .copied()
            .unwrap_or(0),
        // Literals, `qd[i]` and the like: leaves.
        _ => 0,
    }
}

/// Whether a call's function is `__F::mul_add` or `__F::mul_add_constant`.
fn is_mul_add(function: &syn::Expr) -> bool {
    match function {
        syn::Expr::Path(p) => p
            .path
            .segments
            .last()
            .is_some_and(|s| s.ident == "mul_add" || s.ident == "mul_add_constant"),
        _ => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn body(statements: &[(&str, &str)], outputs: &[&str]) -> Body {
        Body {
            constants: Vec::new(),
            statements: statements
                .iter()
                .map(|(name, value)| Statement::Let {
                    name: (*name).into(),
                    value: (*value).into(),
                })
                .collect(),
            outputs: outputs.iter().map(|o| (*o).into()).collect(),
            inputs_used: [true; 5],
        }
    }

    /// A chain `v1 = q[0] * 2.0`, `v(k+1) = v(k) * q[1] + q[2]` gains two operations a
    /// statement: v5 is 9 deep and goes through memory, and after it every fifth value (2, 4,
    /// 6, 8, then 10 >= 9).
    #[test]
    fn a_long_chain_is_cut_where_it_reaches_max_depth() {
        let mut statements = vec![("v1".to_owned(), "q[0] * 2.0".to_owned())];
        for k in 1..40 {
            statements.push((format!("v{}", k + 1), format!("v{k} * q[1] + q[2]")));
        }
        let pairs: Vec<(&str, &str)> = statements
            .iter()
            .map(|(n, v)| (n.as_str(), v.as_str()))
            .collect();
        let chosen = choose(&body(&pairs, &["v40 - q[3]"]));
        let expected: HashSet<String> = [5, 10, 15, 20, 25, 30, 35, 40]
            .map(|k| format!("v{k}"))
            .into();
        assert_eq!(chosen, expected);
    }

    /// The same chain as above written with fused multiply-adds, a negated factor and a
    /// negated addend among them: cut at the same values.
    #[test]
    fn fused_text_is_cut_where_the_plain_text_is() {
        let mut plain = vec![("v1".to_owned(), "q[0] * 2.0".to_owned())];
        let mut fused = plain.clone();
        for k in 1..40 {
            let v = format!("v{}", k + 1);
            let (p, f) = match k % 3 {
                0 => (
                    format!("v{k} * q[1] + q[2]"),
                    format!("__F::mul_add(v{k}, q[1], q[2])"),
                ),
                1 => (
                    format!("q[2] - v{k} * q[1]"),
                    format!("__F::mul_add(-v{k}, q[1], q[2])"),
                ),
                _ => (
                    format!("v{k} * K - q[2]"),
                    format!("__F::mul_add_constant(v{k}, K, -q[2])"),
                ),
            };
            plain.push((v.clone(), p));
            fused.push((v, f));
        }
        let chosen = |statements: &[(String, String)]| {
            let pairs: Vec<(&str, &str)> = statements
                .iter()
                .map(|(n, v)| (n.as_str(), v.as_str()))
                .collect();
            choose(&body(&pairs, &["v40 - q[3]"]))
        };
        assert_eq!(chosen(&fused), chosen(&plain));
        assert_eq!(chosen(&plain).len(), 8);
    }

    #[test]
    fn trigonometry_goes_through_memory_and_depth_follows_the_expression() {
        let b = Body {
            statements: vec![
                Statement::SinCos {
                    sin: "s1".into(),
                    cos: "c1".into(),
                    argument: "q[0]".into(),
                },
                // 7 deep: not yet.
                Statement::Let {
                    name: "a".into(),
                    value: "(((s1 * c1 + s1) * c1 + s1) * c1 + s1) * c1".into(),
                },
                // The longer side counts, the shorter does not: 8 by `a * a`, 9 by the sum,
                // 10 by the negation. c is 8, by `+ a`.
                Statement::Let {
                    name: "b".into(),
                    value: "-(a * a + (c1 - s1))".into(),
                },
                Statement::Let {
                    name: "c".into(),
                    value: "b * 3.0 + a".into(),
                },
            ],
            ..body(&[], &["c"])
        };
        let chosen = choose(&b);
        let expected: HashSet<String> = ["s1", "c1", "b"].map(str::to_owned).into();
        assert_eq!(chosen, expected);
    }
}
