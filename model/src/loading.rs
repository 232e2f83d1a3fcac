//! A robot from its path: a robot file, a URDF (`.urdf`), or a robot file that refers to a
//! URDF (format 1.1). The one entry point of the macro, the runtime model and the `dh` tool,
//! so that all three read the same files the same way.

use crate::diagnostics::{FileError, KeyPath, Problem};
use crate::robot::Robot;
use crate::robot_file::read::{check_size, locate_all, read_document, RobotFile};
use crate::urdf::{parse_urdf, Conversion, UrdfOptions};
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

/// Reads the robot at `path`; `shown` is the path as the user wrote it, used in messages (a
/// referred URDF is shown beside it). `urdf_options` apply when `path` is itself a URDF.
pub fn load_robot(
    shown: &str,
    path: &Path,
    urdf_options: &UrdfOptions,
) -> Result<Loaded, FileError> {
    let text = read(shown, path)?;
    if is_urdf(path) {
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
    if !urdf_path.is_file() {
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

fn read(shown: &str, path: &Path) -> Result<String, FileError> {
    check_size(shown, path)?;
    std::fs::read_to_string(path).map_err(|e| FileError::unreadable(shown, &e))
}
