//! The only module that knows the YAML library (serde_yaml). It turns text into a plain
//! [`Node`] tree and, afterwards, finds the line and column of any key path, so the schema
//! checker can collect every problem first and locate them later.

use crate::diagnostics::{KeyPath, Location, Problem, Segment, Target};
use serde::de::{self, DeserializeSeed, Deserializer, IgnoredAny, MapAccess, SeqAccess, Visitor};
use std::cell::Cell;
use std::fmt;

/// A parsed YAML value, free of the parser's types.
#[derive(Clone, Debug, PartialEq)]
pub enum Node {
    Null,
    Bool(bool),
    Number(f64),
    String(String),
    Seq(Vec<Node>),
    /// Entries in document order; keys are always strings.
    Map(Vec<(String, Node)>),
}

impl Node {
    /// What kind of value this is, for "expected ..., found ..." messages.
    pub fn kind(&self) -> &'static str {
        match self {
            Node::Null => "nothing (null)",
            Node::Bool(_) => "a boolean",
            Node::Number(_) => "a number",
            Node::String(_) => "a string",
            Node::Seq(_) => "a list",
            Node::Map(_) => "a mapping",
        }
    }
}

/// A robot file larger than this is refused before it is parsed.
pub const MAX_FILE_BYTES: usize = 1 << 20;
/// At most this many values, counting every alias expansion: a robot of 128 joints has about
/// 5 000, so the limit refuses only files that fan out by aliases.
pub const MAX_NODES: usize = 200_000;
/// At most this many levels of nested mappings and lists (a robot file needs 5).
pub const MAX_DEPTH: usize = 32;

/// Parses one YAML document. Syntax errors come back with their location. The cost is
/// bounded whatever the file holds: by its size, its nesting (checked on the text, before the
/// parser sees it) and the number of values it expands to.
pub fn parse(text: &str) -> Result<Node, Problem> {
    let root = KeyPath::root();
    if text.len() > MAX_FILE_BYTES {
        return Err(Problem::at(
            &root,
            format!(
                "the file is {} bytes; robot files may be at most {MAX_FILE_BYTES} bytes (1 MiB)",
                text.len()
            ),
        ));
    }
    if let Some(location) = too_deep(text) {
        return Err(Problem {
            location: Some(location),
            ..Problem::at(
                &root,
                format!("lists and mappings are nested more than {MAX_DEPTH} levels deep"),
            )
        });
    }
    let nodes = Cell::new(0);
    let seed = NodeSeed {
        nodes: &nodes,
        depth: 0,
    };
    seed.deserialize(serde_yaml::Deserializer::from_str(text))
        .map_err(|error| {
            let location = error.location().map(|l| Location {
                line: l.line(),
                column: l.column(),
            });
            let message = strip_location(&error);
            // serde_yaml puts the key path before a visitor's message; ours carry their own.
            let message = match message.split_once(SCHEMA) {
                Some((_, ours)) => ours.to_owned(),
                None => format!("malformed YAML: {message}"),
            };
            Problem {
                location,
                ..Problem::at(&root, message)
            }
        })
}

/// Where flow collections (`[...]`, `{...}`) first nest deeper than [`MAX_DEPTH`], found by
/// a scan of the text that skips quoted scalars and comments: the parser's cost grows with
/// the square of the nesting, so it must not see such a file.
fn too_deep(text: &str) -> Option<Location> {
    let (mut depth, mut quote, mut comment) = (0usize, None, false);
    let (mut line, mut column) = (1, 0);
    let mut previous = '\n';
    for c in text.chars() {
        column += 1;
        if c == '\n' {
            (line, column, comment) = (line + 1, 0, false);
            previous = c;
            continue;
        }
        match (quote, c) {
            _ if comment => {}
            (Some(q), _) if c == q => quote = None,
            (Some(_), _) => {}
            (None, '"' | '\'') => quote = Some(c),
            (None, '#') if previous.is_whitespace() => comment = true,
            (None, '[' | '{') => {
                depth += 1;
                if depth > MAX_DEPTH {
                    return Some(Location { line, column });
                }
            }
            (None, ']' | '}') => depth = depth.saturating_sub(1),
            _ => {}
        }
        previous = c;
    }
    None
}

/// Messages of ours, told apart from the parser's own on the way out.
const SCHEMA: &str = "\u{0}dh-schema\u{0}";

fn ours<E: de::Error>(message: String) -> E {
    E::custom(format!("{SCHEMA}{message}"))
}

/// Builds a [`Node`] straight from the parser's events, counting values and depth.
struct NodeSeed<'a> {
    nodes: &'a Cell<usize>,
    depth: usize,
}

