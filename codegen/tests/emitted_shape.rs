//! What the generated code may contain: straight-line `let`s of f64, no loops, closures,
//! macros or method calls; calls only to `__private`'s `Real::sin_cos_array` or
//! `Real::sin_cos` (at most one angle per joint and function), the `Wrench` and `Capsule` constructors, `Some`, a body's
//! `__F::mul_add` and `__F::mul_add_constant` (the copy's fused or unfused multiply-add), and (from `base_wrench`, when it
//! costs what the one pass costs) the one-pass function; every path through `__private`; and
//! no constants the folding should have removed. A function compiled twice (baseline and AVX2)
//! hands its arguments to `__private::fastest`, with its body: the `Compiled` impl of a type
//! named `__<Robot><Function>`.

use dh_codegen::{parse_robot, pretty};
use syn::visit::Visit;

#[derive(Default)]
struct Shape {
    problems: Vec<String>,
    sin_cos_calls: usize,
    one_pass_calls: usize,
    functions: Vec<(String, usize, usize)>,
    /// Inside a body's `Compiled` impl: the function's name.
    body: Option<String>,
    /// The robot's type name.
    robot: String,
    fastest_calls: usize,
    /// Functions whose body is a `Compiled` impl, and public functions that hand their
    /// arguments to the dispatcher.
    bodies: Vec<String>,
    dispatchers: Vec<String>,
}

/// `KukaKr1000TitanJointTorques` -> `kuka_kr1000_titan_joint_torques`.
fn snake_case(camel: &str) -> String {
    let mut out = String::new();
    for (i, c) in camel.chars().enumerate() {
        if c.is_ascii_uppercase() {
            if i > 0 {
                out.push('_');
            }
            out.push(c.to_ascii_lowercase());
        } else {
            out.push(c);
        }
    }
    out
}

fn literal_value(expr: &syn::Expr) -> Option<f64> {
    match expr {
        syn::Expr::Lit(syn::ExprLit {
            lit: syn::Lit::Float(f),
            ..
        }) => f.base10_parse().ok(),
        syn::Expr::Lit(syn::ExprLit {
            lit: syn::Lit::Int(i),
            ..
        }) => i.base10_parse::<u64>().ok().map(|v| v as f64),
        syn::Expr::Paren(p) => literal_value(&p.expr),
        _ => None,
    }
}

