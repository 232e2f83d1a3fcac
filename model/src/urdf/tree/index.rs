//! The URDF's tree indexed by name: each link's parent and child joints and the locked
//! joints, with the problems of names, joints and locks met on the way; then its one root
//! and the path from it to a tip.

use super::{names, plural, Tree};
use crate::diagnostics::{KeyPath, Location, Problem};
use crate::urdf::xml::{located, Document, Joint as XmlJoint, JointType};
use crate::urdf::{JointPosition, UrdfOptions};
use std::collections::{HashMap, HashSet};

/// The tree's lookups, and the problems of names, joints and locks met on the way.
pub(super) fn index<'a>(
    document: &'a Document,
    options: &'a UrdfOptions,
    file: &'a str,
    problems: &mut Vec<Problem>,
) -> Tree<'a> {
    let links = link_indices(document, problems);
    let relations = joint_relations(document, &links, problems);
    let locked = locked_joints(document, options, problems);
    Tree {
        document,
        links,
        children: relations.children,
        parent: relations.parent,
        locked,
        lock_hint: options.lock_hint,
        file,
    }
}

/// Link name -> index in `document.links`, each name once.
fn link_indices<'a>(
    document: &'a Document,
    problems: &mut Vec<Problem>,
) -> HashMap<&'a str, usize> {
    let mut links = HashMap::new();
    for (i, link) in document.links.iter().enumerate() {
        if links.insert(link.name.as_str(), i).is_some() {
            problems.push(located(
                link.at,
                format!(
                    "a second <link name=\"{}\">; link names must be unique",
                    link.name
                ),
            ));
        }
    }
    links
}

/// How the joints connect the links (see `Tree`).
struct JointRelations<'a> {
    children: HashMap<&'a str, Vec<&'a XmlJoint>>,
    parent: HashMap<&'a str, &'a XmlJoint>,
}

/// Each link's child joints and parent joint; each joint named once, between two links of
/// the file, and each link with one parent.
fn joint_relations<'a>(
    document: &'a Document,
    links: &HashMap<&'a str, usize>,
    problems: &mut Vec<Problem>,
) -> JointRelations<'a> {
    let mut children: HashMap<&str, Vec<&XmlJoint>> = HashMap::new();
    let mut parent: HashMap<&str, &XmlJoint> = HashMap::new();
    let mut seen = HashMap::new();
    for joint in &document.joints {
        if seen.insert(joint.name.as_str(), ()).is_some() {
            problems.push(located(
                joint.at,
                format!(
                    "a second <joint name=\"{}\">; joint names must be unique",
                    joint.name
                ),
            ));
        }
        for (role, link) in [("parent", &joint.parent), ("child", &joint.child)] {
            if !links.contains_key(link.as_str()) {
                problems.push(located(
                    joint.at,
                    format!(
                        "<joint name=\"{}\">: its {role} `{link}` is no <link> of the file",
                        joint.name
                    ),
                ));
            }
        }
        if joint.parent == joint.child {
            problems.push(located(
                joint.at,
                format!(
                    "<joint name=\"{}\">: the link `{}` is its own parent (a loop)",
                    joint.name, joint.child
                ),
            ));
        }
        if let Some(first) = parent.insert(joint.child.as_str(), joint) {
            problems.push(located(
                joint.at,
                format!(
                    "<joint name=\"{}\">: link `{}` is already the child of joint `{}`; a link has one parent in a URDF (two make a loop)",
                    joint.name, joint.child, first.name
                ),
            ));
        }
        children
            .entry(joint.parent.as_str())
            .or_default()
            .push(joint);
    }
    JointRelations { children, parent }
}

