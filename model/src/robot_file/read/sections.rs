//! The sections of a D-H robot file, read into the model: the top-level keys, the units,
//! the sensor and the tool, the joints with their limits and links, the inertias and the capsules.

use super::{Fields, Reader};
use crate::angle::Angle;
use crate::diagnostics::KeyPath;
use crate::reading::{half_unit_of_last_digit, MAX_JOINTS};
use crate::robot::{
    inertia_problem, type_name_of, Capsule, Convention, Drive, Inertia, Joint, JointKind,
    JointLimits, Link, Robot, SensorPose, STANDARD_GRAVITY,
};
use crate::robot_file::yaml::Node;
use nalgebra::Vector3;

impl Reader {
    pub(super) fn robot(&mut self, node: &Node) -> Option<Robot> {
        let root = KeyPath::root();
        let fields = self.mapping(
            node,
            &root,
            &[
                "name",
                "description",
                "convention",
                "units",
                "gravity",
                "sensor",
                "tool",
                "base",
                "joints",
            ],
        )?;
        if let Some(units) = fields.get("units") {
            self.units(units, &root.key("units"));
        }
        let name = self
            .required(&fields, "name")
            .and_then(|n| self.string(n, &root.key("name")));
        let type_name = name.as_ref().and_then(|name| match type_name_of(name) {
            Ok(t) => Some(t),
            Err(message) => {
                self.problem(&root.key("name"), message);
                None
            }
        });
        let description = fields
            .get("description")
            .and_then(|d| self.string(d, &root.key("description")));
        let convention = self
            .required(&fields, "convention")
            .and_then(|c| self.choice(c, &root.key("convention"), &["modified", "standard"]))
            .map(|i| [Convention::Modified, Convention::Standard][i]);
        let gravity = match fields.get("gravity") {
            Some(g) => self.vector(g, &root.key("gravity")).map(Vector3::from),
            None => Some(Vector3::new(0.0, 0.0, -STANDARD_GRAVITY)),
        };
        let sensor = match fields.get("sensor") {
            Some(s) => self.sensor(s, &root.key("sensor")),
            None => Some(SensorPose::identity()),
        };
        // The tool's pose in {N} reads as the sensor's in {0} does.
        let tool = match fields.get("tool") {
            Some(t) => self.sensor(t, &root.key("tool")),
            None => Some(SensorPose::identity()),
        };
        let base = match fields.get("base") {
            Some(b) => self.link(b, &root.key("base"), false).map(Some),
            None => Some(None),
        };
        let joints = self
            .required(&fields, "joints")
            .and_then(|j| self.joints(j, &root.key("joints")));
        Some(Robot {
            name: name?,
            type_name: type_name?,
            description,
            convention: convention?,
            gravity: gravity?,
            sensor: sensor?,
            tool: tool?,
            base: base?,
            joints: joints?,
        })
    }

    pub(super) fn units(&mut self, node: &Node, path: &KeyPath) {
        let Some(fields) = self.mapping(node, path, &["length", "angle", "inertia"]) else {
            return;
        };
        if let Some(n) = fields.get("length") {
            if let Some(i) = self.choice(n, &path.key("length"), &["m", "mm"]) {
                self.units.per_metre = [1.0, 1e3][i];
            }
        }
        if let Some(n) = fields.get("angle") {
            if let Some(i) = self.choice(n, &path.key("angle"), &["rad", "deg"]) {
                self.units.degrees = i == 1;
            }
        }
        if let Some(n) = fields.get("inertia") {
            if let Some(i) = self.choice(n, &path.key("inertia"), &["kg*m^2", "kg*mm^2"]) {
                self.units.per_kg_m2 = [1.0, 1e6][i];
            }
        }
    }

