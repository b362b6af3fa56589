//! Which files a command reads and which it will write, checked against each other
//! before any work: tetbound never overwrites an input, and never writes one output over
//! another.
//!
//! Files are compared by identity (device and inode, symbolic links followed), not by
//! name, so `mesh.1`, `./mesh.1.node` and a link to it are the same file. A mesh path
//! stands for every file of its format: a TetGen mesh for its `.node`, `.ele` and
//! `.face`.

use std::path::{Path, PathBuf};

use super::{tetgen, Format};
use crate::error::{Error, Result};

/// The files that make up the mesh at `path` in `format` (TetGen: its `.node`, `.ele`
/// and `.face`, whichever exist or will be written).
pub(crate) fn mesh_files(path: &Path, format: Format) -> Vec<PathBuf> {
    match format {
        Format::Tetgen => ["node", "ele", "face"].map(|e| tetgen::with_ext(path, e)).to_vec(),
        _ => vec![path.to_path_buf()],
    }
}

/// The files the mesh input `path` may be read from: all of a TetGen set when the path
/// or the format says TetGen (or names a prefix), else the path itself.
pub fn input_files(path: &Path, format: Option<Format>) -> Vec<PathBuf> {
    let mut files = vec![path.to_path_buf()];
    if matches!(format.or_else(|| Format::from_path(path)), None | Some(Format::Tetgen)) {
        files.extend(mesh_files(path, Format::Tetgen));
    }
    files
}

/// A file's identity: (device, inode) of what the path names, links followed; None when
/// nothing is there.
#[cfg(unix)]
fn identity(path: &Path) -> Option<(u64, u64)> {
    use std::os::unix::fs::MetadataExt;
    std::fs::metadata(path).ok().map(|m| (m.dev(), m.ino()))
}

#[cfg(not(unix))]
fn identity(path: &Path) -> Option<(u64, u64)> {
    let _ = path;
    None
}

/// A key that two paths share exactly when they name the same file: the identity of an
/// existing file, else its canonical directory and name.
fn key(path: &Path) -> Option<Key> {
    if let Some(id) = identity(path) {
        return Some(Key::Existing(id));
    }
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    Some(Key::New(std::fs::canonicalize(dir).ok()?, path.file_name()?.to_os_string()))
}

#[derive(PartialEq)]
enum Key {
    Existing((u64, u64)),
    New(PathBuf, std::ffi::OsString),
}

/// Refuses when any file of `outputs` is one of `inputs` or another output. Character
/// devices and FIFOs (such as /dev/null or /dev/stdout) may be named more than once.
pub fn refuse_clashes(inputs: &[PathBuf], outputs: &[PathBuf]) -> Result<()> {
    let read: Vec<(u64, u64)> = inputs.iter().filter_map(|p| identity(p)).collect();
    for (i, out) in outputs.iter().enumerate() {
        if identity(out).is_some_and(|id| read.contains(&id)) {
            return Err(Error::Usage(format!(
                "{}: refusing to overwrite an input file (tetbound never writes over what it reads)",
                out.display()
            )));
        }
        if is_stream(out) {
            continue;
        }
        let k = key(out);
        if k.is_some() && outputs[..i].iter().any(|o| key(o) == k) {
            return Err(Error::Usage(format!("{}: named for two different outputs", out.display())));
        }
    }
    Ok(())
}

/// True for an existing destination that is neither a regular file nor a directory.
fn is_stream(path: &Path) -> bool {
    std::fs::metadata(path).is_ok_and(|m| !m.is_file() && !m.is_dir())
}
