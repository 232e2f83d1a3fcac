//! A robot from its path: a robot file, a URDF (`.urdf`, or any file whose text is XML), or a
//! robot file that refers to a URDF (format 1.1). The one entry point of the macro, the runtime model and the `dh` tool,
//! so that all three read the same files the same way.

use crate::diagnostics::{FileError, KeyPath, Problem};
use crate::robot::Robot;
use crate::robot_file::read::{locate_all, read_document, RobotFile};
use crate::robot_file::yaml::MAX_FILE_BYTES;
use crate::urdf::{parse_urdf, Conversion, UrdfOptions};
use std::fmt;
use std::io::Read as _;
use std::path::{Path, PathBuf};

/// A robot and the files it was read from (for rebuild tracking).
#[derive(Clone, Debug)]
pub struct Loaded {
    pub robot: Robot,
    /// The file given, then the URDF it refers to, if any.
    pub files: Vec<PathBuf>,
    /// What the URDF conversion did, for a URDF or a file that refers to one.
    pub conversion: Option<Conversion>,
}

/// Whether a path names a URDF (by its extension).
pub fn is_urdf(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("urdf"))
}

/// Whether a file's text is XML (so a URDF whatever its extension, `robot.xml`): its first
/// character after a byte-order mark and white space is `<`, which no robot file (a YAML
/// mapping) can start with.
fn is_xml(text: &str) -> bool {
    text.trim_start_matches('\u{feff}')
        .trim_start()
        .starts_with('<')
}

/// Reads the robot at `path`; `shown` is the path as the user wrote it, used in messages (a
/// referred URDF is shown beside it). `urdf_options` apply when `path` is itself a URDF.
pub fn load_robot(
    shown: &str,
    path: &Path,
    urdf_options: &UrdfOptions,
) -> Result<Loaded, FileError> {
    let text = read(shown, path)?;
    if is_urdf(path) || is_xml(&text) {
        let conversion = parse_urdf(shown, &text, urdf_options)?;
        return Ok(Loaded {
            robot: conversion.robot.clone(),
            files: vec![path.to_owned()],
            conversion: Some(conversion),
        });
    }
    let reference = match read_document(shown, &text)? {
        RobotFile::Robot(robot) => {
            return Ok(Loaded {
                robot,
                files: vec![path.to_owned()],
                conversion: None,
            })
        }
        RobotFile::Urdf(reference) => reference,
    };
    let in_robot_file = |message: String| FileError {
        file: shown.to_owned(),
        problems: locate_all(
            &text,
            vec![Problem::at(&KeyPath::root().key("urdf"), message)],
        ),
    };
    let relative = Path::new(&reference.urdf);
    if relative.is_absolute() || reference.urdf.starts_with(['/', '\\']) {
        return Err(in_robot_file(format!(
            "`{}` is an absolute path; write the URDF's path relative to this robot file",
            reference.urdf
        )));
    }
    let folder = path.parent().unwrap_or(Path::new(""));
    let urdf_path = folder.join(relative);
    let urdf_shown = Path::new(shown)
        .parent()
        .unwrap_or(Path::new(""))
        .join(relative)
        .to_string_lossy()
        .into_owned();
    // Anything there is read (and refused if it is no regular file, saying so).
    if !urdf_path.exists() {
        return Err(in_robot_file(format!(
            "no URDF `{}` (looked at {}; the path is relative to this robot file)",
            reference.urdf,
            urdf_path.display()
        )));
    }
    let urdf_text = read(&urdf_shown, &urdf_path)?;
    match parse_urdf(&urdf_shown, &urdf_text, &reference.options) {
        Ok(conversion) => Ok(Loaded {
            robot: conversion.robot.clone(),
            files: vec![path.to_owned(), urdf_path],
            conversion: Some(conversion),
        }),
        Err(error) => {
            // Problems with what the robot file says (a locked joint the URDF lacks) point
            // into the robot file; the URDF's own into the URDF.
            let (ours, theirs): (Vec<Problem>, Vec<Problem>) =
                error.problems.into_iter().partition(|p| !p.path.is_root());
            if ours.is_empty() {
                Err(FileError {
                    file: urdf_shown,
                    problems: theirs,
                })
            } else {
                Err(FileError {
                    file: shown.to_owned(),
                    problems: locate_all(&text, ours),
                })
            }
        }
    }
}

