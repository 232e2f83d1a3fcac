//! URDF robots: the serial chain from the root link to the tip, converted exactly to a
//! modified D-H [`Robot`] (`docs/urdf.md` of the repository). The XML is read with
//! `roxmltree`, which keeps every element's position for messages; meshes and `package://`
//! paths are never read.

mod convert;
mod pose;
mod positions;
mod tree;
mod xml;

pub use pose::Pose;

use crate::diagnostics::{FileError, Location, Problem};
use crate::robot::{type_name_of, Capsule, Convention, Robot, STANDARD_GRAVITY};
use crate::robot_file::yaml::MAX_FILE_BYTES;
use nalgebra::Vector3;

/// URDF angles within this of a multiple of pi/2 are taken as that multiple: files write pi/2
/// as `1.57079632679` or `1.570796327`, and the exact quarter turn keeps the generated code
/// free of products with 5e-12. The rounding changes no computed quantity by more than this,
/// relatively. `1.5708` or `3.14159` are left as written.
pub const ANGLE_TOLERANCE_RAD: f64 = 1e-9;

/// Lengths the conversion computes below this (1 pm) are rounding of zero.
pub const LENGTH_TOLERANCE_M: f64 = 1e-12;

/// What a robot file that refers to a URDF can say about it (all optional).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct UrdfOptions {
    /// The robot's name (default: the URDF's `<robot name>`).
    pub name: Option<String>,
    pub description: Option<String>,
    /// The link the chain ends at (default: the end of the one chain of moving joints).
    pub tip: Option<String>,
    /// Joints held at a position: their child links join their parent's body.
    pub locked: Vec<(String, JointPosition)>,
    /// The sensor frame {S} in the root link's frame (default: the root link's frame).
    pub sensor: Option<Pose>,
    /// Gravity in the root link's frame, m/s^2 (default `[0, 0, -9.80665]`).
    pub gravity: Option<Vector3<f64>>,
    /// Capsules that replace those from the collision geometry: per link, in its frame.
    pub capsules: Vec<(String, Capsule)>,
    /// How the user locks a joint, for the messages that advise one.
    pub lock_hint: LockHint,
}

/// Where joints are locked, so that a message advising a lock says how.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum LockHint {
    /// In a robot file that refers to the URDF: `locked:`.
    #[default]
    RobotFile,
    /// On `dh`'s command line: `--lock JOINT=POSITION`.
    CommandLine,
    /// In Python: `dh_dynamics.Robot(path, lock={"JOINT": POSITION})`.
    Keyword,
}

impl LockHint {
    /// How to lock `what`: the robot file's words, `dh`'s option or Python's keyword.
    pub(crate) fn lock(self, what: &str, in_robot_file: &str) -> String {
        match self {
            LockHint::RobotFile => format!("lock {what} {in_robot_file}"),
            LockHint::CommandLine => format!("lock {what} with `--lock JOINT=POSITION`"),
            LockHint::Keyword => format!("lock {what} with `lock={{\"JOINT\": POSITION}}`"),
        }
    }
}

/// A locked joint's position, as a revolute joint's angle and as a prismatic joint's length
/// (which one applies is known only from the URDF).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointPosition {
    pub radians: f64,
    pub metres: f64,
}

impl JointPosition {
    /// The zero position, for either kind.
    pub const ZERO: JointPosition = JointPosition {
        radians: 0.0,
        metres: 0.0,
    };
}

/// A converted URDF: the robot, and what the conversion did, for reports and file headers.
#[derive(Clone, Debug)]
pub struct Conversion {
    pub robot: Robot,
    pub root: String,
    pub tip: String,
    /// The links of each rigid body: the root body, then one per joint.
    pub bodies: Vec<Vec<String>>,
    /// The tip link's frame in the last D-H frame {N}, where payloads are given.
    pub tip_in_flange: Pose,
}