impl<'ast> Visit<'ast> for Shape {
    fn visit_item_impl(&mut self, item: &'ast syn::ItemImpl) {
        // The `RobotDynamics` impl only forwards to the inherent functions; a `Compiled` impl
        // is the body of the function its type is named after.
        match &item.trait_ {
            None => syn::visit::visit_item_impl(self, item),
            Some((path, _)) if path.segments.last().is_some_and(|s| s.ident == "Compiled") => {
                let syn::Type::Path(ty) = &*item.self_ty else {
                    return self.problems.push("a body on an unnamed type".into());
                };
                let camel = ty.path.segments.last().map(|s| s.ident.to_string());
                let robot = format!("{}_", snake_case(&self.robot));
                self.body = camel.map(|c| {
                    let long = snake_case(c.trim_start_matches("__"));
                    long.strip_prefix(&robot).unwrap_or(&long).to_string()
                });
                syn::visit::visit_item_impl(self, item);
                self.body = None;
            }
            Some(_) => {}
        }
    }
    fn visit_impl_item_fn(&mut self, f: &'ast syn::ImplItemFn) {
        let (before, reused) = (self.sin_cos_calls, self.one_pass_calls);
        let fastest = self.fastest_calls;
        syn::visit::visit_impl_item_fn(self, f);
        let name = self.body.clone().unwrap_or_else(|| f.sig.ident.to_string());
        if self.one_pass_calls > reused
            && !name.starts_with("base_wrench_with")
            && name != "base_wrench"
        {
            self.problems
                .push(format!("{name} calls the one-pass function"));
        }
        match self.body.is_some() {
            true => self.bodies.push(name.clone()),
            false if self.fastest_calls > fastest => self.dispatchers.push(name.clone()),
            false => {}
        }
        self.functions.push((
            name,
            self.sin_cos_calls - before,
            self.one_pass_calls - reused,
        ));
    }
    fn visit_expr_for_loop(&mut self, _: &'ast syn::ExprForLoop) {
        self.problems.push("a for loop".into());
    }
    fn visit_expr_while(&mut self, _: &'ast syn::ExprWhile) {
        self.problems.push("a while loop".into());
    }
    fn visit_expr_loop(&mut self, _: &'ast syn::ExprLoop) {
        self.problems.push("a loop".into());
    }
    fn visit_expr_closure(&mut self, _: &'ast syn::ExprClosure) {
        self.problems.push("a closure".into());
    }
    fn visit_expr_macro(&mut self, m: &'ast syn::ExprMacro) {
        self.problems.push(format!(
            "a macro call {:?}",
            m.mac.path.segments.last().map(|s| s.ident.to_string())
        ));
    }
    fn visit_expr_method_call(&mut self, m: &'ast syn::ExprMethodCall) {
        self.problems
            .push(format!("a method call .{}() (not no_std)", m.method));
        syn::visit::visit_expr_method_call(self, m);
    }
    fn visit_expr_call(&mut self, call: &'ast syn::ExprCall) {
        if let syn::Expr::Path(p) = &*call.func {
            let last = p
                .path
                .segments
                .last()
                .map(|s| s.ident.to_string())
                .unwrap_or_default();
            let through_private = p.path.segments.iter().any(|s| s.ident == "__private");
            match last.as_str() {
                // A function compiled twice hands its body to the dispatcher.
                "fastest" | "fastest_lanes" if through_private => self.fastest_calls += 1,
                "sin_cos" | "sin" | "cos" if through_private => self.sin_cos_calls += 1,
                // All of a body's leading angles in one call: count the angles.
                "sin_cos_array" if through_private => match call.args.first() {
                    Some(syn::Expr::Array(angles)) if angles.elems.len() >= 2 => {
                        self.sin_cos_calls += angles.elems.len()
                    }
                    _ => self
                        .problems
                        .push("sin_cos_array without an array of angles".into()),
                },
                // A sum with a product, fused in the AVX2 copy (`__F`, the copy's `Fusion`):
                // only inside a body, with three operands, none of them a factor 0 or 1 or
                // an addend 0 that folding should have removed.
                "mul_add" | "mul_add_constant"
                    if p.path.segments.len() == 2 && p.path.segments[0].ident == "__F" =>
                {
                    let values: Vec<Option<f64>> = call.args.iter().map(literal_value).collect();
                    let trivial = match values[..] {
                        [x, y, c] => {
                            [x, y].iter().flatten().any(|&v| v == 0.0 || v == 1.0) || c == Some(0.0)
                        }
                        _ => true,
                    };
                    if self.body.is_none() || trivial {
                        self.problems
                            .push(format!("{last} outside a body or with {values:?}"));
                    }
                }
                // The return values: the wrench and `Some(capsule)`.
                "from_arrays" | "Some" | "new" if through_private => {}
                // The regressor's value and the payload's parameters (a field read).
                "from_array_storage" | "ArrayStorage" | "parameters" if through_private => {}
                "base_wrench_and_joint_torques" | "base_wrench_and_joint_torques_with_payload" => {
                    self.one_pass_calls += 1
                }
                other => self.problems.push(format!("a call of {other}")),
            }
        }
        syn::visit::visit_expr_call(self, call);
    }
    fn visit_expr_binary(&mut self, b: &'ast syn::ExprBinary) {
        for side in [&*b.left, &*b.right] {
            if let Some(v) = literal_value(side) {
                let trivial = match b.op {
                    syn::BinOp::Mul(_) => v == 0.0 || v == 1.0,
                    syn::BinOp::Add(_) | syn::BinOp::Sub(_) => v == 0.0,
                    _ => false,
                };
                if trivial {
                    self.problems
                        .push(format!("a {v} operand that folding should remove"));
                }
            }
        }
        syn::visit::visit_expr_binary(self, b);
    }
    fn visit_lit_float(&mut self, f: &'ast syn::LitFloat) {
        if let Ok(v) = f.base10_parse::<f64>() {
            if v != 0.0 && v.abs() < 1e-15 {
                self.problems
                    .push(format!("the leftover constant {v}: an inexact sin or cos"));
            }
        }
    }
}