impl NodeSeed<'_> {
    fn count<E: de::Error>(&self) -> Result<(), E> {
        self.nodes.set(self.nodes.get() + 1);
        if self.nodes.get() > MAX_NODES {
            return Err(ours(format!(
                "the file expands to more than {MAX_NODES} values (aliases repeat what they name)"
            )));
        }
        if self.depth > MAX_DEPTH {
            return Err(ours(format!(
                "lists and mappings are nested more than {MAX_DEPTH} levels deep"
            )));
        }
        Ok(())
    }

    fn child(&self) -> Self {
        NodeSeed {
            nodes: self.nodes,
            depth: self.depth + 1,
        }
    }
}

impl<'de> DeserializeSeed<'de> for NodeSeed<'_> {
    type Value = Node;
    fn deserialize<D: Deserializer<'de>>(self, deserializer: D) -> Result<Node, D::Error> {
        deserializer.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for NodeSeed<'_> {
    type Value = Node;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("any YAML value")
    }

    fn visit_bool<E: de::Error>(self, v: bool) -> Result<Node, E> {
        self.count()?;
        Ok(Node::Bool(v))
    }

    fn visit_i64<E: de::Error>(self, v: i64) -> Result<Node, E> {
        self.count()?;
        Ok(Node::Number(v as f64))
    }

    fn visit_u64<E: de::Error>(self, v: u64) -> Result<Node, E> {
        self.count()?;
        Ok(Node::Number(v as f64))
    }

    fn visit_f64<E: de::Error>(self, v: f64) -> Result<Node, E> {
        self.count()?;
        Ok(Node::Number(v))
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<Node, E> {
        self.count()?;
        Ok(Node::String(v.to_owned()))
    }

    fn visit_unit<E: de::Error>(self) -> Result<Node, E> {
        self.count()?;
        Ok(Node::Null)
    }

    fn visit_none<E: de::Error>(self) -> Result<Node, E> {
        self.visit_unit()
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Node, A::Error> {
        self.count()?;
        let mut items = Vec::new();
        while let Some(item) = seq.next_element_seed(self.child())? {
            items.push(item);
        }
        Ok(Node::Seq(items))
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Node, A::Error> {
        self.count()?;
        let mut entries: Vec<(String, Node)> = Vec::new();
        let mut seen = std::collections::HashSet::new();
        while let Some(key) = map.next_key_seed(self.child())? {
            let key = match key {
                Node::String(s) => s,
                Node::Number(n) => n.to_string(),
                Node::Bool(b) => b.to_string(),
                other => {
                    return Err(ours(format!(
                        "mapping keys must be plain names, found {}",
                        other.kind()
                    )))
                }
            };
            if !seen.insert(key.clone()) {
                return Err(ours(format!(
                    "the key `{key}` appears twice in one mapping"
                )));
            }
            let value = map.next_value_seed(self.child())?;
            entries.push((key, value));
        }
        Ok(Node::Map(entries))
    }

    fn visit_enum<A: de::EnumAccess<'de>>(self, data: A) -> Result<Node, A::Error> {
        // serde_yaml presents a tagged value (`!tag value`) as an enum.
        let (tag, _) = data.variant::<String>()?;
        Err(ours(format!(
            "YAML tags are not supported here (found `!{tag}`)"
        )))
    }
}

/// serde_yaml appends " at line L column C"; we print the location ourselves.
fn strip_location(error: &serde_yaml::Error) -> String {
    let text = error.to_string();
    match text.find(" at line ") {
        Some(cut) => text[..cut].to_owned(),
        None => text,
    }
}

/// Line and column of the node a problem points at, by replaying the document with serde_yaml
/// and stopping at the key path: serde_yaml stamps the position of the node where a
/// `Deserialize` impl fails. `None` where the path does not exist in the text.
pub fn locate(text: &str, path: &KeyPath, target: Target) -> Option<Location> {
    let seed = Locator {
        rest: &path.0,
        target,
    };
    match seed.deserialize(serde_yaml::Deserializer::from_str(text)) {
        Ok(()) => None,
        Err(error) if error.to_string().contains(FOUND) => error.location().map(|l| Location {
            line: l.line(),
            column: l.column(),
        }),
        Err(_) => None,
    }
}

const FOUND: &str = "\u{0}dh-locator-found\u{0}";

struct Locator<'a> {
    rest: &'a [Segment],
    target: Target,
}

impl<'de> DeserializeSeed<'de> for Locator<'_> {
    type Value = ();
    fn deserialize<D: Deserializer<'de>>(self, deserializer: D) -> Result<(), D::Error> {
        deserializer.deserialize_any(self)
    }
}

fn found<E: de::Error>() -> E {
    E::custom(FOUND)
}

