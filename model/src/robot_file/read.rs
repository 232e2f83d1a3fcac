//! Reads a robot file (format version 1, `docs/robot-file.md`) into a validated
//! [`Robot`]. Every problem is collected with its key path, so one compile shows them all.
//! Here: the entry points and the reader of single values (numbers, vectors, angles, words)
//! with their checks; the file's sections are read in `sections`, a file that refers to a
//! URDF in `urdf_reference`.

use crate::angle::Angle;
use crate::diagnostics::{FileError, KeyPath, Problem};
use crate::reading::closest;
use crate::robot::{type_name_of, Robot};
use crate::robot_file::yaml::{self, Node};
use crate::urdf::UrdfOptions;

mod sections;
mod urdf_reference;
use nalgebra::Vector3;

/// Parses and validates a robot file. `file` is the path as the user wrote it, used in messages.
/// A file that refers to a URDF (`urdf:`, format 1.1) needs the file system: see
/// [`crate::load_robot`].
pub fn parse_robot(file: &str, text: &str) -> Result<Robot, FileError> {
    match read_document(file, text)? {
        RobotFile::Robot(robot) => Ok(robot),
        RobotFile::Urdf(reference) => Err(FileError {
            file: file.to_owned(),
            problems: locate_all(
                text,
                vec![Problem::at(
                    &KeyPath::root().key("urdf"),
                    format!(
                        "the file refers to the URDF `{}`; read it from its path (`Robot::from_path`, `dh_robot!`) so that the URDF can be found",
                        reference.urdf
                    ),
                )],
            ),
        }),
    }
}

/// What a robot file holds: the robot, or (format 1.1) a reference to a URDF with what the
/// file says about it.
pub enum RobotFile {
    Robot(Robot),
    Urdf(UrdfReference),
}

/// `urdf:` and the keys that go with it.
pub struct UrdfReference {
    /// As written: relative to the robot file's folder.
    pub urdf: String,
    pub options: UrdfOptions,
}

/// Parses and validates a robot file of either kind.
pub fn read_document(file: &str, text: &str) -> Result<RobotFile, FileError> {
    // A UTF-8 byte-order mark, as some editors write it, is not part of the document.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let node = yaml::parse(text).map_err(|problem| FileError::single(file, problem))?;
    let mut reader = Reader::default();
    let refers_to_urdf =
        matches!(&node, Node::Map(entries) if entries.iter().any(|(k, _)| k == "urdf"));
    let found = if refers_to_urdf {
        reader.urdf_reference(&node).map(RobotFile::Urdf)
    } else {
        reader.robot(&node).map(RobotFile::Robot)
    };
    if reader.problems.is_empty() {
        if let Some(found) = found {
            return Ok(found);
        }
    }
    let mut problems = reader.problems;
    if problems.is_empty() {
        // Every path that yields no robot records why; this guards the contract anyway.
        problems.push(Problem::at(
            &KeyPath::root(),
            "the file does not describe a robot",
        ));
    }
    Err(FileError {
        file: file.to_owned(),
        problems: locate_all(text, problems),
    })
}

/// The problems' lines and columns in `text`, in document order.
pub(crate) fn locate_all(text: &str, mut problems: Vec<Problem>) -> Vec<Problem> {
    // Each location costs a pass of the parser over the file: report the first problems only,
    // and look up lines while the passes stay within a budget of bytes parsed, so that a
    // large file with many problems costs a few passes; the rest keep their key path.
    let more = problems.len().saturating_sub(MAX_REPORTED);
    problems.truncate(MAX_REPORTED);
    let mut passes = (LOCATE_BYTES / text.len().max(1)).max(2);
    let mut locate = |path: &KeyPath, target| {
        if passes == 0 {
            return None;
        }
        passes -= 1;
        yaml::locate(text, path, target)
    };
    for problem in &mut problems {
        if problem.location.is_some() {
            continue;
        }
        problem.location = locate(&problem.path, problem.target);
        // A missing key's problem points at its parent mapping: the nearest ancestor found.
        let mut path = problem.path.clone();
        while problem.location.is_none() && path.0.pop().is_some() {
            problem.location = locate(&path, crate::diagnostics::Target::Value);
        }
    }
    // In document order; any whose line was not looked up after them, in the order found.
    problems.sort_by_key(|p| (p.location.is_none(), p.location));
    if more > 0 {
        problems.push(Problem::at(
            &KeyPath::root(),
            format!("and {more} more problems (the first {MAX_REPORTED} are listed)"),
        ));
    }
    problems
}

/// At most this many problems of one file are reported (with a count of the rest).
pub const MAX_REPORTED: usize = 20;

/// Looking up the lines of a file's problems may parse at most this many bytes in all (and
/// at least the file twice): 2 MiB, two passes over the largest file allowed.
const LOCATE_BYTES: usize = 2 << 20;

