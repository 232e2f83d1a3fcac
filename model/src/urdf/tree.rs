//! From a URDF's tree to one serial chain of rigid bodies: the root link and everything fixed
//! (or locked) to it, then one body per moving joint from the root to the tip. Fixed and
//! locked joints merge their child links into the parent body exactly (the inertial
//! parameters about one frame add); a second moving branch is an error that names its branch
//! point, unless the robot file locks it.

mod index;

use super::pose::{axis_rotation, Pose};
use super::xml::{located, Document, Joint as XmlJoint, JointType, Shape};
use super::{JointPosition, LockHint, UrdfOptions};
use crate::angle::Angle;
use crate::chain::BodyInertia;
use crate::diagnostics::KeyPath;
use crate::diagnostics::{Location, Problem};
use crate::robot::{Capsule, Drive, Friction, Inertia, JointKind, JointLimits, Link as ModelLink};
use index::{index, path_to, roots};
use nalgebra::{Matrix3, Vector3};
use std::collections::{HashMap, HashSet};

/// A rigid body of the chain: links fixed to one another.
#[derive(Clone, Debug)]
pub struct Body {
    /// The link whose frame is the body's frame, then the links merged into it.
    pub links: Vec<String>,
    /// Each link's frame in the body's frame.
    pub poses: Vec<Pose>,
    /// The merged inertial parameters, about the body frame's origin.
    pub inertia: BodyInertia,
    /// The `<inertial>` elements that have mass or inertia: their frames in the body's
    /// frame, masses and inertias about the centre of mass (a body of one is re-expressed
    /// directly, without the round trip through the sums).
    pub parts: Vec<(Pose, f64, Inertia)>,
    /// In the body's frame, when its links' collision geometry is one cylinder, capsule or
    /// sphere.
    pub capsule: Option<Capsule>,
}

impl Body {
    pub fn pose_of(&self, link: &str) -> Option<&Pose> {
        self.links
            .iter()
            .position(|l| l == link)
            .map(|i| &self.poses[i])
    }
}

/// A joint that moves, between two bodies.
#[derive(Clone, Debug)]
pub struct ChainJoint {
    pub name: String,
    pub kind: JointKind,
    /// The joint frame (at q = 0) in the parent body's frame.
    pub frame: Pose,
    /// Unit axis in the joint frame.
    pub axis: Vector3<f64>,
    /// From `<limit>`: URDF's q is the model's, so they carry over as they are.
    pub limits: JointLimits,
    /// From `<dynamics damping friction>`: viscous and Coulomb friction, no armature.
    pub drive: Drive,
}

/// The serial chain: `bodies[0]` is the root body, `joints[i]` moves `bodies[i + 1]`.
#[derive(Clone, Debug)]
pub struct SerialChain {
    pub bodies: Vec<Body>,
    pub joints: Vec<ChainJoint>,
    /// The link the chain ends at, and the body it belongs to.
    pub tip: String,
}

struct Tree<'a> {
    document: &'a Document,
    /// Link name -> index in `document.links`.
    links: HashMap<&'a str, usize>,
    /// Link -> the joints whose parent it is, in file order.
    children: HashMap<&'a str, Vec<&'a XmlJoint>>,
    /// Link -> the joint whose child it is.
    parent: HashMap<&'a str, &'a XmlJoint>,
    locked: HashMap<&'a str, JointPosition>,
    lock_hint: LockHint,
    /// The URDF's path as the user wrote it, for the robot file a message shows.
    file: &'a str,
}

/// The chain from the root to the tip, or every problem that stops it.
pub fn serial_chain(
    document: &Document,
    options: &UrdfOptions,
    document_at: Location,
    file: &str,
) -> Result<SerialChain, Vec<Problem>> {
    let mut problems = Vec::new();
    let tree = index(document, options, file, &mut problems);
    if !problems.is_empty() {
        return Err(problems);
    }
    let root = roots(&tree, document_at)?;
    let tip_path = tip_path(&tree, options)?;
    let walk = Walk {
        tree: &tree,
        root,
        tip_path: tip_path.as_ref(),
        tip: options.tip.as_deref().unwrap_or(""),
    };
    let (mut bodies, joints) = walk.bodies_and_joints(&mut problems);
    attach_capsules(&mut bodies, options, root, &mut problems);
    if !problems.is_empty() {
        return Err(problems);
    }
    if joints.is_empty() {
        return Err(vec![located(
            document_at,
            "the chain has no moving joint (revolute, continuous or prismatic); a robot needs at least one",
        )]);
    }
    let tip = match &options.tip {
        Some(tip) => tip.clone(),
        None => bodies
            .last()
            .map(|b| b.links[0].clone())
            .unwrap_or_default(),
    };
    Ok(SerialChain {
        bodies,
        joints,
        tip,
    })
}