macro_rules! stop_at_scalar {
    ($($method:ident: $ty:ty),*) => {$(
        fn $method<E: de::Error>(self, _: $ty) -> Result<(), E> {
            if self.rest.is_empty() { Err(found()) } else { Ok(()) }
        }
    )*};
}

impl<'de> Visitor<'de> for Locator<'_> {
    type Value = ();

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("any YAML value")
    }

    stop_at_scalar!(visit_bool: bool, visit_i64: i64, visit_u64: u64, visit_f64: f64, visit_str: &str);

    fn visit_unit<E: de::Error>(self) -> Result<(), E> {
        if self.rest.is_empty() {
            Err(found())
        } else {
            Ok(())
        }
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<(), A::Error> {
        let Some((first, rest)) = self.rest.split_first() else {
            return Err(found());
        };
        let Segment::Key(wanted) = first else {
            return Ok(());
        };
        let stop_at_key = rest.is_empty() && self.target == Target::Key;
        while let Some(key) = map.next_key_seed(KeyMatcher {
            wanted,
            stop: stop_at_key,
        })? {
            if key {
                return map.next_value_seed(Locator {
                    rest,
                    target: self.target,
                });
            }
            map.next_value::<IgnoredAny>()?;
        }
        Ok(())
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<(), A::Error> {
        let Some((first, rest)) = self.rest.split_first() else {
            return Err(found());
        };
        let Segment::Index(wanted) = *first else {
            return Ok(());
        };
        for _ in 0..wanted {
            if seq.next_element::<IgnoredAny>()?.is_none() {
                return Ok(());
            }
        }
        seq.next_element_seed(Locator {
            rest,
            target: self.target,
        })?;
        Ok(())
    }
}

/// Reads a mapping key; says whether it is the wanted one, or stops right on it.
struct KeyMatcher<'a> {
    wanted: &'a str,
    stop: bool,
}

impl<'de> DeserializeSeed<'de> for KeyMatcher<'_> {
    type Value = bool;
    fn deserialize<D: Deserializer<'de>>(self, deserializer: D) -> Result<bool, D::Error> {
        deserializer.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for KeyMatcher<'_> {
    type Value = bool;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a mapping key")
    }

    fn visit_str<E: de::Error>(self, key: &str) -> Result<bool, E> {
        let hit = key == self.wanted;
        if hit && self.stop {
            Err(found())
        } else {
            Ok(hit)
        }
    }

    fn visit_i64<E: de::Error>(self, key: i64) -> Result<bool, E> {
        self.visit_str(&key.to_string())
    }

    fn visit_u64<E: de::Error>(self, key: u64) -> Result<bool, E> {
        self.visit_str(&key.to_string())
    }

    fn visit_f64<E: de::Error>(self, key: f64) -> Result<bool, E> {
        self.visit_str(&key.to_string())
    }

    fn visit_bool<E: de::Error>(self, key: bool) -> Result<bool, E> {
        self.visit_str(&key.to_string())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str =
        "a: 1\nb:\n  - x: 2\n    y: [1, 2,\n      3]\n  - x: 5\n    z: {p: 1, q: 7}\n";

    fn at(path: KeyPath, target: Target) -> Option<(usize, usize)> {
        locate(TEXT, &path, target).map(|l| (l.line, l.column))
    }

    #[test]
    fn locates_values_keys_and_items() {
        let root = KeyPath::root();
        assert_eq!(at(root.key("a"), Target::Value), Some((1, 4)));
        assert_eq!(at(root.key("a"), Target::Key), Some((1, 1)));
        assert_eq!(
            at(root.key("b").index(0).key("y").index(2), Target::Value),
            Some((5, 7))
        );
        assert_eq!(
            at(root.key("b").index(1).key("z").key("q"), Target::Value),
            Some((7, 18))
        );
        assert_eq!(
            at(root.key("b").index(1).key("z").key("q"), Target::Key),
            Some((7, 15))
        );
        assert_eq!(at(root.key("b").index(1), Target::Value), Some((6, 5)));
        assert_eq!(at(root.key("nope"), Target::Value), None);
        assert_eq!(at(root.key("b").index(9), Target::Value), None);
    }

    #[test]
    fn syntax_errors_carry_their_location() {
        let problem = parse("a: [1, 2\nb: 3\n").unwrap_err();
        assert!(
            problem.message.starts_with("malformed YAML"),
            "{}",
            problem.message
        );
        assert!(problem.location.is_some());
    }

    #[test]
    fn converts_to_plain_nodes() {
        let node = parse("a: 1\nb: [x, 2.5]\n").unwrap();
        assert_eq!(
            node,
            Node::Map(vec![
                ("a".into(), Node::Number(1.0)),
                (
                    "b".into(),
                    Node::Seq(vec![Node::String("x".into()), Node::Number(2.5)])
                ),
            ])
        );
    }
}
