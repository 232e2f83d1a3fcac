//! The expansion of `dh_robot!` for one robot, the driver over the API table: each generated
//! function recorded, rendered and emitted (`functions`, `variants`), the unit struct with its
//! doc comment (source, operation counts, a legend of the names), the `RobotDynamics` impl
//! and the rebuild tracking. Every path goes through the facade's `__private` module, so
//! nothing in the caller's scope can change what the code means.

use crate::api::{Function, Kind, Output};
use crate::base_regressor::emit_base_regressor;
use crate::emitter::Emitter;
use crate::functions::emit_function;
use crate::record::{generated_functions, record, OpCount, Recorded};
use crate::render::{render, render_fused, Body};
use crate::variants::{emit_variant, has_variants, Variants};
use dh_model::{Chain, Robot};
use proc_macro2::{Literal, TokenStream};
use quote::quote;

/// Where the robot file came from, for the doc comment and for cargo's rebuild tracking.
pub struct Source<'a> {
    /// As written in the macro call.
    pub display_path: &'a str,
    /// Which file that was, for the doc comment (the calling crate's own, or bundled).
    pub origin: &'a str,
    /// Absolute paths to `include_bytes!`, so editing a file triggers a rebuild: the robot
    /// file, and the URDF it refers to.
    pub track: &'a [String],
}

/// What the names in generated code stand for, for the doc comment.
const LEGEND: &[&str] = &[
    "Names in the generated code (joint frames {i} of the modified D-H chain, values in frame {i}):",
    "`s<i>`, `c<i>`: sine and cosine of joint i's angle (with its offset);",
    "`d<i>`: a prismatic joint's offset plus q;",
    "`wp<i>`: the angular velocity of link i-1 in frame {i}; `w<i>`, `wd<i>`: link i's angular",
    "velocity and acceleration; `vd<i>`: the acceleration of {i}'s origin, gravity included;",
    "`wxx<i>` ... `wyz<i>`: products of w's components; `u<i>_<rc>`: the entries of",
    "skew(wd) + skew(w)^2; `fi<i>`, `ni<i>`: link i's inertial force and moment;",
    "`fc<i>`: the force of link i+1 in frame {i}; `f<i>`, `n<i>`: the force and moment link i",
    "receives from its parent; `f01`: link 1's force in {0}; `r<i>_<rc>`, `o<i>`: the rotation",
    "and origin of link frame {i} in {0} (kinematics); `<name>_p<k>`: the k-th shared part of",
    "`<name>`; `_<k>` after a name tells apart two values of the same name; `pl[k]`: the",
    "payload's ten parameters about {N} (`Payload::parameters`); `y<r>_<k>`: the payload",
    "regressor's entries. In `base_momentum` (the weightless base wrench of an acceleration",
    "`qd` from rest, negated), `wd<i>` and `vd<i>` hold link i's angular velocity and its",
    "origin's velocity, and `fi<i>`, `ni<i>` its momentum. `rotation<i>_<rc>`, `origin<i>_<x>`:",
    "link frame {i} in {S} (without `<i>`: the flange); `j<r>_<k>`: the flange Jacobian's entry",
    "of row r and joint k; in `flange_jacobian_dot_qd`, `wd<i>` and `vd<i>` are without gravity.",
    "Constants: `M<i>` is link i's mass, `MX<i>`, `MY<i>`, `MZ<i>` its first moment (mass times",
    "centre of mass) and `XX<i>` ... `ZZ<i>` its inertia about the origin of frame {i} (Khalil's",
    "notation; link 0 is the base), from the file's mass, centre of mass and inertia by the",
    "parallel-axis theorem, after regrouping: the part of each revolute link that its own joint",
    "does not turn (mass, MZ, and XX + YY shares) is moved to the link before it, exactly.",
    "`ZZ_YY<i>` is ZZ<i> - YY<i>, and so on. The other numbers are the file's values (lengths in",
    "m) and products of them with gravity.",
];

/// One generated function, recorded and rendered.
struct Generated {
    function: Function,
    body: Body,
    counts: OpCount,
}

/// The function whose result starts with `function`'s, with the same arguments and cost, that
/// `function` then calls instead of repeating its body: the base wrench and the one pass (the
/// wrench needs every link's force and moment anyway, so the torques come for free and the
/// compiler drops them).
fn part_of(function: Function, generated: &[Generated]) -> Option<Function> {
    if function.row.output != Output::Wrench {
        return None;
    }
    let counts = generated.iter().find(|g| g.function == function)?.counts;
    generated
        .iter()
        .find(|whole| {
            whole.function.row.output == Output::WrenchAndTorques
                && whole.function.payload == function.payload
                && whole.function.row.inputs == function.row.inputs
                && whole.counts == counts
        })
        .map(|whole| whole.function)
}

/// The whole expansion of `dh_robot!` for one robot. `krate` is the path to the facade crate
/// (`$crate` when called through the facade's macro).
pub fn generate(
    robot: &Robot,
    source: &Source,
    variants: Variants,
    krate: &TokenStream,
) -> TokenStream {
    let generated = record_and_render(robot);
    let mut e = Emitter::new(krate, &robot.type_name, Some(robot.dof()));
    e.robot = Some(robot);
    let mut functions = emit_functions(&mut e, &generated, variants);
    let mut docs = type_doc(robot, source, &generated);
    if let Some((tokens, counts, count)) = emit_base_regressor(robot, krate) {
        docs.push(format!(
            "- `base_wrench_regressor` ({count} base parameters): {counts}"
        ));
        functions.push(tokens);
    }
    docs.push(String::new());
    docs.extend(LEGEND.iter().map(|line| (*line).to_owned()));
    let methods = generated
        .iter()
        .map(|g| e.trait_method(g.function, None))
        .collect();
    // What a larger robot leaves out, the trait's defaults compute.
    debug_assert!(
        Function::all().all(|f| f.row.has_default || generated.iter().any(|g| g.function == f))
    );
    let items = TypeItems {
        docs,
        functions,
        methods,
    };
    robot_type(&e, robot, source, &items)
}