/// Larger numbers are no physical robot's; keeping them out keeps every product the
/// recursion forms finite.
const MAX_MAGNITUDE: f64 = 1e12;

/// The file's units, as how many of them make the SI unit. Values are divided by these, not
/// multiplied by their inverses: `1400 / 1000` is 1.4 exactly as written, where
/// `1400 * 0.001` is 1.4000000000000001, and generated code shows the file's values.
#[derive(Clone, Copy)]
struct Units {
    per_metre: f64,
    degrees: bool,
    per_kg_m2: f64,
}

impl Default for Units {
    fn default() -> Self {
        Units {
            per_metre: 1.0,
            degrees: false,
            per_kg_m2: 1.0,
        }
    }
}

#[derive(Default)]
struct Reader {
    problems: Vec<Problem>,
    units: Units,
}

/// A mapping's entries, checked against the keys the format allows.
struct Fields<'a> {
    path: KeyPath,
    entries: &'a [(String, Node)],
}

impl<'a> Fields<'a> {
    fn get(&self, key: &str) -> Option<&'a Node> {
        self.entries.iter().find(|(k, _)| k == key).map(|(_, v)| v)
    }
}

impl Reader {
    fn problem(&mut self, path: &KeyPath, message: impl Into<String>) {
        self.problems.push(Problem::at(path, message));
    }

    /// Checks that `node` is a mapping with only `allowed` keys (reporting unknown ones).
    fn mapping<'a>(
        &mut self,
        node: &'a Node,
        path: &KeyPath,
        allowed: &[&str],
    ) -> Option<Fields<'a>> {
        let Node::Map(entries) = node else {
            self.problem(
                path,
                format!(
                    "expected a mapping with keys {}, found {}",
                    list(allowed),
                    node.kind()
                ),
            );
            return None;
        };
        for (key, _) in entries {
            if !allowed.contains(&key.as_str()) {
                let hint = closest(key, allowed)
                    .map(|k| format!(" (did you mean `{k}`?)"))
                    .unwrap_or_default();
                self.problems.push(Problem::at_key(
                    &path.key(key),
                    format!(
                        "unknown key `{key}`{hint}; expected one of {}",
                        list(allowed)
                    ),
                ));
            }
        }
        Some(Fields {
            path: path.clone(),
            entries,
        })
    }

    fn required<'a>(&mut self, fields: &Fields<'a>, key: &str) -> Option<&'a Node> {
        let found = fields.get(key);
        if found.is_none() {
            let what = if fields.path.is_root() {
                "the file".to_owned()
            } else {
                format!("`{}`", fields.path)
            };
            self.problem(&fields.path, format!("missing key `{key}` in {what}"));
        }
        found
    }

    fn number(&mut self, node: &Node, path: &KeyPath) -> Option<f64> {
        match node {
            Node::Number(v) if !v.is_finite() => {
                self.problem(path, format!("expected a finite number, found {v}"));
                None
            }
            Node::Number(v) if v.abs() > MAX_MAGNITUDE => {
                self.problem(path, format!("{v:e} is too large to be a physical value (at most {MAX_MAGNITUDE:e} in magnitude)"));
                None
            }
            Node::Number(v) => Some(*v),
            other => {
                self.problem(path, format!("expected a number, found {}", other.kind()));
                None
            }
        }
    }

    fn string(&mut self, node: &Node, path: &KeyPath) -> Option<String> {
        match node {
            Node::String(s) => Some(s.clone()),
            other => {
                self.problem(path, format!("expected a string, found {}", other.kind()));
                None
            }
        }
    }

    /// One of the listed words.
    fn choice(&mut self, node: &Node, path: &KeyPath, allowed: &[&str]) -> Option<usize> {
        let word = self.string(node, path)?;
        let index = allowed.iter().position(|a| *a == word);
        if index.is_none() {
            self.problem(
                path,
                format!("unknown value `{word}`; expected one of {}", list(allowed)),
            );
        }
        index
    }

    fn vector(&mut self, node: &Node, path: &KeyPath) -> Option<[f64; 3]> {
        let Node::Seq(items) = node else {
            self.problem(
                path,
                format!(
                    "expected a list of 3 numbers [x, y, z], found {}",
                    node.kind()
                ),
            );
            return None;
        };
        if items.len() != 3 {
            self.problem(
                path,
                format!(
                    "expected a list of 3 numbers [x, y, z], found {} items",
                    items.len()
                ),
            );
            return None;
        }
        let values: Vec<Option<f64>> = items
            .iter()
            .enumerate()
            .map(|(i, item)| self.number(item, &path.index(i)))
            .collect();
        Some([values[0]?, values[1]?, values[2]?])
    }

    fn length_vector(&mut self, node: &Node, path: &KeyPath) -> Option<Vector3<f64>> {
        self.vector(node, path)
            .map(|v| Vector3::from(v) / self.units.per_metre)
    }

    /// A number from the file as an angle, in the file's angle unit.
    fn to_angle(&self, value: f64) -> Angle {
        if self.units.degrees {
            Angle::from_degrees(value)
        } else {
            Angle::from_radians(value)
        }
    }

    fn angle(&mut self, node: &Node, path: &KeyPath) -> Option<Angle> {
        let value = self.number(node, path)?;
        Some(self.to_angle(value))
    }
}