/// The joints from the root to the tip the options name, if they name one.
fn tip_path<'a>(
    tree: &Tree<'a>,
    options: &UrdfOptions,
) -> Result<Option<HashSet<&'a str>>, Vec<Problem>> {
    let Some(tip) = &options.tip else {
        return Ok(None);
    };
    if !tree.links.contains_key(tip.as_str()) {
        return Err(vec![Problem::at(
            &KeyPath::root().key("tip"),
            format!(
                "the tip `{tip}` is no link of the URDF; its links are {}",
                names(tree.document.links.iter().map(|l| l.name.as_str()))
            ),
        )]);
    }
    Ok(Some(path_to(tree, tip).into_iter().collect()))
}

/// The walk over the bodies from the root, along the path to the tip when there is one.
struct Walk<'t, 'a> {
    tree: &'t Tree<'a>,
    root: &'a str,
    tip_path: Option<&'t HashSet<&'a str>>,
    /// The tip as the options name it, for messages.
    tip: &'t str,
}

impl<'a> Walk<'_, 'a> {
    /// Each body takes its reference link and all that is rigidly attached; the moving joint
    /// out of it starts the next body.
    fn bodies_and_joints(&self, problems: &mut Vec<Problem>) -> (Vec<Body>, Vec<ChainJoint>) {
        let mut bodies = Vec::new();
        let mut joints = Vec::new();
        let mut reference = self.root;
        loop {
            let (body, moving) = collect_body(self.tree, reference, problems);
            let next = self.on_the_path(moving, problems);
            bodies.push(body);
            match next.as_slice() {
                [] => break,
                [joint] => {
                    let Some(chain_joint) = chain_joint(&bodies, joint, problems) else {
                        break;
                    };
                    joints.push(chain_joint);
                    reference = joint.child.as_str();
                }
                several => {
                    problems.push(branch_problem(several, self.tree.lock_hint));
                    break;
                }
            }
        }
        (bodies, joints)
    }

    /// The moving joints that lie on the path to the tip (all, without a tip); the others
    /// are a problem.
    fn on_the_path(
        &self,
        moving: Vec<&'a XmlJoint>,
        problems: &mut Vec<Problem>,
    ) -> Vec<&'a XmlJoint> {
        let Some(path) = self.tip_path else {
            return moving;
        };
        let (on, off): (Vec<&XmlJoint>, Vec<&XmlJoint>) = moving
            .into_iter()
            .partition(|j| path.contains(&j.name.as_str()));
        if !off.is_empty() {
            problems.push(located(
                off[0].at,
                format!(
                    "joint{} {} move{} but lie{} off the chain from `{}` to the tip `{}`; the base sensor carries every link, so {}",
                    plural(off.len()),
                    names(off.iter().map(|j| j.name.as_str())),
                    if off.len() == 1 { "s" } else { "" },
                    if off.len() == 1 { "s" } else { "" },
                    self.root,
                    self.tip,
                    self.tree.lock_hint.lock(
                        if off.len() == 1 { "it" } else { "them" },
                        "in the robot file (`locked:`)"
                    )
                ),
            ));
        }
        on
    }
}

/// Two or more moving joints out of one body: a tree, not one chain.
fn branch_problem(several: &[&XmlJoint], hint: LockHint) -> Problem {
    let at: Vec<&str> = several.iter().map(|j| j.parent.as_str()).collect();
    located(
        several[1].at,
        format!(
            "the URDF branches at link `{}`: joints {} both move (a tree, not one chain); {}",
            at[1],
            names(several.iter().map(|j| j.name.as_str())),
            match hint {
                LockHint::RobotFile => "write a robot file that refers to this URDF and locks the joints of every branch but one (`locked:`)".to_owned(),
                LockHint::CommandLine | LockHint::Keyword => {
                    hint.lock("the joints of every branch but one", "")
                }
            }
        ),
    )
}