    pub(super) fn sensor(&mut self, node: &Node, path: &KeyPath) -> Option<SensorPose> {
        let fields = self.mapping(node, path, &["origin", "rpy"])?;
        let origin = match fields.get("origin") {
            Some(o) => self.length_vector(o, &path.key("origin")),
            None => Some(Vector3::zeros()),
        };
        let rpy = match fields.get("rpy") {
            Some(r) => self
                .vector(r, &path.key("rpy"))
                .map(|v| v.map(|a| self.to_angle(a))),
            None => Some([Angle::ZERO; 3]),
        };
        Some(SensorPose {
            origin: origin?,
            rpy: rpy?,
        })
    }

    fn joints(&mut self, node: &Node, path: &KeyPath) -> Option<Vec<Joint>> {
        let Node::Seq(items) = node else {
            self.problem(
                path,
                format!("expected a list of joints, found {}", node.kind()),
            );
            return None;
        };
        if items.is_empty() {
            self.problem(path, "a robot needs at least one joint, found none");
            return None;
        }
        if items.len() > MAX_JOINTS {
            self.problem(
                path,
                format!(
                    "{} joints: the largest robot supported has {MAX_JOINTS} (its generated code is tested to build, debug builds included)",
                    items.len()
                ),
            );
            return None;
        }
        let joints: Vec<Option<Joint>> = items
            .iter()
            .enumerate()
            .map(|(i, item)| self.joint(item, &path.index(i), i))
            .collect();
        let joints: Vec<Joint> = joints.into_iter().collect::<Option<_>>()?;
        for (i, joint) in joints.iter().enumerate() {
            if let Some(first) = joints[..i].iter().position(|j| j.name == joint.name) {
                self.problem(
                    &path.index(i).key("name"),
                    format!(
                        "joint name `{}` is already used by joints[{first}]",
                        joint.name
                    ),
                );
            }
        }
        Some(joints)
    }

    fn joint(&mut self, node: &Node, path: &KeyPath, index: usize) -> Option<Joint> {
        let fields = self.mapping(
            node,
            path,
            &[
                "name", "type", "alpha", "a", "d", "theta", "link", "limits", "drive",
            ],
        )?;
        let name = match fields.get("name") {
            Some(n) => self.string(n, &path.key("name")),
            None => Some(format!("joint{}", index + 1)),
        };
        let kind = self
            .required(&fields, "type")
            .and_then(|t| self.choice(t, &path.key("type"), &["revolute", "prismatic"]))
            .map(|i| [JointKind::Revolute, JointKind::Prismatic][i]);
        let alpha = self
            .required(&fields, "alpha")
            .and_then(|n| self.angle(n, &path.key("alpha")));
        let a = self
            .required(&fields, "a")
            .and_then(|n| self.number(n, &path.key("a")));
        let d = self
            .required(&fields, "d")
            .and_then(|n| self.number(n, &path.key("d")));
        let theta = self
            .required(&fields, "theta")
            .and_then(|n| self.angle(n, &path.key("theta")));
        let link = self
            .required(&fields, "link")
            .and_then(|l| self.link(l, &path.key("link"), true));
        let limits = match (fields.get("limits"), kind) {
            (Some(l), Some(kind)) => self.limits(l, &path.key("limits"), kind),
            _ => Some(JointLimits::default()),
        };
        let drive = match fields.get("drive") {
            Some(d) => self.drive(d, &path.key("drive")),
            None => Some(Drive::default()),
        };
        Some(Joint {
            name: name?,
            kind: kind?,
            alpha: alpha?,
            a: a? / self.units.per_metre,
            d: d? / self.units.per_metre,
            theta: theta?,
            link: link?,
            limits: limits?,
            drive: drive?,
        })
    }