/// Every function the robot has, recorded and rendered.
fn record_and_render(robot: &Robot) -> Vec<Generated> {
    let chain = Chain::new(robot);
    generated_functions(robot)
        .map(|function| {
            let recorded = record(robot, &chain, function);
            let counts = recorded.count();
            let body = render_for(function, &recorded);
            Generated {
                function,
                body,
                counts,
            }
        })
        .collect()
}

/// Each function's method (and its variants' copies), with its body emitted into `e`.
fn emit_functions(
    e: &mut Emitter,
    generated: &[Generated],
    variants: Variants,
) -> Vec<TokenStream> {
    let mut functions = Vec::new();
    for g in generated {
        let part_of = part_of(g.function, generated);
        functions.push(emit_function(e, g.function, &g.body, &g.counts, part_of));
        if has_variants(g.function) {
            for scalar in variants.scalars() {
                functions.push(emit_variant(e, g.function, &g.body, scalar, part_of));
            }
        }
    }
    functions
}

/// What goes into the robot's type: its doc lines, its methods, its trait methods.
struct TypeItems {
    docs: Vec<String>,
    functions: Vec<TokenStream>,
    methods: Vec<TokenStream>,
}

/// The unit struct with its doc, constants and methods, the bodies, the `RobotDynamics`
/// impl, and the rebuild tracking.
fn robot_type(e: &Emitter, robot: &Robot, source: &Source, items: &TypeItems) -> TokenStream {
    let TypeItems {
        docs,
        functions,
        methods,
    } = items;
    let p = &e.p;
    let type_name = quote::format_ident!("{}", robot.type_name);
    let joint_names = robot.joints.iter().map(|j| j.name.as_str());
    let name = &robot.name;
    let total_mass = Literal::f64_unsuffixed(robot.total_mass());
    let n = &e.n;
    let track = source
        .track
        .iter()
        .map(|path| quote! { const _: &[u8] = #p::include_bytes!(#path); });
    // A leading space, as `/// text` would have.
    let doc_lines = docs.iter().map(|line| {
        let line = format!(" {line}");
        quote! { #[doc = #line] }
    });
    let bodies = &e.bodies;
    quote! {
        #(#doc_lines)*
        #[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
        pub struct #type_name;

        #[allow(clippy::all, clippy::pedantic, clippy::nursery, unused_parens)]
        impl #type_name {
            /// Number of joints.
            pub const DOF: #p::usize = #n;
            /// `name` in the robot file.
            pub const NAME: &'static #p::str = #name;
            /// Joint names, from the base to the flange.
            pub const JOINT_NAMES: [&'static #p::str; #n] = [#(#joint_names),*];
            /// Mass of all links, the base link included, kg.
            pub const TOTAL_MASS: #p::f64 = #total_mass;
            #(#functions)*
        }

        #(#bodies)*

        impl #p::RobotDynamics<#n> for #type_name {
            #[inline]
            fn name(&self) -> &#p::str {
                Self::NAME
            }
            #[inline]
            fn joint_names(&self) -> [&#p::str; #n] {
                Self::JOINT_NAMES
            }
            #[inline]
            fn total_mass(&self) -> #p::f64 {
                Self::TOTAL_MASS
            }
            #(#methods)*
        }

        #(#track)*
    }
}

/// A body for the way `function` is compiled: kinematics as one plain function, the rest in
/// copies whose sums with a product fuse.
fn render_for(function: Function, recorded: &Recorded) -> Body {
    match function.row.kind {
        Kind::Kinematics => render(recorded),
        Kind::NewtonEuler | Kind::JointSpace | Kind::Regressor => render_fused(recorded),
    }
}

/// The type's doc comment up to the operation counts.
fn type_doc(robot: &Robot, source: &Source, generated: &[Generated]) -> Vec<String> {
    let mut docs = vec![
        format!(
            "Dynamics of `{}`, generated by `dh_robot!` from {}.",
            robot.name, source.origin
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
        robot.dof(),
        robot.total_mass()
    ));
    docs.push(String::new());
    docs.push("Operations per call:".to_owned());
    let counts_of = |wanted: Function| {
        (generated.iter())
            .find(|g| g.function == wanted)
            .map(|g| g.counts)
    };
    for g in generated {
        let extra = match g.function.with_payload() {
            true => counts_of(g.function.without_payload())
                .filter(|plain| plain.multiplications > 0)
                .map(|plain| {
                    let more = g.counts.multiplications as f64 / plain.multiplications as f64 - 1.0;
                    format!(" ({:+.1} % multiplications)", 100.0 * more)
                })
                .unwrap_or_default(),
            false => String::new(),
        };
        docs.push(format!("- `{}`: {}{extra}", g.function.name(), g.counts));
    }
    docs
}

/// The expansion formatted with prettyplease, for review and snapshots. Machine-independent:
/// the facade is `::dh_dynamics` and no absolute path is included.
pub fn pretty(robot: &Robot, display_path: &str) -> String {
    let origin = format!("`{display_path}`");
    let tokens = generate(
        robot,
        &Source {
            display_path,
            origin: &origin,
            track: &[],
        },
        Variants::default(),
        &quote! { ::dh_dynamics },
    );
    match syn::parse2::<syn::File>(tokens.clone()) {
        Ok(file) => prettyplease::unparse(&file),
        Err(error) => format!("// not parseable as a file: {error}\n{tokens}"),
    }
}
