//! Problems found in a robot file: what is wrong, where (key path, line and column), and
//! how they are reported together.

use std::fmt;

/// One step of a key path: a mapping key or a sequence index.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Segment {
    Key(String),
    Index(usize),
}

/// Where a value sits in the document, as in `joints[2].link.inertia`.
#[derive(Clone, Debug, Default, PartialEq, Eq, Hash)]
pub struct KeyPath(pub Vec<Segment>);

impl KeyPath {
    pub fn root() -> Self {
        KeyPath(Vec::new())
    }

    pub fn key(&self, key: &str) -> Self {
        let mut segments = self.0.clone();
        segments.push(Segment::Key(key.to_owned()));
        KeyPath(segments)
    }

    pub fn index(&self, index: usize) -> Self {
        let mut segments = self.0.clone();
        segments.push(Segment::Index(index));
        KeyPath(segments)
    }

    pub fn is_root(&self) -> bool {
        self.0.is_empty()
    }
}

impl fmt::Display for KeyPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.0.is_empty() {
            return f.write_str("(document)");
        }
        for (i, segment) in self.0.iter().enumerate() {
            match segment {
                Segment::Key(key) if i == 0 => write!(f, "{key}")?,
                Segment::Key(key) => write!(f, ".{key}")?,
                Segment::Index(index) => write!(f, "[{index}]")?,
            }
        }
        Ok(())
    }
}

/// 1-based line and column in the robot file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Location {
    pub line: usize,
    pub column: usize,
}

/// Which node of the document a problem points at: the value under the key path, or (for an
/// unknown key) the key itself.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Target {
    Value,
    Key,
}

/// One thing wrong with a robot file.
#[derive(Clone, Debug, PartialEq)]
pub struct Problem {
    pub path: KeyPath,
    pub target: Target,
    pub message: String,
    pub location: Option<Location>,
}

impl Problem {
    pub fn at(path: &KeyPath, message: impl Into<String>) -> Self {
        Problem {
            path: path.clone(),
            target: Target::Value,
            message: message.into(),
            location: None,
        }
    }

    pub fn at_key(path: &KeyPath, message: impl Into<String>) -> Self {
        Problem {
            target: Target::Key,
            ..Problem::at(path, message)
        }
    }
}

/// Everything wrong with one robot file, in document order. `file` is the path as the user
/// wrote it, so messages stay short and stable across machines.
#[derive(Clone, Debug, PartialEq)]
pub struct FileError {
    pub file: String,
    pub problems: Vec<Problem>,
}

impl FileError {
    pub fn single(file: &str, problem: Problem) -> Self {
        FileError {
            file: file.to_owned(),
            problems: vec![problem],
        }
    }

    /// A file that could not be read at all.
    pub fn unreadable(file: &str, error: &std::io::Error) -> Self {
        let why = match error.kind() {
            std::io::ErrorKind::NotFound => "no such file".to_owned(),
            std::io::ErrorKind::InvalidData => "the file is not UTF-8 text".to_owned(),
            _ => error.to_string(),
        };
        FileError::single(
            file,
            Problem::at(
                &KeyPath::root(),
                format!("cannot read the robot file: {why}"),
            ),
        )
    }

    /// One line per problem: `file:line:column: key.path: message`.
    pub fn lines(&self) -> Vec<String> {
        self.problems
            .iter()
            .map(|p| {
                let place = match p.location {
                    Some(l) => format!("{}:{}:{}", self.file, l.line, l.column),
                    None => self.file.clone(),
                };
                if p.path.is_root() {
                    format!("{place}: {}", p.message)
                } else {
                    format!("{place}: {}: {}", p.path, p.message)
                }
            })
            .collect()
    }
}

impl fmt::Display for FileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.lines().join("\n"))
    }
}

impl std::error::Error for FileError {}
