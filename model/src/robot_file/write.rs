//! Writes a robot model back as a robot file (the format of `docs/robot-file.md`), for example
//! after identification: metres, degrees (quarter turns written exactly) and kg*m^2, every
//! number written so that reading it gives the same f64, angles within 1e-15 of it (degrees
//! and back cannot always be exact; the shortest such decimal is written).

use crate::angle::Angle;
use crate::robot::{FixedPose, JointKind, Link, Robot};
use nalgebra::Vector3;
use std::fmt::Write as _;

/// f64 `Display` never uses an exponent and round-trips, so YAML reads back the same number.
fn number(v: f64) -> String {
    let text = format!("{v}");
    if text.contains('.') || text.contains("inf") || text.contains("NaN") {
        text
    } else {
        format!("{text}.0")
    }
}

/// A YAML double-quoted scalar that reads back as exactly `text`: YAML's escapes for the
/// quote, the backslash and every character YAML does not allow as is or would fold (control
/// and format characters, line and paragraph separators, the byte-order mark).
fn quoted(text: &str) -> String {
    let mut out = String::with_capacity(text.len() + 2);
    out.push('"');
    for c in text.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\t' => out.push_str("\\t"),
            '\r' => out.push_str("\\r"),
            ' '..='~' => out.push(c),
            c if printable(c) => out.push(c),
            c if (c as u32) <= 0xff => out.push_str(&format!("\\x{:02X}", c as u32)),
            c if (c as u32) <= 0xffff => out.push_str(&format!("\\u{:04X}", c as u32)),
            c => out.push_str(&format!("\\U{:08X}", c as u32)),
        }
    }
    out.push('"');
    out
}

/// Characters YAML 1.1 allows unescaped in a double-quoted scalar, less those a reader
/// folds or drops (NEL, the line and paragraph separators, the byte-order mark) and the
/// invisible format characters, which are escaped so that a written file shows them.
fn printable(c: char) -> bool {
    let u = c as u32;
    matches!(u, 0xa0..=0xd7ff | 0xe000..=0xfffd | 0x10000..=0x10ffff)
        && !matches!(u, 0x2028 | 0x2029 | 0xfeff | 0x200b..=0x200f | 0x202a..=0x202e | 0x2060..=0x2064 | 0x00ad)
}

fn vector(v: &Vector3<f64>) -> String {
    format!("[{}, {}, {}]", number(v.x), number(v.y), number(v.z))
}

fn degrees(angle: Angle) -> String {
    match angle.quarter_turns() {
        Some(k) => number(90.0 * f64::from(k)),
        None => shortest_degrees(angle.radians()),
    }
}

/// The shortest decimal in degrees that reads back (the reader's `to_radians`) within 1e-15
/// of `radians`, relatively: pi/3 is written 60.0, not 60.00000000000001 (its `to_degrees`).
/// Neither reads back exactly (60's `to_radians` is 2 ulps from pi/3), so the tidy one.
fn shortest_degrees(radians: f64) -> String {
    let degrees = radians.to_degrees();
    let close = |d: &f64| (d.to_radians() - radians).abs() <= 1e-15 * radians.abs();
    (0..17)
        .filter_map(|digits| format!("{degrees:.digits$}").parse::<f64>().ok())
        .find(close)
        .map_or_else(|| number(degrees), number)
}

fn link(out: &mut String, indent: &str, link: &Link) {
    let i = &link.inertia;
    let _ = writeln!(out, "{indent}mass: {}", number(link.mass));
    let _ = writeln!(out, "{indent}com: {}", vector(&link.com));
    let _ = writeln!(
        out,
        "{indent}inertia: {{xx: {}, yy: {}, zz: {}, xy: {}, xz: {}, yz: {}}}",
        number(i.xx),
        number(i.yy),
        number(i.zz),
        number(i.xy),
        number(i.xz),
        number(i.yz)
    );
    if let Some(c) = &link.capsule {
        let _ = writeln!(
            out,
            "{indent}capsule: {{from: {}, to: {}, radius: {}}}",
            vector(&c.from),
            vector(&c.to),
            number(c.radius)
        );
    }
}

