//! `dh convert`: a URDF as the equivalent D-H robot file, with a header that says where it
//! came from and what the conversion merged.

use dh_model::robot_file::to_yaml;
use dh_model::urdf::{JointPosition, LockHint, UrdfOptions};
use std::fmt::Write as _;
use std::path::Path;

/// The options from the command line; `--lock JOINT=POSITION` in rad or m.
pub fn options(
    tip: Option<String>,
    items: &[String],
    name: Option<String>,
) -> Result<UrdfOptions, String> {
    let locked = items
        .iter()
        .map(|item| {
            let (joint, value) = item
                .split_once('=')
                .ok_or_else(|| format!("--lock {item}: expected JOINT=POSITION"))?;
            let value: f64 = value
                .trim()
                .parse()
                .ok()
                .filter(|v: &f64| v.is_finite())
                .ok_or_else(|| format!("--lock {item}: `{value}` is not a finite number"))?;
            Ok((
                joint.trim().to_owned(),
                JointPosition {
                    radians: value,
                    metres: value,
                },
            ))
        })
        .collect::<Result<Vec<_>, String>>()?;
    // One position per joint: the last of two would win without a word.
    for (k, (joint, _)) in locked.iter().enumerate() {
        if locked[k + 1..].iter().any(|(other, _)| other == joint) {
            let given: Vec<String> = (locked.iter().zip(items))
                .filter(|((j, _), _)| j == joint)
                .map(|(_, item)| format!("--lock {item}"))
                .collect();
            return Err(format!(
                "--lock {joint} is given {} times ({}): lock each joint once",
                given.len(),
                given.join(", ")
            ));
        }
    }
    Ok(UrdfOptions {
        tip,
        locked,
        name,
        lock_hint: LockHint::CommandLine,
        ..UrdfOptions::default()
    })
}

pub fn run(urdf: &Path, options: &UrdfOptions) -> Result<String, String> {
    if !dh_model::is_urdf(urdf) {
        return Err(format!("{}: not a `.urdf` file", urdf.display()));
    }
    let loaded = crate::load(urdf, options)?;
    let conversion = loaded
        .conversion
        .as_ref()
        .ok_or_else(|| format!("{}: not a URDF", urdf.display()))?;
    let robot = &loaded.robot;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "# Converted by `dh convert` from the URDF {} (dh-dynamics {}).",
        urdf.display(),
        env!("CARGO_PKG_VERSION")
    );
    let _ = writeln!(
        out,
        "# The chain from `{}` to `{}`; each D-H link is one rigid body of these URDF links:",
        conversion.root, conversion.tip
    );
    for (i, links) in conversion.bodies.iter().enumerate() {
        let what = if i == 0 {
            "base".to_owned()
        } else {
            format!("joint {} `{}`", i, robot.joints[i - 1].name)
        };
        let _ = writeln!(out, "#   {what}: {}", links.join(", "));
    }
    for (joint, position) in &options.locked {
        let _ = writeln!(
            out,
            "# Locked: `{joint}` at {} (rad or m).",
            position.radians
        );
    }
    let tip = &conversion.tip_in_flange;
    let _ = writeln!(
        out,
        "# The joint variables are the URDF's joint positions. {{S}} is the root link's frame; the tip link's frame in {{N}} (where payloads are given): origin {:?}, rotation rows {:?}.",
        tip.origin.as_slice(),
        tip.rotation.transpose().as_slice().chunks(3).collect::<Vec<_>>()
    );
    out.push_str(&to_yaml(
        robot,
        &robot.name,
        robot.description.as_deref().unwrap_or(""),
    ));
    Ok(out)
}