    /// Format 1.2: `drive: {armature, friction: {viscous, coulomb, offset, smoothing}}`, each
    /// optional, always in SI units (the joint state's: rad/s or m/s), whatever `units` says.
    fn drive(&mut self, node: &Node, path: &KeyPath) -> Option<Drive> {
        let fields = self.mapping(node, path, &["armature", "friction"])?;
        let mut drive = Drive::default();
        let mut complete = self.drive_term(
            &fields,
            path,
            "armature",
            Sign::NonNegative,
            &mut drive.armature,
        );
        if let Some(friction) = fields.get("friction") {
            let at = path.key("friction");
            let keys = ["viscous", "coulomb", "offset", "smoothing"];
            match self.mapping(friction, &at, &keys) {
                Some(f) => {
                    let law = &mut drive.friction;
                    let terms = [
                        ("viscous", Sign::NonNegative, &mut law.viscous),
                        ("coulomb", Sign::NonNegative, &mut law.coulomb),
                        ("offset", Sign::Any, &mut law.offset),
                        ("smoothing", Sign::Positive, &mut law.smoothing),
                    ];
                    for (key, sign, slot) in terms {
                        complete &= self.drive_term(&f, &at, key, sign, slot);
                    }
                }
                None => complete = false,
            }
        }
        complete.then_some(drive)
    }

    /// One number of the drive, if present, into `slot`; whether it was good (or absent).
    fn drive_term(
        &mut self,
        fields: &Fields,
        path: &KeyPath,
        key: &str,
        sign: Sign,
        slot: &mut f64,
    ) -> bool {
        let Some(node) = fields.get(key) else {
            return true;
        };
        let at = path.key(key);
        match self.number(node, &at) {
            Some(v) if sign.admits(v) => {
                *slot = v;
                true
            }
            Some(v) => {
                self.problem(&at, format!("must be {}, found {v}", sign.words()));
                false
            }
            None => false,
        }
    }

    /// Format 1.1: `limits: {position: [low, high], velocity, acceleration}`, each optional,
    /// in the file's angle unit (revolute) or length unit (prismatic), per s and per s^2.
    fn limits(&mut self, node: &Node, path: &KeyPath, kind: JointKind) -> Option<JointLimits> {
        let fields = self.mapping(node, path, &["position", "velocity", "acceleration"])?;
        let si = |this: &Self, v: f64| match kind {
            JointKind::Revolute if this.units.degrees => v.to_radians(),
            JointKind::Revolute => v,
            JointKind::Prismatic => v / this.units.per_metre,
        };
        let mut limits = JointLimits::default();
        let mut complete = true;
        if let Some(range) = fields.get("position") {
            let at = path.key("position");
            match range {
                Node::Seq(items) if items.len() == 2 => {
                    let low = self.number(&items[0], &at.index(0));
                    let high = self.number(&items[1], &at.index(1));
                    match (low, high) {
                        (Some(low), Some(high)) if low < high => {
                            limits.position = Some((si(self, low), si(self, high)));
                        }
                        (Some(low), Some(high)) => {
                            self.problem(&at, format!("the range [{low}, {high}] is empty: write [low, high] with low < high"));
                            complete = false;
                        }
                        _ => complete = false,
                    }
                }
                other => {
                    self.problem(&at, format!("expected [low, high], found {}", other.kind()));
                    complete = false;
                }
            }
        }
        for (key, slot) in [
            ("velocity", &mut limits.velocity),
            ("acceleration", &mut limits.acceleration),
        ] {
            if let Some(n) = fields.get(key) {
                match self.number(n, &path.key(key)) {
                    Some(v) if v > 0.0 => *slot = Some(si(self, v)),
                    Some(v) => {
                        self.problem(&path.key(key), format!("must be > 0, found {v}"));
                        complete = false;
                    }
                    None => complete = false,
                }
            }
        }
        complete.then_some(limits)
    }

