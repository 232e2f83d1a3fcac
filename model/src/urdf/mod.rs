//! URDF robots: the serial chain from the root link to the tip, converted exactly to a
//! modified D-H [`Robot`] (`docs/urdf.md` of the repository). The XML is read with
//! `roxmltree`, which keeps every element's position for messages; meshes and `package://`
//! paths are never read.

mod convert;
mod pose;
mod tree;
mod xml;

pub use pose::Pose;

use crate::diagnostics::{FileError, Location, Problem};
use crate::model::{type_name_of, Capsule, Convention, Robot, STANDARD_GRAVITY};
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
    let document = xml::read(text).map_err(fail)?;
    let robot_at = Location { line: 1, column: 1 };
    let robot_at = text
        .find("<robot")
        .map(|byte| location_of(text, byte))
        .unwrap_or(robot_at);
    let chain = tree::serial_chain(&document, options, robot_at).map_err(fail)?;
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
    if chain.joints.len() > crate::description::MAX_JOINTS {
        return Err(fail(vec![xml::located(
            robot_at,
            format!(
                "the chain has {} moving joints; at most {} are supported",
                chain.joints.len(),
                crate::description::MAX_JOINTS
            ),
        )]));
    }
    let gravity = options
        .gravity
        .unwrap_or(Vector3::new(0.0, 0.0, -STANDARD_GRAVITY));
    let sensor = options.sensor.unwrap_or_else(Pose::identity);
    let converted = convert::to_dh(&chain, &gravity, &sensor)
        .map_err(|why| fail(vec![xml::located(robot_at, why)]))?;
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
            base: converted.base,
            joints: converted.joints,
        },
        root,
        tip: chain.tip.clone(),
        bodies: chain.bodies.iter().map(|b| b.links.clone()).collect(),
        tip_in_flange: converted.tip_in_flange,
    })
}

fn location_of(text: &str, byte: usize) -> Location {
    let before = &text[..byte];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    Location { line, column }
}