/// The joints the options lock, each a movable joint of the URDF, at their positions.
fn locked_joints<'a>(
    document: &'a Document,
    options: &'a UrdfOptions,
    problems: &mut Vec<Problem>,
) -> HashMap<&'a str, JointPosition> {
    let mut locked = HashMap::new();
    let mut by_name: HashMap<&str, &XmlJoint> = HashMap::new();
    for joint in &document.joints {
        by_name.entry(joint.name.as_str()).or_insert(joint);
    }
    for (name, position) in &options.locked {
        let key = KeyPath::root().key("locked").key(name);
        match by_name.get(name.as_str()) {
            None => problems.push(Problem::at(
                &key,
                {
                    let joints: Vec<&str> = document.joints.iter().map(|j| j.name.as_str()).collect();
                    let hint = crate::reading::closest(name, &joints)
                        .map(|j| format!(" (did you mean `{j}`?)"))
                        .unwrap_or_default();
                    format!(
                        "`locked` names joint `{name}`, which the URDF does not have{hint}; its joints are {}",
                        names(joints.iter().copied())
                    )
                },
            )),
            Some(joint) if !movable(joint.kind) => problems.push(Problem::at(
                &key,
                format!(
                    "`locked` names joint `{name}`, a {} joint: only revolute, continuous and prismatic joints can be locked at a position",
                    joint.kind.as_str()
                ),
            )),
            Some(_) => {
                locked.insert(name.as_str(), *position);
            }
        }
    }
    locked
}

fn movable(kind: JointType) -> bool {
    matches!(
        kind,
        JointType::Revolute | JointType::Continuous | JointType::Prismatic
    )
}

/// The one link that is no joint's child.
pub(super) fn roots<'a>(tree: &Tree<'a>, document_at: Location) -> Result<&'a str, Vec<Problem>> {
    let roots: Vec<&str> = tree
        .document
        .links
        .iter()
        .map(|l| l.name.as_str())
        .filter(|l| !tree.parent.contains_key(l))
        .collect();
    match roots.as_slice() {
        [root] => {
            // Every link must hang from the root: links on a cycle have parents but no root.
            let reached = hanging_from(tree, root);
            let unreached: Vec<&str> = tree
                .document
                .links
                .iter()
                .map(|l| l.name.as_str())
                .filter(|l| !reached.contains(l))
                .collect();
            if unreached.is_empty() {
                Ok(root)
            } else {
                Err(vec![located(
                    tree.document.link(unreached[0]).map_or(document_at, |l| l.at),
                    format!(
                        "link{} {} hang{} on a loop of joints, not from the root `{root}`",
                        plural(unreached.len()),
                        names(unreached.iter().copied()),
                        if unreached.len() == 1 { "s" } else { "" }
                    ),
                )])
            }
        }
        [] => Err(vec![located(
            document_at,
            if tree.document.links.is_empty() {
                "the URDF has no <link>".to_owned()
            } else {
                "every link is some joint's child: the joints form a loop and there is no root link"
                    .to_owned()
            },
        )]),
        several => Err(vec![located(
            tree.document.link(several[1]).map_or(document_at, |l| l.at),
            format!(
                "the URDF holds {} separate trees: links {} are no joint's child; a robot has one root link",
                several.len(),
                names(several.iter().copied())
            ),
        )]),
    }
}

/// The links that hang from `root`, found in one walk down the joints (each link's walk up
/// to the root, for every link, was quadratic in a long chain).
fn hanging_from<'a>(tree: &Tree<'a>, root: &'a str) -> HashSet<&'a str> {
    let mut reached = HashSet::from([root]);
    let mut stack = vec![root];
    while let Some(link) = stack.pop() {
        for joint in tree.children.get(link).into_iter().flatten() {
            if reached.insert(joint.child.as_str()) {
                stack.push(joint.child.as_str());
            }
        }
    }
    reached
}

/// The joints from the root to `tip`.
pub(super) fn path_to<'a>(tree: &Tree<'a>, tip: &str) -> Vec<&'a str> {
    let mut path = Vec::new();
    let mut current = tip;
    while let Some(joint) = tree.parent.get(current) {
        path.push(joint.name.as_str());
        current = joint.parent.as_str();
        if path.len() > tree.document.joints.len() {
            break;
        }
    }
    path
}
