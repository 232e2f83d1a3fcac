//! `base_wrench_regressor`: the base wrench as a linear function of the base parameters, the
//! combinations of inertial parameters that the sensor sees (`dh_model::base_parameters`).
//! Its columns are those of the full regressor at the kept parameters, recorded on one graph
//! so that the kinematics are computed once for all of them.

use crate::emit::{statements, Scalar};
use crate::record::{OpCount, Recorded, JOINT_SPACE_MAX_DOF};
use crate::render::render;
use crate::symbolic::{Expr, Graph, Input};
use crate::tokens::parse;
use dh_core::inertia::PARAMETERS;
use dh_model::base_parameters::{base_parameters, full_parameters, BaseParameters};
use dh_model::{link_regressors, Chain, Robot};
use proc_macro2::{Literal, TokenStream};
use quote::quote;

/// Robots with more joints get no generated regressor: finding the base parameters stacks a
/// regressor with ten columns per link over many states, which grows with the square of the
/// DOF (the runtime model's `dh_model::base_parameters` still serves them).
pub const BASE_REGRESSOR_MAX_DOF: usize = JOINT_SPACE_MAX_DOF;

/// The regressor's columns for the kept full parameters, column by column (six rows each).
pub fn record_base_regressor(chain: &Chain, kept: &[usize]) -> Recorded {
    let graph = Graph::new();
    let n = chain.dof();
    let inputs = |make: fn(usize) -> Input| -> Vec<Expr> {
        (0..n).map(|i| Expr::input(&graph, make(i))).collect()
    };
    let (q, qd, qdd) = (inputs(Input::Q), inputs(Input::Qd), inputs(Input::Qdd));
    let blocks = link_regressors(chain, &q, &qd, &qdd);
    let mut outputs = Vec::new();
    let mut output_names = Vec::new();
    for (j, &k) in kept.iter().enumerate() {
        for (r, row) in blocks[k / PARAMETERS].iter().enumerate() {
            outputs.push(row[k % PARAMETERS].id_in(&graph));
            output_names.push(format!("y{}_{}", r + 1, j + 1));
        }
    }
    Recorded {
        graph,
        outputs,
        output_names,
    }
}

/// The robot's base parameters and the regressor's cost, when it is generated.
pub fn analyse(robot: &Robot) -> Option<(BaseParameters, OpCount)> {
    if robot.dof() > BASE_REGRESSOR_MAX_DOF {
        return None;
    }
    let base = base_parameters(robot);
    let chain = Chain::without_regrouping(robot);
    let count = record_base_regressor(&chain, &base.kept()).count();
    Some((base, count))
}

/// `BASE_PARAMETERS`, `BASE_PARAMETER_NAMES`, `base_parameters()` and
/// `base_wrench_regressor(q, qd, qdd)`, with the table of what each base parameter combines.
pub fn emit_base_regressor(
    robot: &Robot,
    krate: &TokenStream,
) -> Option<(TokenStream, OpCount, usize)> {
    if robot.dof() > BASE_REGRESSOR_MAX_DOF {
        return None;
    }
    let p = quote! { #krate::__private };
    let base = base_parameters(robot);
    let chain = Chain::without_regrouping(robot);
    let recorded = record_base_regressor(&chain, &base.kept());
    let counts = recorded.count();
    let body = render(&recorded);
    let lets = statements(&body, krate, Scalar::F64);
    let outputs: Vec<TokenStream> = body.outputs.iter().map(|o| parse(o)).collect();
    let columns = outputs.chunks(6).map(|column| quote! { [#(#column),*] });
    let n = Literal::usize_unsuffixed(robot.dof());
    let count = Literal::usize_unsuffixed(base.len());
    let [q, qd, qdd] = body.inputs_used[..3]
        .iter()
        .zip(["q", "qd", "qdd"])
        .map(|(used, name)| {
            let name = if *used {
                name.to_owned()
            } else {
                format!("_{name}")
            };
            proc_macro2::Ident::new(&name, proc_macro2::Span::call_site())
        })
        .collect::<Vec<_>>()
        .try_into()
        .unwrap_or_else(|_| unreachable!("three state inputs"));
    let formulas = base.formulas();
    let values = base
        .values(&full_parameters(&chain))
        .into_iter()
        .map(Literal::f64_unsuffixed);
    let unseen: Vec<String> = base
        .unseen
        .iter()
        .map(|&k| dh_model::base_parameters::full_name(k))
        .collect();
    let mut doc = vec![
        " The base wrench as `Y * beta`: the regressor `Y` (6 x BASE_PARAMETERS, rows fx, fy, fz,"
            .to_owned(),
        " mx, my, mz in {S}) at this state, times the base parameters `beta` (`base_parameters()`"
            .to_owned(),
        " for the file's values). Identification fits `beta` to sensor readings.".to_owned(),
        String::new(),
        format!(" Cost: {counts}."),
        String::new(),
        " Each base parameter combines inertial parameters about the joint frames of the"
            .to_owned(),
        " recursion (`M<i>` mass, `MX<i>` m c_x, `XX<i>` J_xx about the frame's origin; body 0 is"
            .to_owned(),
        " the base link):".to_owned(),
        String::new(),
    ];
    doc.extend(
        formulas
            .iter()
            .enumerate()
            .map(|(j, f)| format!(" - `beta[{j}]` = {f}")),
    );
    doc.push(String::new());
    doc.push(format!(
        " Not seen by the sensor at all: {}.",
        if unseen.is_empty() {
            "none".to_owned()
        } else {
            unseen.join(", ")
        }
    ));
    let doc = doc.iter().map(|line| quote! { #[doc = #line] });
    let tokens = quote! {
        /// Number of base parameters: the combinations of inertial parameters that the base
        /// sensor sees (`base_wrench_regressor`).
        pub const BASE_PARAMETERS: #p::usize = #count;
        /// What each base parameter is, as a combination of the inertial parameters (see
        /// `base_wrench_regressor`).
        pub const BASE_PARAMETER_NAMES: [&'static #p::str; #count] = [#(#formulas),*];
        /// The base parameters of the robot file.
        #[must_use]
        pub const fn base_parameters() -> [#p::f64; #count] {
            [#(#values),*]
        }
        #(#doc)*
        #[inline]
        #[must_use]
        pub fn base_wrench_regressor(#q: &[#p::f64; #n], #qd: &[#p::f64; #n], #qdd: &[#p::f64; #n]) -> #p::SMatrix<#p::f64, 6, #count> {
            #lets
            #p::SMatrix::from_array_storage(#p::ArrayStorage([#(#columns),*]))
        }
    };
    Some((tokens, counts, base.len()))
}