/// Each capsule the options give, on the moving body its link belongs to.
fn attach_capsules(
    bodies: &mut [Body],
    options: &UrdfOptions,
    root: &str,
    problems: &mut Vec<Problem>,
) {
    for (link, capsule) in &options.capsules {
        let key = KeyPath::root().key("capsules").key(link);
        match bodies.iter().position(|b| b.pose_of(link).is_some()) {
            Some(0) => problems.push(Problem::at(
                &key,
                format!("`{link}` belongs to the root body, which does not move; only moving links have capsules"),
            )),
            Some(i) => {
                let body = &mut bodies[i];
                let pose = *body.pose_of(link).unwrap_or(&Pose::identity());
                body.capsule = Some(Capsule {
                    from: pose.point(&capsule.from),
                    to: pose.point(&capsule.to),
                    radius: capsule.radius,
                });
            }
            None => problems.push(Problem::at(
                &key,
                format!("no link `{link}` in the chain from `{root}` to the tip"),
            )),
        }
    }
}

/// Whether a joint of the tree joins its child rigidly to its parent, and with which
/// transform from the joint frame (a locked joint at its position).
fn rigid_motion(tree: &Tree, joint: &XmlJoint) -> Option<Pose> {
    if joint.kind == JointType::Fixed {
        return Some(Pose::identity());
    }
    let position = *tree.locked.get(joint.name.as_str())?;
    let axis = joint.axis.try_normalize(0.0).unwrap_or(Vector3::x());
    Some(match joint.kind {
        JointType::Prismatic => Pose {
            rotation: Matrix3::identity(),
            origin: axis * position.metres,
        },
        _ => Pose {
            rotation: axis_rotation(&axis, Angle::from_radians(position.radians)),
            origin: Vector3::zeros(),
        },
    })
}

/// The body whose frame is `reference`'s, and the moving joints out of it.
fn collect_body<'a>(
    tree: &Tree<'a>,
    reference: &'a str,
    problems: &mut Vec<Problem>,
) -> (Body, Vec<&'a XmlJoint>) {
    let mut body = Body {
        links: vec![reference.to_owned()],
        poses: vec![Pose::identity()],
        inertia: BodyInertia::zero(),
        parts: Vec::new(),
        capsule: None,
    };
    let mut shapes = Some(Vec::new());
    let mut moving = Vec::new();
    let mut stack = vec![(reference, Pose::identity())];
    while let Some((link, pose)) = stack.pop() {
        let link_data = tree.links.get(link).map(|&i| &tree.document.links[i]);
        match (link_data.and_then(|l| l.collisions.as_ref()), &mut shapes) {
            (Some(found), Some(list)) => list.extend(
                found
                    .iter()
                    .map(|c| (pose.then(&Pose::of_origin(&c.origin)), c)),
            ),
            _ => shapes = None,
        }
        if let Some(inertial) = link_data.and_then(|l| l.inertial.as_ref()) {
            let frame = pose.then(&Pose::of_origin(&inertial.origin));
            let link_inertia = ModelLink {
                mass: inertial.mass,
                com: Vector3::zeros(),
                inertia: inertial.inertia,
                capsule: None,
            };
            let part = BodyInertia::of_link(&link_inertia, &frame.rotation, &frame.origin);
            body.inertia
                .absorb(&part, &Matrix3::identity(), &Vector3::zeros());
            if inertial.mass != 0.0 || !inertial.inertia.is_zero() {
                body.parts.push((frame, inertial.mass, inertial.inertia));
            }
        }
        for joint in tree.children.get(link).into_iter().flatten().rev() {
            match rigid_motion(tree, joint) {
                Some(motion) => {
                    let child = pose.then(&Pose::of_origin(&joint.origin)).then(&motion);
                    body.links.push(joint.child.clone());
                    body.poses.push(child);
                    stack.push((joint.child.as_str(), child));
                }
                None => match joint.kind {
                    JointType::Floating | JointType::Planar => problems.push(located(
                        joint.at,
                        format!(
                            "<joint name=\"{}\">: a {} joint; the model is a fixed-base serial chain of revolute and prismatic joints (make it fixed, or leave it out)",
                            joint.name,
                            joint.kind.as_str()
                        ),
                    )),
                    _ if joint.mimic.is_some() => {
                        let mimics = match joint.mimic.as_deref() {
                            Some("") => "it has a <mimic> that names no joint (`joint=` is missing)".to_owned(),
                            other => format!("it mimics joint `{}`", other.unwrap_or_default()),
                        };
                        problems.push(located(
                            joint.at,
                            format!(
                                "<joint name=\"{}\">: {mimics}; mimic joints are not supported ({})",
                                joint.name,
                                mimic_lock(tree, joint)
                            ),
                        ))
                    }
                    _ => moving.push(*joint),
                },
            }
        }
    }
    if let Some([(pose, collision)]) = shapes.as_deref() {
        body.capsule = Some(capsule_of(pose, &collision.shape));
    }
    // The links in the order met, the reference first; `moving` in file order.
    moving.sort_by_key(|j| j.at);
    (body, moving)
}

