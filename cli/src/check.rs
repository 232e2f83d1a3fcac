//! `dh check`: what a robot is, in a few lines: joints, masses and the generated code's cost.

use dh_model::JointKind;
use dh_model::Loaded;
use std::fmt::Write as _;

pub fn report(loaded: &Loaded) -> String {
    let robot = &loaded.robot;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{} (type `{}`): {} joints, {} convention, total mass {} kg",
        robot.name,
        robot.type_name,
        robot.dof(),
        robot.convention.as_str(),
        robot.total_mass()
    );
    if let Some(description) = &robot.description {
        let _ = writeln!(out, "{description}");
    }
    if let Some(base) = &robot.base {
        let _ = writeln!(out, "  base: {} kg", base.mass);
    }
    for (i, joint) in robot.joints.iter().enumerate() {
        let kind = match joint.kind {
            JointKind::Revolute => "revolute",
            JointKind::Prismatic => "prismatic",
        };
        let _ = writeln!(
            out,
            "  {:>2} {:<24} {:<9} alpha {:>9.4} deg  a {:>9.5} m  d {:>9.5} m  theta {:>9.4} deg  mass {} kg",
            i + 1,
            joint.name,
            kind,
            joint.alpha.radians().to_degrees(),
            joint.a,
            joint.d,
            joint.theta.radians().to_degrees(),
            joint.link.mass
        );
        if !joint.drive.is_none() {
            let f = &joint.drive.friction;
            let _ = writeln!(
                out,
                "     drive: armature {}, friction viscous {}, coulomb {}, offset {}, smoothing {}",
                joint.drive.armature, f.viscous, f.coulomb, f.offset, f.smoothing
            );
        }
    }
    let _ = writeln!(out, "Generated code, per call:");
    for (function, count) in dh_codegen::op_counts(robot) {
        let _ = writeln!(out, "  {:<44} {count}", function.name());
    }
    if let Some((base, count)) = dh_codegen::base_regressor::analyse(robot) {
        let _ = writeln!(out, "  {:<44} {count}", "base_wrench_regressor");
        let _ = writeln!(
            out,
            "Base parameters (what the base sensor sees): {}",
            base.len()
        );
        for (j, formula) in base.formulas().iter().enumerate() {
            let _ = writeln!(out, "  beta[{j}] = {formula}");
        }
        let unseen: Vec<String> = base
            .unseen
            .iter()
            .map(|&k| dh_model::base_parameters::full_name(k))
            .collect();
        let _ = writeln!(out, "  not seen at all: {}", unseen.join(", "));
    }
    out
}