#[test]
fn generated_code_is_straight_line_and_folded() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let files = [
        "robots/kuka_kr1000.yaml",
        "robots/franka_panda.yaml",
        "robots/stanford_arm.yaml",
        "tests/robots/random_robot_6.yaml",
    ];
    for file in files {
        let robot = parse_robot(file, &std::fs::read_to_string(dir.join(file)).unwrap()).unwrap();
        let code = pretty(&robot, file);
        let parsed = syn::parse_file(&code).unwrap();
        let mut shape = Shape {
            robot: robot.type_name.clone(),
            ..Shape::default()
        };
        shape.visit_file(&parsed);
        assert!(shape.problems.is_empty(), "{file}: {:?}", shape.problems);
        let generated: Vec<_> = shape
            .functions
            .iter()
            .filter(|(name, ..)| {
                [
                    "base_wrench",
                    "gravity_wrench",
                    "joint_torques",
                    "base_wrench_and_joint_torques",
                    "base_wrench_with_payload",
                    "gravity_wrench_with_payload",
                    "joint_torques_with_payload",
                    "base_wrench_and_joint_torques_with_payload",
                    "payload_regressor",
                ]
                .contains(&name.as_str())
            })
            .collect();
        // Each inherent function appears once (or reuses the one pass); the trait impl only
        // forwards.
        assert_eq!(
            generated
                .iter()
                .filter(|(_, calls, reuses)| *calls > 0 || *reuses == 1)
                .count(),
            9,
            "{file}: {generated:?}"
        );
        // Every body compiled twice has its public function, which calls the dispatcher; and
        // every function with a body of its own is compiled twice.
        let (mut bodies, mut dispatchers) = (shape.bodies, shape.dispatchers);
        bodies.sort();
        dispatchers.sort();
        assert_eq!(bodies, dispatchers, "{file}");
        for (name, calls, reuses) in &generated {
            assert!(
                bodies.contains(name) || (*calls == 0 && *reuses == 1),
                "{file}: {name} has a body of its own that is not compiled twice"
            );
        }
        for joint_space in [
            "mass_matrix",
            "bias_torques",
            "gravity_torques",
            "forward_dynamics",
        ] {
            assert!(
                bodies.iter().any(|b| b == joint_space),
                "{file}: no body for {joint_space}"
            );
        }
        for (name, calls, _) in &shape.functions {
            assert!(
                *calls <= robot.dof(),
                "{file}: {name} calls sin_cos {calls} times for {} joints",
                robot.dof()
            );
        }
    }
}

#[test]
fn expansion_tracks_the_robot_file_for_rebuilds() {
    // The only test in this binary that sets the variable, so no other test races with it.
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .canonicalize()
        .unwrap();
    std::env::set_var(dh_codegen::expand::MANIFEST_DIR_OVERRIDE, &root);
    let input: proc_macro2::TokenStream = "[::dh_dynamics] \"robots/kuka_kr1000.yaml\""
        .parse()
        .unwrap();
    let output = dh_codegen::expand::expand(input).to_string();
    let tracked = format!(
        "include_bytes ! ({:?})",
        root.join("robots/kuka_kr1000.yaml").display().to_string()
    );
    assert!(output.contains(&tracked), "no {tracked} in the expansion");
    assert!(output.contains("pub struct KukaKr1000Titan"));
    // A bad file is tracked too, so fixing it re-runs the macro.
    let input: proc_macro2::TokenStream = "[::dh_dynamics] \"tests/ui/robots/negative_mass.yaml\""
        .parse()
        .unwrap();
    let output = dh_codegen::expand::expand(input).to_string();
    assert!(
        output.contains("compile_error") && output.contains("include_bytes"),
        "{output}"
    );
    // A bare name resolves against the calling crate first: the facade's own folder has no
    // `kuka_kr1000.yaml` at its root, so the bundled file is used, tracked, and named.
    let input: proc_macro2::TokenStream = "[::dh_dynamics] \"kuka_kr1000.yaml\"".parse().unwrap();
    let output = dh_codegen::expand::expand(input).to_string();
    assert!(output.contains(&tracked), "no {tracked} in the expansion");
    assert!(
        output.contains("from `kuka_kr1000.yaml` bundled with dh-dynamics"),
        "{output}"
    );
    // A file of that name beside the calling crate wins, and the doc comment says so.
    std::env::set_var(
        dh_codegen::expand::MANIFEST_DIR_OVERRIDE,
        root.join("robots"),
    );
    let output =
        dh_codegen::expand::expand("[::dh_dynamics] \"kuka_kr1000.yaml\"".parse().unwrap())
            .to_string();
    assert!(
        output.contains("from `kuka_kr1000.yaml` of the calling crate"),
        "{output}"
    );
    // A FIFO is refused unread and not tracked: reading it, or `include_bytes!` of it, would
    // hang rustc.
    #[cfg(unix)]
    {
        let folder = std::env::temp_dir().join(format!("dh-codegen-fifo-{}", std::process::id()));
        std::fs::create_dir_all(&folder).unwrap();
        let made = std::process::Command::new("mkfifo")
            .arg(folder.join("robot.yaml"))
            .status()
            .unwrap();
        assert!(made.success());
        std::env::set_var(dh_codegen::expand::MANIFEST_DIR_OVERRIDE, &folder);
        let output = dh_codegen::expand::expand("[::dh_dynamics] \"robot.yaml\"".parse().unwrap())
            .to_string();
        std::fs::remove_dir_all(&folder).unwrap();
        assert!(
            output.contains(
                "robot.yaml: cannot read the robot file: it is a FIFO, not a regular file"
            ),
            "{output}"
        );
        assert!(!output.contains("include_bytes"), "{output}");
    }
}