/// Reads a URDF and converts its chain; `file` is the path as the user wrote it (messages).
pub fn parse_urdf(file: &str, text: &str, options: &UrdfOptions) -> Result<Conversion, FileError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let fail = |problems: Vec<Problem>| FileError {
        file: file.to_owned(),
        problems,
    };
    // As for robot files: a bound on the size is a bound on the cost.
    if text.len() > MAX_FILE_BYTES {
        return Err(fail(vec![Problem::at(
            &crate::diagnostics::KeyPath::root(),
            format!(
                "the file is {} bytes; URDFs may be at most {MAX_FILE_BYTES} bytes (1 MiB)",
                text.len()
            ),
        )]));
    }
    let positions = positions::Positions::new(text);
    let document = xml::read(text, &positions).map_err(fail)?;
    let robot_at = text
        .find("<robot")
        .map_or(Location { line: 1, column: 1 }, |byte| {
            positions.location(byte)
        });
    let chain = tree::serial_chain(&document, options, robot_at, file).map_err(fail)?;
    let name = options
        .name
        .clone()
        .unwrap_or_else(|| document.name.clone());
    let type_name = type_name_of(&name).map_err(|why| {
        fail(vec![xml::located(
            robot_at,
            match &options.name {
                Some(_) => format!("name: {why}"),
                None => format!(
                    "<robot name=\"{name}\">: {why}; a robot file that refers to this URDF can set `name`"
                ),
            },
        )])
    })?;
    if chain.joints.len() > crate::reading::MAX_JOINTS {
        return Err(fail(vec![xml::located(
            robot_at,
            format!(
                "the chain has {} moving joints; at most {} are supported",
                chain.joints.len(),
                crate::reading::MAX_JOINTS
            ),
        )]));
    }
    let gravity = options
        .gravity
        .unwrap_or(Vector3::new(0.0, 0.0, -STANDARD_GRAVITY));
    let sensor = options.sensor.unwrap_or_else(Pose::identity);
    let converted = convert::to_dh(&chain, &gravity, &sensor)
        .map_err(|why| fail(vec![xml::located(robot_at, why)]))?;
    if converted
        .joints
        .iter()
        .all(|j| j.link.mass == 0.0 && j.link.inertia.is_zero())
    {
        return Err(fail(vec![xml::located(
            robot_at,
            format!(
                "the robot has no mass: no link the joints move (from `{}` on) has an <inertial> with mass or inertia, so its mass matrix is zero and forward dynamics has no solution",
                chain.bodies[1].links[0]
            ),
        )]));
    }
    let root = chain.bodies[0].links[0].clone();
    let description = options.description.clone().unwrap_or_else(|| {
        format!(
            "converted from the URDF `{file}` (robot `{}`), chain from `{root}` to `{}`",
            document.name, chain.tip
        )
    });
    Ok(Conversion {
        robot: Robot {
            name,
            type_name,
            description: Some(description),
            convention: Convention::Modified,
            gravity: converted.gravity,
            sensor: converted.sensor,
            tool: converted.tool,
            base: converted.base,
            joints: converted.joints,
        },
        root,
        tip: chain.tip.clone(),
        bodies: chain.bodies.iter().map(|b| b.links.clone()).collect(),
        tip_in_flange: converted.tip_in_flange,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const ARM: &str = r#"<robot name="arm">
  <link name="base"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.5"/><axis xyz="0 0 1"/>
  </joint>
  <link name="l1"><inertial><mass value="2"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <joint name="j2" type="prismatic">
    <parent link="l1"/><child link="l2"/>
    <origin xyz="0.3 0 0"/><axis xyz="1 0 0"/>
  </joint>
  <link name="l2"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
</robot>"#;

    fn error(text: &str, options: &UrdfOptions) -> String {
        parse_urdf("arm.urdf", text, options)
            .unwrap_err()
            .to_string()
    }

    #[test]
    fn a_vertical_then_radial_arm_is_the_textbook_table() {
        let robot = parse_urdf("arm.urdf", ARM, &UrdfOptions::default())
            .unwrap()
            .robot;
        assert_eq!(robot.type_name, "Arm");
        assert_eq!(robot.dof(), 2);
        let (j1, j2) = (&robot.joints[0], &robot.joints[1]);
        // {0} at the root's origin on joint 1's line, so d1 = 0.5; the lines meet there, so
        // x1 = z1 x z2 = y_root and alpha1 turns z1 (up) into z2 (x_root): +90 degrees.
        assert_eq!((j1.a, j1.d, j1.alpha.quarter_turns()), (0.0, 0.5, Some(0)));
        assert_eq!(j2.alpha.quarter_turns(), Some(1));
        assert_eq!(j2.kind, crate::robot::JointKind::Prismatic);
        assert_eq!(robot.sensor, crate::robot::SensorPose::identity());
        assert!(robot.base.is_none(), "a massless root link makes no base");
        assert_eq!(robot.total_mass(), 3.0);
    }

    /// `<dynamics damping friction>` is the drive's viscous and Coulomb friction; a joint
    /// without it has no drive; a negative value is an error.
    #[test]
    fn dynamics_become_the_drives_friction() {
        let with = ARM.replace(
            "<axis xyz=\"0 0 1\"/>",
            "<axis xyz=\"0 0 1\"/><dynamics damping=\"0.7\" friction=\"2.5\"/>",
        );
        let robot = parse_urdf("arm.urdf", &with, &UrdfOptions::default())
            .unwrap()
            .robot;
        let drive = robot.joints[0].drive;
        assert_eq!(
            (
                drive.armature,
                drive.friction.viscous,
                drive.friction.coulomb
            ),
            (0.0, 0.7, 2.5)
        );
        assert_eq!(drive.friction.smoothing, crate::robot::Friction::SMOOTHING);
        assert!(robot.joints[1].drive.is_none());
        let negative = with.replace("damping=\"0.7\"", "damping=\"-0.7\"");
        let e = error(&negative, &UrdfOptions::default());
        assert!(
            e.contains("<dynamics damping=\"-0.7\">: friction must be >= 0"),
            "{e}"
        );
    }

    #[test]
    fn tree_errors_name_what_is_wrong() {
        let no_options = UrdfOptions::default();
        let two_roots = ARM.replace("</robot>", "<link name=\"stray\"/></robot>");
        assert!(error(&two_roots, &no_options).contains("2 separate trees"));
        let unknown = ARM.replace("<child link=\"l2\"/>", "<child link=\"l9\"/>");
        assert!(error(&unknown, &no_options).contains("its child `l9` is no <link>"));
        let tip = UrdfOptions {
            tip: Some("l7".into()),
            ..UrdfOptions::default()
        };
        assert!(error(ARM, &tip).contains("tip: the tip `l7` is no link"));
        let short = UrdfOptions {
            tip: Some("l1".into()),
            ..UrdfOptions::default()
        };
        assert!(error(ARM, &short).contains("joint `j2` moves but lies off the chain"));
        let bad_name = ARM.replace("name=\"arm\"", "name=\"2arm\"");
        assert!(error(&bad_name, &no_options).contains("can set `name`"));
        let no_joint = "<robot name=\"a\"><link name=\"base\"/></robot>";
        assert!(error(no_joint, &no_options).contains("no moving joint"));
        let nan = ARM.replace("xyz=\"0.3 0 0\"", "xyz=\"0.3 nan 0\"");
        assert!(error(&nan, &no_options).contains("`nan` is not a finite number"));
        assert!(error("<robt name=\"a\"/>", &no_options).contains("a URDF's is <robot>"));
        let mimic = ARM.replace("<axis xyz=\"1 0 0\"/>", "<axis xyz=\"1 0 0\"/><mimic/>");
        let e = error(&mimic, &no_options);
        assert!(
            e.contains("<joint name=\"j2\">: it has a <mimic> that names no joint"),
            "{e}"
        );
        let named = ARM.replace(
            "<axis xyz=\"1 0 0\"/>",
            "<axis xyz=\"1 0 0\"/><mimic joint=\"j1\"/>",
        );
        let e = error(&named, &no_options);
        assert!(e.contains("it mimics joint `j1`"), "{e}");
        // For dh_robot!, the robot file that locks both, line by line.
        assert!(
            e.contains("\n    urdf: arm.urdf\n    locked: {j1: 0, j2: 0}"),
            "{e}"
        );
        let command_line = UrdfOptions {
            lock_hint: LockHint::CommandLine,
            ..UrdfOptions::default()
        };
        assert!(error(&named, &command_line)
            .contains("lock it and the joint it follows with `--lock JOINT=POSITION`"));
    }

    #[test]
    fn a_massless_link_with_inertia_is_refused_where_it_is_written() {
        let none = UrdfOptions::default();
        // The robot file's rule, so that the robot converted can be written as a robot file
        // that reads back (dh convert wrote files dh check refused).
        let massless = ARM.replace("<mass value=\"1\"/>", "<mass value=\"0\"/>");
        assert_eq!(
            error(&massless, &none),
            "arm.urdf:12:46: <link name=\"l2\">: a massless link (mass 0) must have zero inertia; give its mass, or zero the inertia"
        );
        let root = ARM.replace(
            "<link name=\"base\"/>",
            "<link name=\"base\"><inertial><mass value=\"0\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial></link>",
        );
        assert!(
            error(&root, &none).starts_with("arm.urdf:2:48: <link name=\"base\">: a massless link"),
            "{}",
            error(&root, &none)
        );
    }

    #[test]
    fn values_that_were_dropped_in_silence_are_located_errors() {
        let none = UrdfOptions::default();
        // Limits that say nothing possible.
        let limit = |text: &str| {
            ARM.replace(
                "<origin xyz=\"0.3 0 0\"/><axis xyz=\"1 0 0\"/>",
                &format!("<origin xyz=\"0.3 0 0\"/><axis xyz=\"1 0 0\"/>{text}"),
            )
        };
        let reversed = limit("<limit lower=\"1\" upper=\"-1\" velocity=\"-1\" effort=\"1\"/>");
        assert_eq!(
            error(&reversed, &none),
            "arm.urdf:10:61: <joint name=\"j2\">: <limit> lower 1 is above upper -1; write lower <= upper\n\
             arm.urdf:10:85: <joint name=\"j2\">: <limit> velocity -1 is negative; write the largest speed, > 0"
        );
        // What exporters write for "none" is none.
        let unset = limit("<limit lower=\"0\" upper=\"0\" velocity=\"0\" effort=\"0\"/>");
        let robot = parse_urdf("arm.urdf", &unset, &none).unwrap().robot;
        assert!(robot.joints[1].limits.is_empty());
        let given = limit("<limit lower=\"-0.5\" upper=\"0.5\" velocity=\"2\" effort=\"0\"/>");
        let limits = parse_urdf("arm.urdf", &given, &none).unwrap().robot.joints[1].limits;
        assert_eq!(limits.position, Some((-0.5, 0.5)));
        assert_eq!(limits.velocity, Some(2.0));
        // A negative collision radius.
        let radius = ARM.replace(
            "<link name=\"l2\">",
            "<link name=\"l2\"><collision><geometry><cylinder radius=\"-0.1\" length=\"0.2\"/></geometry></collision>",
        );
        assert_eq!(
            error(&radius, &none),
            "arm.urdf:12:58: <link name=\"l2\">: <cylinder> radius is negative (-0.1 m)"
        );
        // No mass at all: a zero mass matrix, and forward dynamics NaN.
        let inertial = |name: &str| {
            let start = ARM
                .find(&format!("<link name=\"{name}\"><inertial>"))
                .unwrap();
            let end = start + ARM[start..].find("</link>").unwrap() + "</link>".len();
            ARM[start..end].to_owned()
        };
        let weightless = ARM
            .replace(&inertial("l1"), "<link name=\"l1\"/>")
            .replace(&inertial("l2"), "<link name=\"l2\"/>");
        assert_eq!(
            error(&weightless, &none),
            "arm.urdf:1:1: the robot has no mass: no link the joints move (from `l1` on) has an <inertial> with mass or inertia, so its mass matrix is zero and forward dynamics has no solution"
        );
    }

    #[test]
    fn messages_say_what_the_value_is_and_how_to_mend_it() {
        let none = UrdfOptions::default();
        let short = ARM.replace("<axis xyz=\"0 0 1\"/>", "<axis xyz=\"1e-10 0 0\"/>");
        assert_eq!(
            error(&short, &none),
            "arm.urdf:5:28: <joint name=\"j1\">: the axis has length 1e-10, at most 1e-9, too short to trust its direction (`0.0000000001 0 0`); a moving joint needs a direction"
        );
        let dtd = format!("<?xml version=\"1.0\"?>\n<!DOCTYPE robot>\n{ARM}");
        assert!(
            error(&dtd, &none).starts_with("arm.urdf:2:1: the file has a DTD"),
            "{}",
            error(&dtd, &none)
        );
        let off_the_chain = |lock_hint| UrdfOptions {
            tip: Some("l1".into()),
            lock_hint,
            ..UrdfOptions::default()
        };
        assert!(error(ARM, &off_the_chain(LockHint::CommandLine))
            .ends_with("so lock it with `--lock JOINT=POSITION`"));
        assert!(error(ARM, &off_the_chain(LockHint::RobotFile))
            .ends_with("so lock it in the robot file (`locked:`)"));
    }

    #[test]
    fn a_locked_prismatic_joint_moves_its_child_and_joins_the_parent_body() {
        let locked = UrdfOptions {
            tip: Some("l1".into()),
            locked: vec![(
                "j2".into(),
                JointPosition {
                    radians: 0.0,
                    metres: 0.1,
                },
            )],
            ..UrdfOptions::default()
        };
        let conversion = parse_urdf("arm.urdf", ARM, &locked).unwrap();
        let link = &conversion.robot.joints[0].link;
        assert_eq!(conversion.bodies[1], ["l1", "l2"]);
        assert_eq!(link.mass, 3.0);
        // l2's mass 1 kg at x = 0.3 + 0.1 in l1's frame: the body's COM at 0.4 / 3.
        assert!((link.com.x - 0.4 / 3.0).abs() < 1e-15);
    }
}
