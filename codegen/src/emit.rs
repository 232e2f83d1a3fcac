//! A rendered body as Rust tokens for one scalar type: the constants, the `let` statements
//! (in blocks, for long bodies) and the trigonometry through `Real`, so that the same body
//! serves `f64`, `f32` and `Lanes` (which also passes some values through memory:
//! [`vector_trees`](crate::vector_trees)).

use crate::render::{Body, Statement};
use crate::tokens::parse;
use proc_macro2::TokenStream;
use quote::{format_ident, quote};

/// The scalar type a body is emitted for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scalar {
    F64,
    F32,
    /// `Lanes<L>`, `L` the emitted function's const parameter; constants stay `f64`.
    Lanes,
}

impl Scalar {
    /// The type of values that depend on the state.
    pub fn ty(self, p: &TokenStream) -> TokenStream {
        match self {
            Scalar::F64 => quote! { #p::f64 },
            Scalar::F32 => quote! { #p::f32 },
            Scalar::Lanes => quote! { #p::Lanes<L> },
        }
    }

    /// The type of the robot's named constants.
    fn constant(self, p: &TokenStream) -> TokenStream {
        match self {
            Scalar::F32 => quote! { #p::f32 },
            Scalar::F64 | Scalar::Lanes => quote! { #p::f64 },
        }
    }
}

/// At most this many `let`s in one block. Each `let` opens a scope nested in the previous one,
/// and rustc's debug-info builder recurses once per level: tens of thousands of them overflow
/// its stack in a debug build. Longer bodies are cut into blocks that hand on, as a tuple, the
/// values later code uses, so the nesting stays near this depth plus the number of blocks.
/// (Larger than any body of the robots in robots/, whose code keeps its plain shape. A batch
/// body's re-bindings through memory come on top, a few more per block.)
const STATEMENTS_PER_BLOCK: usize = 512;

/// The identifiers in a piece of emitted source text.
fn identifiers(text: &str) -> impl Iterator<Item = &str> {
    text.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
        .filter(|word| word.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_'))
}

/// One statement as tokens; `real` is `<type as Real>`.
fn statement_tokens(statement: &Statement, real: &TokenStream) -> TokenStream {
    let binding = |name: &Option<String>| match name {
        Some(name) => format_ident!("{name}"),
        None => format_ident!("_"),
    };
    match statement {
        Statement::Let { name, value } => {
            let (name, value) = (format_ident!("{name}"), parse(value));
            quote! { let #name = #value; }
        }
        Statement::SinCos { sin, cos, argument } => {
            let (s, c, x) = (
                format_ident!("{sin}"),
                format_ident!("{cos}"),
                parse(argument),
            );
            quote! { let (#s, #c) = #real::sin_cos(#x); }
        }
        Statement::Trig {
            name,
            cosine,
            argument,
        } => {
            let (name, x) = (format_ident!("{name}"), parse(argument));
            let f = if *cosine {
                format_ident!("cos")
            } else {
                format_ident!("sin")
            };
            quote! { let #name = #real::#f(#x); }
        }
        Statement::Tanh { name, argument } => {
            let (name, x) = (format_ident!("{name}"), parse(argument));
            quote! { let #name = #real::tanh(#x); }
        }
        Statement::SinCosAll {
            sines,
            cosines,
            arguments,
        } => {
            let s = sines.iter().map(binding);
            let c = cosines.iter().map(binding);
            let x = arguments.iter().map(|a| parse(a));
            quote! { let ([#(#s),*], [#(#c),*]) = #real::sin_cos_array([#(#x),*]); }
        }
    }
}

/// The named constants and `let` statements of a body for `scalar`, as tokens, in blocks of
/// at most [`STATEMENTS_PER_BLOCK`]; for `Lanes`, the values that
/// [`vector_trees::choose`](crate::vector_trees::choose) picks re-bound through memory after
/// their statements.
pub(crate) fn statements(body: &Body, krate: &TokenStream, scalar: Scalar) -> TokenStream {
    let p = quote! { #krate::__private };
    let (ty, constant) = (scalar.ty(&p), scalar.constant(&p));
    let real = quote! { <#ty as #p::Real> };
    let constants = body.constants.iter().map(|(name, value)| {
        let (name, value) = (format_ident!("{name}"), parse(&format!("{value:?}")));
        quote! { const #name: #constant = #value; }
    });
    let chunks: Vec<&[Statement]> = body.statements.chunks(STATEMENTS_PER_BLOCK).collect();
    // Backwards: which names the code after each block reads.
    let mut read_later: std::collections::HashSet<&str> =
        body.outputs.iter().flat_map(|o| identifiers(o)).collect();
    let mut blocks = Vec::with_capacity(chunks.len());
    // Batches only: f64 and f32 code is not vectorised across states, and `through_memory`
    // is the identity for them.
    let through_memory = match scalar {
        Scalar::Lanes => crate::vector_trees::choose(body),
        Scalar::F64 | Scalar::F32 => Default::default(),
    };
    for (k, chunk) in chunks.iter().enumerate().rev() {
        let lets: Vec<TokenStream> = chunk
            .iter()
            .map(|s| {
                let through = s
                    .binds_and_reads()
                    .0
                    .into_iter()
                    .filter(|name| through_memory.contains(*name))
                    .map(|name| format_ident!("{name}"));
                let statement = statement_tokens(s, &real);
                quote! { #statement #(let #through = #real::through_memory(#through);)* }
            })
            .collect();
        let block = if k + 1 == chunks.len() {
            quote! { #(#lets)* }
        } else {
            let handed_on: Vec<proc_macro2::Ident> = chunk
                .iter()
                .flat_map(|s| s.binds_and_reads().0)
                .filter(|name| read_later.contains(name))
                .map(|name| format_ident!("{name}"))
                .collect();
            quote! { let (#(#handed_on,)*) = { #(#lets)* (#(#handed_on,)*) }; }
        };
        for statement in chunk.iter() {
            read_later.extend(
                statement
                    .binds_and_reads()
                    .1
                    .into_iter()
                    .flat_map(identifiers),
            );
        }
        blocks.push(block);
    }
    blocks.reverse();
    quote! { #(#constants)* #(#blocks)* }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A body long enough for three blocks: angles, then a chain that grows two operations a
    /// statement and reads an angle now and then, so that values go through memory on both
    /// sides of the blocks' boundaries and are handed on between them.
    fn long_body() -> Body {
        let mut statements = vec![Statement::SinCosAll {
            sines: vec![Some("s1".into()), None],
            cosines: vec![Some("c1".into()), Some("c2".into())],
            arguments: vec!["q[0]".into(), "q[1]".into()],
        }];
        statements.push(Statement::Let {
            name: "v1".into(),
            value: "s1 * c2".into(),
        });
        for k in 1..1100 {
            let read = if k % 7 == 0 { "c1" } else { "qd[0]" };
            statements.push(Statement::Let {
                name: format!("v{}", k + 1),
                value: format!("v{k} * {read} + K"),
            });
        }
        Body {
            constants: vec![("K".into(), 0.5)],
            statements,
            outputs: vec!["v1100 - v1".into(), "v600".into()],
            inputs_used: [true; 5],
        }
    }

    /// Each value `vector_trees` chooses is re-bound through memory right after the statement
    /// that binds it, inside the same block, and removing the re-bindings leaves the f64 body
    /// (its type aside): the batch changes nothing else.
    #[test]
    fn a_batch_body_is_the_f64_body_with_values_re_bound_through_memory() {
        let krate = quote! { ::dh_dynamics };
        let body = long_body();
        let f64_text = statements(&body, &krate, Scalar::F64).to_string();
        let lanes_text = statements(&body, &krate, Scalar::Lanes).to_string();
        let chosen = crate::vector_trees::choose(&body);
        assert!(chosen.len() > 200, "{} values through memory", chosen.len());
        let p = quote! { #krate::__private };
        let real = quote! { <#p::Lanes<L> as #p::Real> };
        let mut stripped = lanes_text.clone();
        for statement in &body.statements {
            let names = statement.binds_and_reads().0;
            let names: Vec<_> = names.into_iter().filter(|n| chosen.contains(*n)).collect();
            if names.is_empty() {
                continue;
            }
            let bindings: Vec<String> = names
                .iter()
                .map(|n| {
                    let n = format_ident!("{n}");
                    quote! { let #n = #real::through_memory(#n); }.to_string()
                })
                .collect();
            let statement = statement_tokens(statement, &real).to_string();
            let together = format!("{statement} {}", bindings.join(" "));
            assert_eq!(lanes_text.matches(&together).count(), 1, "{together}");
            stripped = stripped.replacen(&together, &statement, 1);
        }
        assert!(!stripped.contains("through_memory"));
        let lanes = quote! { #p::Lanes<L> }.to_string();
        let f64 = quote! { #p::f64 }.to_string();
        assert_eq!(stripped.replace(&lanes, &f64), f64_text);
        // The trigonometry's `let (` and two blocks' hand-ons: the checks above crossed the
        // blocks' boundaries (c1, through memory, is read in all three).
        assert_eq!(f64_text.matches("let (").count(), 1 + 2);
    }
}