    fn link(&mut self, node: &Node, path: &KeyPath, moving: bool) -> Option<Link> {
        let allowed: &[&str] = if moving {
            &["mass", "com", "inertia", "capsule"]
        } else {
            &["mass", "com", "inertia"]
        };
        let fields = self.mapping(node, path, allowed)?;
        let mass = self
            .required(&fields, "mass")
            .and_then(|n| self.number(n, &path.key("mass")));
        if let Some(m) = mass.filter(|m| *m < 0.0) {
            self.problem(
                &path.key("mass"),
                format!("mass must be >= 0 kg, found {m}"),
            );
        }
        let com = self
            .required(&fields, "com")
            .and_then(|n| self.length_vector(n, &path.key("com")));
        let inertia = self
            .required(&fields, "inertia")
            .and_then(|n| self.inertia(n, &path.key("inertia")));
        if let (Some(m), Some(i)) = (mass, inertia) {
            if m == 0.0 && !i.0.is_zero() {
                self.problem(
                    &path.key("inertia"),
                    "a massless link (mass 0) must have zero inertia",
                );
            } else if let Some(message) = inertia_problem(&i.0, i.1) {
                self.problem(&path.key("inertia"), message);
            }
        }
        let inertia = inertia.map(|(i, _)| i);
        let capsule = match fields.get("capsule") {
            Some(c) => self.capsule(c, &path.key("capsule")).map(Some),
            None => Some(None),
        };
        Some(Link {
            mass: mass.filter(|m| *m >= 0.0)?,
            com: com?,
            inertia: inertia?,
            capsule: capsule?,
        })
    }

    /// The tensor, and how far rounding at the digits written can move its principal moments
    /// (SI units).
    fn inertia(&mut self, node: &Node, path: &KeyPath) -> Option<(Inertia, f64)> {
        const KEYS: [&str; 6] = ["xx", "yy", "zz", "xy", "xz", "yz"];
        let fields = self.mapping(node, path, &KEYS)?;
        let mut values = [0.0; 6];
        let mut rounding = 0.0;
        let mut complete = true;
        for (i, key) in KEYS.iter().enumerate() {
            let value = if i < 3 {
                self.required(&fields, key)
                    .and_then(|n| self.number(n, &path.key(key)))
            } else {
                match fields.get(key) {
                    Some(n) => self.number(n, &path.key(key)),
                    None => Some(0.0),
                }
            };
            match value {
                Some(v) => {
                    values[i] = v / self.units.per_kg_m2;
                    // A product of inertia stands twice in the tensor.
                    let weight = if i < 3 { 1.0 } else { 2.0 };
                    rounding += weight * half_unit_of_last_digit(v) / self.units.per_kg_m2;
                }
                None => complete = false,
            }
        }
        let [xx, yy, zz, xy, xz, yz] = values;
        complete.then_some((
            Inertia {
                xx,
                yy,
                zz,
                xy,
                xz,
                yz,
            },
            rounding,
        ))
    }

    pub(super) fn capsule(&mut self, node: &Node, path: &KeyPath) -> Option<Capsule> {
        let fields = self.mapping(node, path, &["from", "to", "radius"])?;
        let from = self
            .required(&fields, "from")
            .and_then(|n| self.length_vector(n, &path.key("from")));
        let to = self
            .required(&fields, "to")
            .and_then(|n| self.length_vector(n, &path.key("to")));
        let radius = self
            .required(&fields, "radius")
            .and_then(|n| self.number(n, &path.key("radius")));
        if let Some(r) = radius.filter(|r| *r <= 0.0) {
            self.problem(
                &path.key("radius"),
                format!("capsule radius must be > 0, found {r}"),
            );
        }
        Some(Capsule {
            from: from?,
            to: to?,
            radius: radius.filter(|r| *r > 0.0)? / self.units.per_metre,
        })
    }
}

/// What a drive term may be.
#[derive(Clone, Copy)]
enum Sign {
    Any,
    NonNegative,
    Positive,
}

impl Sign {
    fn admits(self, v: f64) -> bool {
        match self {
            Sign::Any => true,
            Sign::NonNegative => v >= 0.0,
            Sign::Positive => v > 0.0,
        }
    }

    fn words(self) -> &'static str {
        match self {
            Sign::Any => "a number",
            Sign::NonNegative => ">= 0",
            Sign::Positive => "> 0",
        }
    }
}
