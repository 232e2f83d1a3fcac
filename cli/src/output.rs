//! Writing a command's output file: never over one of its inputs, and whole or not at all
//! (into a temporary file beside it, renamed into place once complete).

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// The file a path names, symbolic links resolved; for a file that does not exist yet, its
/// folder's.
fn resolved(path: &Path) -> Option<PathBuf> {
    path.canonicalize().ok().or_else(|| {
        let folder = match path.parent() {
            Some(parent) if !parent.as_os_str().is_empty() => parent.canonicalize().ok()?,
            _ => std::env::current_dir().ok()?,
        };
        Some(folder.join(path.file_name()?))
    })
}

/// Refuses an output that is one of the command's inputs.
pub fn refuse_inputs(out: &Path, inputs: &[&Path]) -> Result<(), String> {
    let Some(target) = resolved(out) else {
        return Ok(());
    };
    match inputs
        .iter()
        .find(|input| resolved(input).as_ref() == Some(&target))
    {
        Some(input) => Err(format!(
            "--out {} is the input {}: refusing to write over it (name another file)",
            out.display(),
            input.display()
        )),
        None => Ok(()),
    }
}

/// Writes `out` by `write`, through a temporary file beside it that replaces `out` only once
/// it is complete: a failure leaves `out` as it was.
pub fn write_atomically(
    out: &Path,
    write: impl FnOnce(&mut BufWriter<File>) -> Result<(), String>,
) -> Result<(), String> {
    let name = out
        .file_name()
        .map_or_else(Default::default, |n| n.to_string_lossy());
    let temporary = out.with_file_name(format!(".{name}.{}.tmp", std::process::id()));
    let shown = |e: std::io::Error| format!("{}: {e}", out.display());
    let file = File::create(&temporary).map_err(shown)?;
    let mut writer = BufWriter::new(file);
    let written = write(&mut writer)
        .and_then(|()| writer.flush().map_err(shown))
        .and_then(|()| std::fs::rename(&temporary, out).map_err(shown));
    if written.is_err() {
        let _ = std::fs::remove_file(&temporary);
    }
    written
}
