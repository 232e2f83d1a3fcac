//! Format 1.1: a robot file that refers to a URDF (`urdf:`) and says what the URDF cannot:
//! which joints are locked, which link is the tip, where the sensor is, the name and the
//! capsules (`docs/urdf.md`).

use super::{Fields, Reader, UrdfReference};
use crate::diagnostics::KeyPath;
use crate::robot_file::yaml::Node;
use crate::urdf::{JointPosition, LockHint, Pose, UrdfOptions};
use nalgebra::Vector3;

/// The keys of a file that refers to a URDF.
const KEYS: [&str; 9] = [
    "urdf",
    "name",
    "description",
    "units",
    "gravity",
    "sensor",
    "tip",
    "locked",
    "capsules",
];

/// Keys of a D-H robot file that the URDF answers.
const FROM_URDF: [&str; 3] = ["convention", "base", "joints"];

impl Reader {
    pub(super) fn urdf_reference(&mut self, node: &Node) -> Option<UrdfReference> {
        let root = KeyPath::root();
        let mut allowed = KEYS.to_vec();
        allowed.extend(FROM_URDF);
        let fields = self.mapping(node, &root, &allowed)?;
        for key in FROM_URDF {
            if fields.get(key).is_some() {
                self.problem(
                    &root.key(key),
                    format!("`{key}` comes from the URDF; a file with `urdf` cannot set it"),
                );
            }
        }
        if let Some(units) = fields.get("units") {
            self.units(units, &root.key("units"));
        }
        let urdf = fields
            .get("urdf")
            .and_then(|u| self.string(u, &root.key("urdf")));
        if let Some(path) = &urdf {
            if !path.ends_with(".urdf") {
                self.problem(&root.key("urdf"), format!("`{path}` is not a `.urdf` file"));
            }
        }
        let text = |this: &mut Self, key: &str| {
            fields.get(key).and_then(|n| this.string(n, &root.key(key)))
        };
        let name = text(self, "name");
        let description = text(self, "description");
        let tip = text(self, "tip");
        let gravity = match fields.get("gravity") {
            Some(g) => self
                .vector(g, &root.key("gravity"))
                .map(|v| Some(Vector3::from(v))),
            None => Some(None),
        };
        let sensor = match fields.get("sensor") {
            Some(s) => self.sensor(s, &root.key("sensor")).map(|pose| {
                Some(Pose {
                    rotation: pose.rotation(),
                    origin: pose.origin,
                })
            }),
            None => Some(None),
        };
        let locked = self.locked(&fields);
        let capsules = self.urdf_capsules(&fields);
        Some(UrdfReference {
            urdf: urdf?,
            options: UrdfOptions {
                name,
                description,
                tip,
                locked: locked?,
                sensor: sensor?,
                gravity: gravity?,
                capsules: capsules?,
                lock_hint: LockHint::RobotFile,
            },
        })
    }

    /// `locked: {joint: position}`, in the file's angle unit (revolute and continuous
    /// joints) or length unit (prismatic ones): which one applies is known from the URDF.
    fn locked(&mut self, fields: &Fields) -> Option<Vec<(String, JointPosition)>> {
        let Some(node) = fields.get("locked") else {
            return Some(Vec::new());
        };
        let path = KeyPath::root().key("locked");
        let Node::Map(entries) = node else {
            self.problem(
                &path,
                format!(
                    "expected a mapping of joint names to positions, found {}",
                    node.kind()
                ),
            );
            return None;
        };
        let mut locked = Vec::new();
        for (joint, value) in entries {
            let value = self.number(value, &path.key(joint))?;
            locked.push((
                joint.clone(),
                JointPosition {
                    radians: self.to_angle(value).radians(),
                    metres: value / self.units.per_metre,
                },
            ));
        }
        Some(locked)
    }

    /// `capsules: {link: {from, to, radius}}`, in that link's URDF frame.
    fn urdf_capsules(&mut self, fields: &Fields) -> Option<Vec<(String, dh_core::Capsule)>> {
        let Some(node) = fields.get("capsules") else {
            return Some(Vec::new());
        };
        let path = KeyPath::root().key("capsules");
        let Node::Map(entries) = node else {
            self.problem(
                &path,
                format!(
                    "expected a mapping of link names to capsules, found {}",
                    node.kind()
                ),
            );
            return None;
        };
        let mut capsules = Vec::new();
        for (link, value) in entries {
            capsules.push((link.clone(), self.capsule(value, &path.key(link))?));
        }
        Some(capsules)
    }
}
