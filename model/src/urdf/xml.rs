//! A URDF's XML read into plain values, each element keeping its place in the file for
//! messages. Only what the dynamics needs is read: links' `<inertial>`, joints' type,
//! parent, child, `<origin>`, `<axis>` and `<mimic>`, and collision cylinders, capsules and
//! spheres. Meshes, materials, transmissions and extension elements (`<gazebo>`,
//! `<ros2_control>`) are never looked at.

use super::positions::Positions;
use crate::diagnostics::{KeyPath, Location, Problem};
use crate::reading::half_unit_of_last_digit;
use crate::robot::Inertia;
use nalgebra::Vector3;

/// An `<origin xyz rpy>`: the child frame's position and roll, pitch, yaw in the parent's.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Origin {
    pub xyz: Vector3<f64>,
    pub rpy: [f64; 3],
}

#[derive(Clone, Debug, PartialEq)]
pub struct Inertial {
    pub origin: Origin,
    pub mass: f64,
    /// About the centre of mass, in the `<inertial><origin>` frame.
    pub inertia: Inertia,
    /// How far rounding at the digits written can move the principal moments.
    pub rounding: f64,
    pub at: Location,
}

/// Collision geometry the capsule model can take: a sphere is a capsule of zero length.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// Along the z axis of `origin`, centred on it.
    Cylinder {
        radius: f64,
        length: f64,
    },
    Capsule {
        radius: f64,
        length: f64,
    },
    Sphere {
        radius: f64,
    },
}