/// A robot file or URDF's text, through [`read_text`] with the 1 MiB limit.
fn read(shown: &str, path: &Path) -> Result<String, FileError> {
    read_text(path, MAX_FILE_BYTES as u64).map_err(|e| match e {
        TextFileError::Io(io) => FileError::unreadable(shown, &io),
        TextFileError::TooLarge { size, .. } => FileError::single(
            shown,
            Problem::at(
                &KeyPath::root(),
                format!(
                    "the file is {}; robot files may be at most {MAX_FILE_BYTES} bytes (1 MiB)",
                    match size {
                        Some(bytes) => format!("{bytes} bytes"),
                        None => format!("more than {MAX_FILE_BYTES} bytes"),
                    }
                ),
            ),
        ),
        other => FileError::single(
            shown,
            Problem::at(
                &KeyPath::root(),
                format!("cannot read the robot file: {other}"),
            ),
        ),
    })
}

/// Why [`read_text`] refused a file.
#[derive(Debug)]
pub enum TextFileError {
    /// The path names something else than a regular file: what (`a directory`, `a FIFO`,
    /// `a character device`, ...).
    NotRegular(&'static str),
    /// More bytes than the limit: the size the file system gives, or `None` when the file
    /// said it was smaller but held more.
    TooLarge {
        size: Option<u64>,
        limit: u64,
    },
    Io(std::io::Error),
}

impl fmt::Display for TextFileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TextFileError::NotRegular(what) => write!(f, "it is {what}, not a regular file"),
            TextFileError::TooLarge { size, limit } => match size {
                Some(bytes) => write!(
                    f,
                    "the file is {bytes} bytes, more than the {limit} allowed"
                ),
                None => write!(f, "the file holds more than the {limit} bytes allowed"),
            },
            TextFileError::Io(e) => match e.kind() {
                std::io::ErrorKind::NotFound => f.write_str("no such file"),
                std::io::ErrorKind::InvalidData => f.write_str("the file is not UTF-8 text"),
                _ => write!(f, "{e}"),
            },
        }
    }
}

impl std::error::Error for TextFileError {}

/// The text of the regular file at `path`, at most `limit` bytes: every file the model, the
/// macro and the `dh` command read comes through here. A device, FIFO or socket is refused
/// before it is opened (`/dev/zero` never ends and a FIFO blocks, which would hang rustc in
/// `dh_robot!`), and the read stops one byte past the limit whatever the size claimed.
pub fn read_text(path: &Path, limit: u64) -> Result<String, TextFileError> {
    let regular = |metadata: &std::fs::Metadata| match metadata.file_type() {
        kind if kind.is_file() => Ok(metadata.len()),
        kind => Err(TextFileError::NotRegular(file_kind(&kind))),
    };
    regular(&std::fs::metadata(path).map_err(TextFileError::Io)?)?;
    let file = std::fs::File::open(path).map_err(TextFileError::Io)?;
    // What was opened, in case the path changed since it was looked at.
    let size = regular(&file.metadata().map_err(TextFileError::Io)?)?;
    if size > limit {
        return Err(TextFileError::TooLarge {
            size: Some(size),
            limit,
        });
    }
    let mut bytes = Vec::with_capacity(size as usize);
    file.take(limit.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(TextFileError::Io)?;
    if bytes.len() as u64 > limit {
        return Err(TextFileError::TooLarge { size: None, limit });
    }
    String::from_utf8(bytes).map_err(|_| TextFileError::Io(std::io::ErrorKind::InvalidData.into()))
}

fn file_kind(kind: &std::fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt as _;
        if kind.is_fifo() {
            return "a FIFO";
        }
        if kind.is_char_device() {
            return "a character device";
        }
        if kind.is_block_device() {
            return "a block device";
        }
        if kind.is_socket() {
            return "a socket";
        }
    }
    if kind.is_dir() {
        "a directory"
    } else {
        "something"
    }
}