/// How to lock a mimic joint and the joint it follows. For `dh_robot!` (a robot file), the
/// three lines of a robot file that refers to this URDF and locks both.
fn mimic_lock(tree: &Tree, joint: &XmlJoint) -> String {
    let leader = joint.mimic.as_deref().filter(|l| !l.is_empty());
    match tree.lock_hint {
        LockHint::RobotFile => {
            let file = std::path::Path::new(tree.file)
                .file_name()
                .map_or(tree.file.to_owned(), |f| f.to_string_lossy().into_owned());
            let locked = match leader {
                Some(leader) => format!("{{{leader}: 0, {}: 0}}", joint.name),
                None => format!("{{{}: 0}}", joint.name),
            };
            format!(
                "lock it and the joint it follows in a robot file beside this URDF, and name that \
                 file instead:\n    # {stem}_locked.yaml, beside {file}\n    urdf: {file}\n    locked: {locked}",
                stem = file.trim_end_matches(".urdf")
            )
        }
        hint => hint.lock("it and the joint it follows", ""),
    }
}

/// A cylinder or capsule along its frame's z axis, centred on its origin; a sphere as a
/// capsule of zero length.
fn capsule_of(pose: &Pose, shape: &Shape) -> Capsule {
    let (radius, half) = match *shape {
        Shape::Cylinder { radius, length } | Shape::Capsule { radius, length } => {
            (radius, length / 2.0)
        }
        Shape::Sphere { radius } => (radius, 0.0),
    };
    Capsule {
        from: pose.point(&Vector3::new(0.0, 0.0, -half)),
        to: pose.point(&Vector3::new(0.0, 0.0, half)),
        radius,
    }
}

/// An axis this short or shorter gives no direction: its digits are rounding.
const SHORTEST_AXIS: f64 = 1e-9;

/// The moving joint `joint`, whose parent link lies in the last body.
fn chain_joint(
    bodies: &[Body],
    joint: &XmlJoint,
    problems: &mut Vec<Problem>,
) -> Option<ChainJoint> {
    let body = bodies.last()?;
    let parent = *body.pose_of(&joint.parent)?;
    // A unit axis as written stays exact (divided by 1).
    let norm = joint.axis.norm();
    let axis = joint.axis / norm;
    if norm <= SHORTEST_AXIS {
        let what = match norm {
            0.0 => "is zero".to_owned(),
            _ => format!(
                "has length {norm:e}, at most {SHORTEST_AXIS:e}, too short to trust its direction"
            ),
        };
        problems.push(located(
            joint.axis_at,
            format!(
                "<joint name=\"{}\">: the axis {what} (`{} {} {}`); a moving joint needs a direction",
                joint.name, joint.axis.x, joint.axis.y, joint.axis.z
            ),
        ));
        return None;
    };
    Some(ChainJoint {
        name: joint.name.clone(),
        kind: if joint.kind == JointType::Prismatic {
            JointKind::Prismatic
        } else {
            JointKind::Revolute
        },
        frame: parent.then(&Pose::of_origin(&joint.origin)),
        axis,
        limits: JointLimits {
            position: match (joint.kind, joint.limit[0], joint.limit[1]) {
                (JointType::Continuous, ..) => None,
                (_, Some(low), Some(high)) if low < high => Some((low, high)),
                _ => None,
            },
            velocity: joint.limit[2].filter(|v| *v > 0.0),
            acceleration: None,
        },
        drive: Drive {
            armature: 0.0,
            friction: Friction {
                viscous: joint.dynamics[0].unwrap_or(0.0),
                coulomb: joint.dynamics[1].unwrap_or(0.0),
                ..Friction::default()
            },
        },
    })
}

fn names<'a>(items: impl Iterator<Item = &'a str>) -> String {
    items
        .map(|n| format!("`{n}`"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn plural(n: usize) -> &'static str {
    if n == 1 {
        ""
    } else {
        "s"
    }
}
