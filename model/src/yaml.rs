//! The only module that knows the YAML library (serde_yaml). It turns text into a plain
//! [`Node`] tree and, afterwards, finds the line and column of any key path, so the schema
//! checker can collect every problem first and locate them later.

use crate::diagnostics::{KeyPath, Location, Problem, Segment, Target};
use serde::de::{self, DeserializeSeed, Deserializer, IgnoredAny, MapAccess, SeqAccess, Visitor};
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

/// Parses one YAML document. Syntax errors come back with their location.
pub fn parse(text: &str) -> Result<Node, Problem> {
    let value: serde_yaml::Value = serde_yaml::from_str(text).map_err(|error| {
        let location = error.location().map(|l| Location {
            line: l.line(),
            column: l.column(),
        });
        Problem {
            location,
            ..Problem::at(
                &KeyPath::root(),
                format!("malformed YAML: {}", strip_location(&error)),
            )
        }
    })?;
    convert(value, &KeyPath::root())
}

/// serde_yaml appends " at line L column C"; we print the location ourselves.
fn strip_location(error: &serde_yaml::Error) -> String {
    let text = error.to_string();
    match text.find(" at line ") {
        Some(cut) => text[..cut].to_owned(),
        None => text,
    }
}

fn convert(value: serde_yaml::Value, path: &KeyPath) -> Result<Node, Problem> {
    use serde_yaml::Value;
    Ok(match value {
        Value::Null => Node::Null,
        Value::Bool(b) => Node::Bool(b),
        Value::Number(n) => Node::Number(n.as_f64().unwrap_or(f64::NAN)),
        Value::String(s) => Node::String(s),
        Value::Sequence(items) => Node::Seq(
            items
                .into_iter()
                .enumerate()
                .map(|(i, item)| convert(item, &path.index(i)))
                .collect::<Result<_, _>>()?,
        ),
        Value::Mapping(map) => {
            let mut entries = Vec::with_capacity(map.len());
            for (key, item) in map {
                let key = match key {
                    Value::String(s) => s,
                    Value::Number(n) => n.to_string(),
                    Value::Bool(b) => b.to_string(),
                    other => {
                        return Err(Problem::at(
                            path,
                            format!("mapping keys must be plain names, found {other:?}"),
                        ))
                    }
                };
                let child = convert(item, &path.key(&key))?;
                entries.push((key, child));
            }
            Node::Map(entries)
        }
        Value::Tagged(tagged) => {
            return Err(Problem::at(
                path,
                format!("YAML tags are not supported here (found `{}`)", tagged.tag),
            ))
        }
    })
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