fn list(words: &[&str]) -> String {
    words
        .iter()
        .map(|w| format!("`{w}`"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// What a robot file that fails validation still says about the type it would make: the type
/// name (if `name` is valid) and the number of joints (if `joints` is a list). The generator
/// emits a stub of that type, so that the user sees the file's errors, not a cascade of
/// "cannot find type" errors where the type is used.
pub fn declared_type(text: &str) -> Option<(String, Option<usize>)> {
    let Ok(Node::Map(entries)) = yaml::parse(text) else {
        return None;
    };
    let field = |key: &str| entries.iter().find(|(k, _)| k == key).map(|(_, v)| v);
    let Some(Node::String(name)) = field("name") else {
        return None;
    };
    let type_name = type_name_of(name).ok()?;
    let dof = match field("joints") {
        Some(Node::Seq(joints)) if !joints.is_empty() => Some(joints.len()),
        _ => None,
    };
    Some((type_name, dof))
}

#[cfg(test)]
mod declared_type_tests {
    use super::declared_type;

    #[test]
    fn name_and_joint_count_survive_other_errors() {
        let text = "name: my_arm\nconvention: sideways\njoints:\n  - {type: revolute}\n  - {}\n";
        assert_eq!(declared_type(text), Some(("MyArm".to_owned(), Some(2))));
        assert_eq!(declared_type("name: arm\n"), Some(("Arm".to_owned(), None)));
        assert_eq!(declared_type("name: 'bad name'\njoints: []\n"), None);
        assert_eq!(declared_type("joints: [1, 2]\n"), None);
        assert_eq!(declared_type(": : :"), None);
    }
}

#[cfg(test)]
mod limits_tests {
    use super::parse_robot;
    use crate::robot_file::to_yaml;

    const ARM: &str = "name: arm\nconvention: modified\nunits: {length: mm, angle: deg}\njoints:\n  \
        - {type: revolute, alpha: 0, a: 0, d: 0, theta: 0, limits: {position: [-170, 170], velocity: 90, acceleration: 360}, \
        link: {mass: 2, com: [0, 0, 0], inertia: {xx: 1, yy: 1, zz: 1}}}\n  \
        - {type: prismatic, alpha: 90, a: 0, d: 100, theta: 0, limits: {position: [0, 500], velocity: 250}, \
        link: {mass: 1, com: [0, 0, 0], inertia: {xx: 1, yy: 1, zz: 1}}}\n";

    #[test]
    fn limits_are_read_in_the_files_units_and_written_back() {
        let robot = parse_robot("arm.yaml", ARM).unwrap();
        let (revolute, prismatic) = (robot.joints[0].limits, robot.joints[1].limits);
        let (low, high) = revolute.position.unwrap();
        assert!(
            (low + 170f64.to_radians()).abs() < 1e-15 && (high - 170f64.to_radians()).abs() < 1e-15
        );
        assert!((revolute.velocity.unwrap() - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        assert!((revolute.acceleration.unwrap() - 2.0 * std::f64::consts::PI).abs() < 1e-15);
        assert_eq!(prismatic.position, Some((0.0, 0.5)));
        assert_eq!(
            (prismatic.velocity, prismatic.acceleration),
            (Some(0.25), None)
        );
        let again = parse_robot("again.yaml", &to_yaml(&robot, "arm", "")).unwrap();
        for (a, b) in robot.joints.iter().zip(&again.joints) {
            let (p, q) = (a.limits.position.unwrap(), b.limits.position.unwrap());
            assert!((p.0 - q.0).abs() < 1e-15 && (p.1 - q.1).abs() < 1e-15);
            assert_eq!(
                a.limits.velocity.map(|v| (v * 1e12).round()),
                b.limits.velocity.map(|v| (v * 1e12).round())
            );
        }
        // Version-1.0 files (no limits) stay valid; bad limits are named.
        let empty = ARM.replace("position: [-170, 170]", "position: [170, -170]");
        let error = parse_robot("arm.yaml", &empty).unwrap_err().to_string();
        assert!(
            error.contains("joints[0].limits.position: the range [170, -170] is empty"),
            "{error}"
        );
        let zero = ARM.replace("velocity: 90", "velocity: 0");
        let error = parse_robot("arm.yaml", &zero).unwrap_err().to_string();
        assert!(
            error.contains("joints[0].limits.velocity: must be > 0"),
            "{error}"
        );
    }
}