#[derive(Clone, Debug, PartialEq)]
pub struct Collision {
    pub origin: Origin,
    pub shape: Shape,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Link {
    pub name: String,
    /// `None`: a massless link, as URDF defines a link without `<inertial>`.
    pub inertial: Option<Inertial>,
    /// Only the shapes listed in [`Shape`]; `None` when the link has other collision geometry.
    pub collisions: Option<Vec<Collision>>,
    pub at: Location,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointType {
    Revolute,
    Continuous,
    Prismatic,
    Fixed,
    Floating,
    Planar,
}

impl JointType {
    const NAMES: [(&'static str, JointType); 6] = [
        ("revolute", JointType::Revolute),
        ("continuous", JointType::Continuous),
        ("prismatic", JointType::Prismatic),
        ("fixed", JointType::Fixed),
        ("floating", JointType::Floating),
        ("planar", JointType::Planar),
    ];

    pub fn as_str(self) -> &'static str {
        Self::NAMES
            .iter()
            .find(|(_, t)| *t == self)
            .map_or("?", |(n, _)| n)
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    pub name: String,
    pub kind: JointType,
    pub parent: String,
    pub child: String,
    pub origin: Origin,
    /// As written (URDF's default `1 0 0` when absent); not yet normalised.
    pub axis: Vector3<f64>,
    pub axis_at: Location,
    /// The joint it mimics, if it has `<mimic>` (empty when `<mimic>` names none).
    pub mimic: Option<String>,
    /// `<limit lower upper velocity>`, each optional (`effort` is not read).
    pub limit: [Option<f64>; 3],
    /// `<dynamics damping friction>`, each optional: viscous and Coulomb friction.
    pub dynamics: [Option<f64>; 2],
    pub at: Location,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Document {
    pub name: String,
    pub links: Vec<Link>,
    pub joints: Vec<Joint>,
}

impl Document {
    pub fn link(&self, name: &str) -> Option<&Link> {
        self.links.iter().find(|l| l.name == name)
    }
}

/// Larger numbers are no physical robot's (as in robot files).
const MAX_MAGNITUDE: f64 = 1e12;

/// More attributes than this on one element are refused before roxmltree parses the file:
/// it checks each attribute against the element's others, so 65 000 attributes on one
/// element cost seconds. A URDF element has at most a dozen.
const MAX_ATTRIBUTES: usize = 256;

/// The first start tag with more than [`MAX_ATTRIBUTES`] attributes: where it starts and how
/// many it has. One pass over the text; comments, CDATA, processing instructions and
/// declarations are skipped, quoted values are not looked into.
fn crowded_element(text: &str) -> Option<(usize, usize)> {
    let bytes = text.as_bytes();
    let skip_past = |from: usize, end: &str| {
        text[from..]
            .find(end)
            .map_or(bytes.len(), |i| from + i + end.len())
    };
    let mut i = 0;
    while let Some(offset) = text[i..].find('<') {
        let start = i + offset;
        let rest = &text[start..];
        i = if rest.starts_with("<!--") {
            skip_past(start, "-->")
        } else if rest.starts_with("<![CDATA[") {
            skip_past(start, "]]>")
        } else if rest.starts_with("<?") {
            skip_past(start, "?>")
        } else if rest.starts_with("<!") || rest.starts_with("</") {
            skip_past(start, ">")
        } else {
            let mut j = start + 1;
            let mut attributes = 0;
            while j < bytes.len() && bytes[j] != b'>' {
                match bytes[j] {
                    quote @ (b'"' | b'\'') => {
                        j = bytes[j + 1..]
                            .iter()
                            .position(|&b| b == quote)
                            .map_or(bytes.len(), |k| j + 1 + k);
                    }
                    b'=' => attributes += 1,
                    _ => {}
                }
                j += 1;
            }
            if attributes > MAX_ATTRIBUTES {
                return Some((start, attributes));
            }
            j.min(bytes.len())
        };
    }
    None
}

/// Reads the XML; every problem found is returned, each with its line and column.
pub fn read(text: &str, positions: &Positions) -> Result<Document, Vec<Problem>> {
    if let Some((start, attributes)) = crowded_element(text) {
        return Err(vec![located(
            positions.location(start),
            format!(
                "an element with {attributes} attributes; at most {MAX_ATTRIBUTES} are read (a URDF element has a few)"
            ),
        )]);
    }
    let document = roxmltree::Document::parse(text).map_err(|e| {
        let pos = e.pos();
        let at = match e {
            // roxmltree gives no position for these; the DTD is where the file says so.
            roxmltree::Error::DtdDetected => positions.location(text.find("<!DOCTYPE").unwrap_or(0)),
            _ => Location {
                line: pos.row as usize,
                column: pos.col as usize,
            },
        };
        let message = match e {
            roxmltree::Error::DtdDetected => "the file has a DTD (<!DOCTYPE ...>), which is not read (its entities could expand without bound); a URDF needs none: remove it".to_owned(),
            _ => format!("malformed XML: {}", xml_message(&e)),
        };
        vec![located(at, message)]
    })?;
    let mut reader = Reader {
        document: &document,
        positions,
        problems: Vec::new(),
    };
    let result = reader.robot();
    match result {
        Some(robot) if reader.problems.is_empty() => Ok(robot),
        _ => Err(reader.problems),
    }
}

/// roxmltree's message without its own trailing ` at L:C` (the location is reported apart).
fn xml_message(e: &roxmltree::Error) -> String {
    let text = e.to_string();
    match text.rsplit_once(" at ") {
        Some((message, place)) if place.chars().all(|c| c.is_ascii_digit() || c == ':') => {
            message.to_owned()
        }
        _ => text,
    }
}

pub fn located(at: Location, message: impl Into<String>) -> Problem {
    let mut problem = Problem::at(&KeyPath::root(), message);
    problem.location = Some(at);
    problem
}

struct Reader<'a, 'input> {
    document: &'a roxmltree::Document<'input>,
    positions: &'a Positions<'a>,
    problems: Vec<Problem>,
}

type Node<'a, 'input> = roxmltree::Node<'a, 'input>;

/// `<link name="x">`, as messages name an element.
fn describe(node: Node) -> String {
    match node.attribute("name") {
        Some(name) => format!("<{} name=\"{name}\">", node.tag_name().name()),
        None => format!("<{}>", node.tag_name().name()),
    }
}

impl<'a, 'input> Reader<'a, 'input> {
    fn at(&self, node: Node) -> Location {
        self.position(node.range().start)
    }

    fn position(&self, byte: usize) -> Location {
        self.positions.location(byte)
    }

    fn problem(&mut self, node: Node, message: impl Into<String>) {
        let at = self.at(node);
        self.problems.push(located(at, message));
    }

    /// A required attribute's text.
    fn required(&mut self, node: Node<'a, 'input>, attribute: &str) -> Option<&'a str> {
        let value = node.attribute(attribute);
        if value.is_none() {
            self.problem(
                node,
                format!("{}: missing attribute `{attribute}`", describe(node)),
            );
        }
        value
    }

    fn numbers<const N: usize>(
        &mut self,
        node: Node<'a, 'input>,
        attribute: &str,
        default: [f64; N],
    ) -> Option<[f64; N]> {
        let Some(attr) = node.attribute_node(attribute) else {
            return Some(default);
        };
        let at = self.position(attr.range_value().start);
        let words: Vec<&str> = attr.value().split_whitespace().collect();
        if words.len() != N {
            self.problems.push(located(
                at,
                format!(
                    "{}: `{attribute}` must hold {N} number{}, found `{}`",
                    describe(node),
                    if N == 1 { "" } else { "s" },
                    attr.value()
                ),
            ));
            return None;
        }
        let mut values = [0.0; N];
        for (value, word) in values.iter_mut().zip(&words) {
            match word.parse::<f64>() {
                Ok(v) if v.is_finite() && v.abs() <= MAX_MAGNITUDE => *value = v,
                Ok(v) if v.is_finite() => {
                    self.problems.push(located(
                        at,
                        format!(
                            "{}: `{attribute}`: {v:e} is too large to be a physical value (at most {MAX_MAGNITUDE:e} in magnitude)",
                            describe(node)
                        ),
                    ));
                    return None;
                }
                _ => {
                    self.problems.push(located(
                        at,
                        format!(
                            "{}: `{attribute}`: `{word}` is not a finite number",
                            describe(node)
                        ),
                    ));
                    return None;
                }
            }
        }
        Some(values)
    }

    fn number(&mut self, node: Node<'a, 'input>, attribute: &str) -> Option<f64> {
        self.required(node, attribute)?;
        self.numbers::<1>(node, attribute, [0.0]).map(|[v]| v)
    }

    fn child(&mut self, node: Node<'a, 'input>, tag: &str) -> Option<Node<'a, 'input>> {
        let mut found = node.children().filter(|c| c.has_tag_name(tag));
        let first = found.next();
        if let Some(second) = found.next() {
            self.problem(
                second,
                format!("{}: a second <{tag}>; URDF allows one", describe(node)),
            );
        }
        first
    }

    fn origin(&mut self, parent: Node<'a, 'input>) -> Option<Origin> {
        let Some(origin) = self.child(parent, "origin") else {
            return Some(Origin::default());
        };
        let xyz = self.numbers(origin, "xyz", [0.0; 3]);
        let rpy = self.numbers(origin, "rpy", [0.0; 3]);
        Some(Origin {
            xyz: Vector3::from(xyz?),
            rpy: rpy?,
        })
    }

    fn robot(&mut self) -> Option<Document> {
        let root = self.document.root_element();
        if !root.has_tag_name("robot") {
            self.problem(
                root,
                format!(
                    "the root element is <{}>; a URDF's is <robot>",
                    root.tag_name().name()
                ),
            );
            return None;
        }
        let name = self.required(root, "name").map(str::to_owned);
        let mut links = Vec::new();
        let mut joints = Vec::new();
        for element in root.children().filter(Node::is_element) {
            match element.tag_name().name() {
                "link" => links.extend(self.link(element)),
                "joint" => joints.extend(self.joint(element)),
                _ => {}
            }
        }
        Some(Document {
            name: name?,
            links,
            joints,
        })
    }

    fn link(&mut self, node: Node<'a, 'input>) -> Option<Link> {
        let name = self.required(node, "name")?.to_owned();
        let inertial = match self.child(node, "inertial") {
            Some(inertial) => Some(self.inertial(node, inertial)?),
            None => None,
        };
        let collisions = self.collisions(node);
        Some(Link {
            name,
            inertial,
            collisions,
            at: self.at(node),
        })
    }

    fn inertial(&mut self, link: Node<'a, 'input>, node: Node<'a, 'input>) -> Option<Inertial> {
        let origin = self.origin(node);
        let mass_node = self.child(node, "mass");
        let inertia_node = self.child(node, "inertia");
        let (Some(mass_node), Some(inertia_node)) = (mass_node, inertia_node) else {
            self.problem(
                node,
                format!(
                    "{}: <inertial> needs <mass value> and <inertia ixx ixy ixz iyy iyz izz>",
                    describe(link)
                ),
            );
            return None;
        };
        let mass = self.number(mass_node, "value");
        if let Some(m) = mass {
            if m < 0.0 {
                self.problem(
                    mass_node,
                    format!("{}: the mass is negative ({m} kg)", describe(link)),
                );
            }
        }
        const KEYS: [&str; 6] = ["ixx", "iyy", "izz", "ixy", "ixz", "iyz"];
        let mut values = [0.0; 6];
        let mut rounding = 0.0;
        let mut complete = true;
        for (i, key) in KEYS.iter().enumerate() {
            match self.number(inertia_node, key) {
                Some(v) => {
                    values[i] = v;
                    let weight = if i < 3 { 1.0 } else { 2.0 };
                    rounding += weight * half_unit_of_last_digit(v);
                }
                None => complete = false,
            }
        }
        let [xx, yy, zz, xy, xz, yz] = values;
        let inertia = Inertia {
            xx,
            yy,
            zz,
            xy,
            xz,
            yz,
        };
        if complete && mass == Some(0.0) && !inertia.is_zero() {
            // The robot file's rule, so that what is read here can be written as one.
            self.problem(
                inertia_node,
                format!(
                    "{}: a massless link (mass 0) must have zero inertia; give its mass, or zero the inertia",
                    describe(link)
                ),
            );
        } else if complete {
            if let Some(why) = crate::robot::inertia_problem(&inertia, rounding) {
                self.problem(
                    inertia_node,
                    format!("{}: the inertia is impossible: {why}", describe(link)),
                );
            }
        }
        if !complete {
            return None;
        }
        Some(Inertial {
            origin: origin?,
            mass: mass.filter(|m| *m >= 0.0)?,
            inertia,
            rounding,
            at: self.at(node),
        })
    }

    /// The link's collision shapes, or `None` if any is of another kind (meshes, boxes).
    fn collisions(&mut self, link: Node<'a, 'input>) -> Option<Vec<Collision>> {
        let mut shapes = Vec::new();
        for collision in link.children().filter(|c| c.has_tag_name("collision")) {
            let geometry = collision.children().find(|c| c.has_tag_name("geometry"))?;
            let shape = geometry.children().find(Node::is_element)?;
            let tag = shape.tag_name().name();
            // Absent: no capsule; negative: an error, not a shape quietly left out.
            let read = |this: &mut Self, key: &str| -> Option<f64> {
                shape.attribute(key)?;
                let [v] = this.numbers::<1>(shape, key, [0.0])?;
                if v < 0.0 {
                    let at = this.attribute_at(shape, key);
                    this.problems.push(located(
                        at,
                        format!("{}: <{tag}> {key} is negative ({v} m)", describe(link)),
                    ));
                }
                (v >= 0.0).then_some(v)
            };
            let shape = match tag {
                "cylinder" => Shape::Cylinder {
                    radius: read(self, "radius")?,
                    length: read(self, "length")?,
                },
                "capsule" => Shape::Capsule {
                    radius: read(self, "radius")?,
                    length: read(self, "length")?,
                },
                "sphere" => Shape::Sphere {
                    radius: read(self, "radius")?,
                },
                _ => return None,
            };
            let origin = self.origin(collision)?;
            shapes.push(Collision { origin, shape });
        }
        Some(shapes)
    }

    fn joint(&mut self, node: Node<'a, 'input>) -> Option<Joint> {
        let name = self.required(node, "name").map(str::to_owned);
        let kind_text = self.required(node, "type");
        let kind = kind_text.and_then(|t| {
            let kind = JointType::NAMES
                .iter()
                .find(|(n, _)| *n == t)
                .map(|(_, k)| *k);
            if kind.is_none() {
                self.problem(
                    node,
                    format!(
                        "{}: unknown joint type `{t}`; URDF's are revolute, continuous, prismatic, fixed, floating and planar",
                        describe(node)
                    ),
                );
            }
            kind
        });
        let parent = self.link_reference(node, "parent");
        let child = self.link_reference(node, "child");
        let origin = self.origin(node);
        let axis_node = self.child(node, "axis");
        let axis = match axis_node {
            Some(axis) => self
                .numbers(axis, "xyz", [1.0, 0.0, 0.0])
                .map(Vector3::from),
            None => Some(Vector3::x()),
        };
        let mimic = self
            .child(node, "mimic")
            .map(|m| m.attribute("joint").unwrap_or_default().to_owned());
        let mut limit = [None; 3];
        if let Some(element) = self.child(node, "limit") {
            for (slot, key) in limit.iter_mut().zip(["lower", "upper", "velocity"]) {
                if element.attribute(key).is_some() {
                    *slot = Some(self.numbers::<1>(element, key, [0.0])?[0]);
                }
            }
            // URDF reads <limit> on revolute and prismatic joints only (exporters write
            // `0 0` and velocity 0 on the others).
            if matches!(kind, Some(JointType::Revolute | JointType::Prismatic)) {
                self.check_limits(node, element, &limit);
            }
        }
        let mut dynamics = [None; 2];
        if let Some(element) = self.child(node, "dynamics") {
            for (slot, key) in dynamics.iter_mut().zip(["damping", "friction"]) {
                if element.attribute(key).is_some() {
                    let value = self.numbers::<1>(element, key, [0.0])?[0];
                    if value < 0.0 {
                        self.problem(
                            element,
                            format!("<dynamics {key}=\"{value}\">: friction must be >= 0"),
                        );
                        return None;
                    }
                    *slot = Some(value);
                }
            }
        }
        Some(Joint {
            name: name?,
            kind: kind?,
            parent: parent?,
            child: child?,
            origin: origin?,
            axis: axis?,
            axis_at: self.at(axis_node.unwrap_or(node)),
            mimic,
            limit,
            dynamics,
            at: self.at(node),
        })
    }

    /// A range with lower above upper, or a negative velocity, is an error; lower equal to
    /// upper and velocity 0 are "not given", as URDF exporters write it.
    fn check_limits(
        &mut self,
        joint: Node<'a, 'input>,
        element: Node<'a, 'input>,
        limit: &[Option<f64>; 3],
    ) {
        if let [Some(lower), Some(upper), _] = *limit {
            if lower > upper {
                let at = self.attribute_at(element, "lower");
                self.problems.push(located(
                    at,
                    format!(
                        "{}: <limit> lower {lower} is above upper {upper}; write lower <= upper",
                        describe(joint)
                    ),
                ));
            }
        }
        if let Some(velocity) = limit[2].filter(|v| *v < 0.0) {
            let at = self.attribute_at(element, "velocity");
            self.problems.push(located(
                at,
                format!(
                    "{}: <limit> velocity {velocity} is negative; write the largest speed, > 0",
                    describe(joint)
                ),
            ));
        }
    }

    /// Where an attribute's value starts (the element's start when it has no such attribute).
    fn attribute_at(&self, node: Node, key: &str) -> Location {
        match node.attribute_node(key) {
            Some(attribute) => self.position(attribute.range_value().start),
            None => self.at(node),
        }
    }

    fn link_reference(&mut self, joint: Node<'a, 'input>, tag: &str) -> Option<String> {
        let Some(element) = self.child(joint, tag) else {
            self.problem(
                joint,
                format!("{}: missing <{tag} link=\"...\">", describe(joint)),
            );
            return None;
        };
        self.required(element, "link").map(str::to_owned)
    }
}