/// `key:` with its `origin` (m) and `rpy` (degrees).
fn pose(out: &mut String, key: &str, pose: &FixedPose) {
    let [roll, pitch, yaw] = pose.rpy.map(degrees);
    let _ = writeln!(out, "{key}:");
    let _ = writeln!(out, "  origin: {}", vector(&pose.origin));
    let _ = writeln!(out, "  rpy: [{roll}, {pitch}, {yaw}]");
}

/// The robot file of `robot`, under a new `name` and `description`.
pub fn to_yaml(robot: &Robot, name: &str, description: &str) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "# Written by dh-model (robot_file::to_yaml).");
    let _ = writeln!(out, "name: {}", quoted(name));
    let _ = writeln!(out, "description: {}", quoted(description));
    let _ = writeln!(out, "convention: {}", robot.convention.as_str());
    let _ = writeln!(out, "units: {{length: m, angle: deg, inertia: kg*m^2}}");
    let _ = writeln!(out, "gravity: {}", vector(&robot.gravity));
    pose(&mut out, "sensor", &robot.sensor);
    if !robot.tool.is_identity() {
        pose(&mut out, "tool", &robot.tool);
    }
    if let Some(base) = &robot.base {
        let _ = writeln!(out, "base:");
        link(&mut out, "  ", base);
    }
    let _ = writeln!(out, "joints:");
    for joint in &robot.joints {
        let kind = match joint.kind {
            JointKind::Revolute => "revolute",
            JointKind::Prismatic => "prismatic",
        };
        let _ = writeln!(out, "  - name: {}", quoted(&joint.name));
        let _ = writeln!(out, "    type: {kind}");
        let _ = writeln!(out, "    alpha: {}", degrees(joint.alpha));
        let _ = writeln!(out, "    a: {}", number(joint.a));
        let _ = writeln!(out, "    d: {}", number(joint.d));
        let _ = writeln!(out, "    theta: {}", degrees(joint.theta));
        let _ = writeln!(out, "    link:");
        link(&mut out, "      ", &joint.link);
        limits(&mut out, joint);
        drive(&mut out, &joint.drive);
    }
    out
}

/// Format 1.2 drive, in SI units; nothing for a joint without one.
fn drive(out: &mut String, drive: &crate::robot::Drive) {
    if drive.is_none() {
        return;
    }
    let f = &drive.friction;
    let _ = writeln!(out, "    drive:");
    let _ = writeln!(out, "      armature: {}", number(drive.armature));
    let _ = writeln!(
        out,
        "      friction: {{viscous: {}, coulomb: {}, offset: {}, smoothing: {}}}",
        number(f.viscous),
        number(f.coulomb),
        number(f.offset),
        number(f.smoothing)
    );
}

/// Format 1.1 limits, in degrees (revolute) or metres, as the file's units say.
fn limits(out: &mut String, joint: &crate::robot::Joint) {
    let l = &joint.limits;
    if l.is_empty() {
        return;
    }
    let unit = |v: f64| match joint.kind {
        JointKind::Revolute => shortest_degrees(v),
        JointKind::Prismatic => number(v),
    };
    let mut parts = Vec::new();
    if let Some((low, high)) = l.position {
        parts.push(format!("position: [{}, {}]", unit(low), unit(high)));
    }
    if let Some(v) = l.velocity {
        parts.push(format!("velocity: {}", unit(v)));
    }
    if let Some(a) = l.acceleration {
        parts.push(format!("acceleration: {}", unit(a)));
    }
    let _ = writeln!(out, "    limits: {{{}}}", parts.join(", "));
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot_file::read::parse_robot;
    use proptest::prelude::*;

    proptest! {
        /// Whatever the names and the description hold, the file written reads back as them.
        #[test]
        fn names_and_descriptions_round_trip(
            name in "(null|true|false|yes|no|[a-z][a-z0-9_-]{0,12})",
            joint in any::<String>(),
            description in any::<String>(),
        ) {
            let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../robots/stanford_arm.yaml")).unwrap();
            let mut robot = parse_robot("stanford_arm.yaml", &text).unwrap();
            robot.joints[0].name = joint.clone();
            let written = to_yaml(&robot, &name, &description);
            let back = parse_robot("written.yaml", &written)
                .map_err(|e| TestCaseError::fail(format!("{e}\n{written}")))?;
            prop_assert_eq!(&back.name, &name);
            prop_assert_eq!(back.description.as_deref(), Some(description.as_str()));
            prop_assert_eq!(&back.joints[0].name, &joint);
        }
    }

    #[test]
    fn angles_are_written_as_the_shortest_degrees_that_read_back() {
        let third = std::f64::consts::FRAC_PI_3;
        assert_eq!(third.to_degrees(), 60.00000000000001);
        assert_eq!(shortest_degrees(third), "60.0");
        assert_eq!(shortest_degrees(0.5_f64.to_radians()), "0.5");
        assert_eq!(shortest_degrees(0.0), "0.0");
        for radians in [third, -2.8973, 1e-7, 3.0, 6.3] {
            let back: f64 = shortest_degrees(radians).parse().unwrap();
            assert!((back.to_radians() - radians).abs() <= 1e-15 * radians.abs());
        }
        let mut robot = parse_robot(
            "arm.yaml",
            "name: arm\nconvention: modified\njoints:\n  - {type: revolute, alpha: 0, a: 0, d: 0, theta: 0, link: {mass: 1, com: [0, 0, 0], inertia: {xx: 1, yy: 1, zz: 1}}}\n",
        )
        .unwrap();
        robot.joints[0].limits.position = Some((-third, third));
        robot.joints[0].limits.velocity = Some(2.0 * third);
        let written = to_yaml(&robot, "arm", "");
        assert!(
            written.contains("limits: {position: [-60.0, 60.0], velocity: 120.0}"),
            "{written}"
        );
        let back = parse_robot("written.yaml", &written).unwrap();
        let (low, high) = back.joints[0].limits.position.unwrap();
        assert_eq!((low, high), (-60f64.to_radians(), 60f64.to_radians()));
        assert!((high - third).abs() <= 1e-15 * third);
    }

    #[test]
    fn quoting_escapes_what_yaml_does_not_take_as_is() {
        assert_eq!(quoted("null"), "\"null\"");
        assert_eq!(quoted("a\"b\\c"), "\"a\\\"b\\\\c\"");
        assert_eq!(
            quoted("\u{1}\u{7f}\u{85}\u{2028}\u{feff}"),
            "\"\\x01\\x7F\\x85\\u2028\\uFEFF\""
        );
        assert_eq!(quoted("é ✓ 𝄞"), "\"é ✓ 𝄞\"");
    }

    #[test]
    fn reading_what_it_writes_gives_the_same_robot() {
        let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../robots");
        for file in ["kuka_kr1000.yaml", "franka_panda.yaml", "stanford_arm.yaml"] {
            let text = std::fs::read_to_string(format!("{root}/{file}")).unwrap();
            let robot = parse_robot(file, &text).unwrap();
            let written = to_yaml(&robot, &robot.name, "round trip");
            let back = parse_robot("written.yaml", &written)
                .unwrap_or_else(|e| panic!("{file}: {e}\n{written}"));
            assert_eq!(back.description.as_deref(), Some("round trip"));
            let mut expected = robot.clone();
            expected.description = back.description.clone();
            // Degrees and back may move a non-quarter angle by an ulp; nothing else changes.
            assert_eq!(back.joints.len(), expected.joints.len());
            for (b, e) in back.joints.iter().zip(&expected.joints) {
                assert_eq!(
                    (b.kind, b.a, b.d, &b.link, &b.name),
                    (e.kind, e.a, e.d, &e.link, &e.name),
                    "{file}"
                );
                for (x, y) in [(b.alpha, e.alpha), (b.theta, e.theta)] {
                    assert_eq!(x.quarter_turns(), y.quarter_turns());
                    assert!((x.radians() - y.radians()).abs() < 1e-15);
                }
            }
            assert_eq!(
                (
                    &back.name,
                    back.convention,
                    back.gravity,
                    &back.base,
                    back.sensor.origin
                ),
                (
                    &expected.name,
                    expected.convention,
                    expected.gravity,
                    &expected.base,
                    expected.sensor.origin
                )
            );
        }
    }

    /// Format 1.2: the tool's pose is read in the file's units (mm, degrees here), absent means
    /// the identity and writes nothing, and it is written back as read; bad keys are named.
    #[test]
    fn the_tool_round_trips_and_bad_keys_are_named() {
        let joint = "joints:\n  - {type: revolute, alpha: 0, a: 0, d: 0, theta: 0, link: {mass: 2, com: [0, 0, 100], inertia: {xx: 0.1, yy: 0.1, zz: 0.1}}}\n";
        let head = "name: arm\nconvention: modified\nunits: {length: mm, angle: deg}\n";
        let text = format!("{head}tool: {{origin: [0, 0, 150], rpy: [90, 0, -30]}}\n{joint}");
        let robot = parse_robot("arm.yaml", &text).unwrap();
        assert_eq!(robot.tool.origin, Vector3::new(0.0, 0.0, 0.15));
        assert_eq!(robot.tool.rpy[0].quarter_turns(), Some(1));
        assert!((robot.tool.rpy[2].radians() + 30f64.to_radians()).abs() < 1e-15);
        let written = to_yaml(&robot, "arm", "d");
        assert!(written.contains("tool:\n  origin: [0.0, 0.0, 0.15]\n  rpy: [90.0, 0.0, -30.0]\n"));
        let back = parse_robot("written.yaml", &written).unwrap();
        assert_eq!(back.tool.origin, robot.tool.origin);
        assert!((back.tool.rotation() - robot.tool.rotation()).amax() < 1e-15);
        let bare = parse_robot("arm.yaml", &format!("{head}{joint}")).unwrap();
        assert!(bare.tool.is_identity());
        assert!(!to_yaml(&bare, "arm", "d").contains("tool"));
        let bad = parse_robot(
            "arm.yaml",
            &format!("{head}tool: {{xyz: [0, 0, 1]}}\n{joint}"),
        );
        let message = bad.unwrap_err().to_string();
        assert!(message.contains("tool.xyz: unknown key `xyz`"), "{message}");
    }

    /// Format 1.2: the drive is read in SI units whatever the file's units, written back the
    /// same, and a file without it has none; bad terms are named.
    #[test]
    fn the_drive_round_trips_and_bad_terms_are_named() {
        let text = "name: arm\nconvention: modified\nunits: {length: mm, angle: deg}\njoints:\n  \
            - {type: revolute, alpha: 0, a: 0, d: 0, theta: 0, link: {mass: 2, com: [0, 0, 100], inertia: {xx: 0.1, yy: 0.1, zz: 0.1}}, \
              drive: {armature: 0.25, friction: {viscous: 1.5, coulomb: 0.8, offset: -0.1, smoothing: 0.02}}}\n  \
            - {type: prismatic, alpha: 90, a: 100, d: 0, theta: 0, link: {mass: 1, com: [0, 0, 0], inertia: {xx: 0.1, yy: 0.1, zz: 0.1}}}\n";
        let robot = parse_robot("arm.yaml", text).unwrap();
        let drive = robot.joints[0].drive;
        assert_eq!(drive.armature, 0.25);
        let f = drive.friction;
        assert_eq!(
            (f.viscous, f.coulomb, f.offset, f.smoothing),
            (1.5, 0.8, -0.1, 0.02)
        );
        // tanh(0.02 / 0.02) = 0.7616...: 1.5 * 0.02 + 0.8 * 0.76159 - 0.1.
        assert!((f.torque(0.02) - (0.03 + 0.8 * 1f64.tanh() - 0.1)).abs() < 1e-15);
        assert!(robot.joints[1].drive.is_none());
        let back = parse_robot("written.yaml", &to_yaml(&robot, "arm", "d")).unwrap();
        assert_eq!(back.joints[0].drive, drive);
        assert!(back.joints[1].drive.is_none());
        for (bad, expected) in [
            ("armature: -1", "drive.armature: must be >= 0, found -1"),
            (
                "friction: {coulomb: -0.5}",
                "drive.friction.coulomb: must be >= 0, found -0.5",
            ),
            (
                "friction: {smoothing: 0}",
                "drive.friction.smoothing: must be > 0, found 0",
            ),
            ("friction: {stiction: 1}", "stiction"),
        ] {
            let file = text.replace(
                "drive: {armature: 0.25, friction: {viscous: 1.5, coulomb: 0.8, offset: -0.1, smoothing: 0.02}}",
                &format!("drive: {{{bad}}}"),
            );
            let error = parse_robot("arm.yaml", &file).unwrap_err().to_string();
            assert!(error.contains(expected), "{bad}: {error}");
        }
    }
}
