//! Writing files so that a failed or interrupted run leaves no partial output.
//!
//! A regular destination (or one not there yet) is filled as a temporary file beside it,
//! named `.NAME.tetbound-tmp-PID-XXXXXX` so that a pipeline can recognise what a killed
//! run left, and renamed into place once complete. A destination that is a symbolic link
//! is written through: the link's target is replaced, the link stays. A destination that
//! is not a regular file (a FIFO, `/dev/stdout`, a character device) cannot be replaced
//! atomically: its contents are built in memory and written to it as a stream once
//! complete. Several files (TetGen's `.node`, `.ele`, `.face`) are staged first and
//! committed together.
//!
//! Every temporary file in progress is registered, so that `remove_staged` (called by
//! the binary on SIGINT, SIGTERM or SIGHUP) can delete them; `commit` holds the same
//! lock while it renames, so a signal never falls between two renames of one set.

use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use crate::error::{Error, Result};

/// The temporary files being filled or waiting to be renamed.
static STAGED: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Where a destination's bytes go.
enum Sink {
    /// A temporary file to rename onto `target` (the destination, symlinks resolved).
    Replace { tmp: tempfile::NamedTempFile, target: PathBuf },
    /// A FIFO or device: the bytes, written to it on commit.
    Stream(Vec<u8>),
}

/// One file filled and ready to be committed. Dropping it uncommitted removes its
/// temporary file.
pub struct Staged {
    path: PathBuf,
    sink: Option<Sink>,
}

impl Drop for Staged {
    fn drop(&mut self) {
        if let Some(Sink::Replace { tmp, .. }) = &self.sink {
            unregister(tmp.path());
        }
    }
}

/// What writing to `path` means: the file to replace (symlinks followed), or a stream.
/// A directory, or a destination whose directory does not exist, is an error naming
/// `path`.
fn destination(path: &Path) -> Result<Option<PathBuf>> {
    match std::fs::metadata(path) {
        Ok(m) if m.is_dir() => Err(Error::Usage(format!("{}: is a directory, not a file to write", path.display()))),
        Ok(m) if m.is_file() => std::fs::canonicalize(path).map(Some).map_err(|e| Error::io(path, e)),
        Ok(_) => Ok(None),
        Err(_) => {
            // a dangling symbolic link is written through, as a shell redirection does
            let target = match std::fs::read_link(path) {
                Ok(t) if t.is_relative() => parent(path).join(t),
                Ok(t) => t,
                Err(_) => path.to_path_buf(),
            };
            let dir = parent(&target);
            if !dir.is_dir() {
                return Err(Error::Usage(format!(
                    "{}: the directory {} does not exist",
                    path.display(),
                    dir.display()
                )));
            }
            Ok(Some(target))
        }
    }
}

/// The directory a file lives in ("." for a bare name).
fn parent(path: &Path) -> PathBuf {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Checks, before any work, that `path` can be written: its directory exists and takes
/// a new file (a temporary one is created there and removed), and it is not a directory.
pub fn check_writable(path: &Path) -> Result<()> {
    if let Some(target) = destination(path)? {
        temporary(path, &target)?;
    }
    Ok(())
}

/// A new, registered temporary file beside `target`, named after it.
fn temporary(path: &Path, target: &Path) -> Result<tempfile::NamedTempFile> {
    let name = target.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let prefix = format!(".{}.tetbound-tmp-{}-", name, std::process::id());
    let mut staged = STAGED.lock().unwrap_or_else(|e| e.into_inner());
    let tmp = tempfile::Builder::new().prefix(&prefix).rand_bytes(6).tempfile_in(parent(target)).map_err(|e| {
        Error::io(
            path,
            std::io::Error::new(e.kind(), format!("cannot create a file in {}: {}", parent(target).display(), e)),
        )
    })?;
    staged.push(tmp.path().to_path_buf());
    Ok(tmp)
}

fn unregister(tmp: &Path) {
    let mut staged = STAGED.lock().unwrap_or_else(|e| e.into_inner());
    staged.retain(|p| p != tmp);
}

/// Fills what will become `path` with `fill`, completely, without touching `path` yet.
pub fn stage<F>(path: &Path, fill: F) -> Result<Staged>
where
    F: FnOnce(&mut dyn Write) -> std::io::Result<()>,
{
    let Some(target) = destination(path)? else {
        let mut bytes = Vec::new();
        fill(&mut bytes).map_err(|e| Error::io(path, e))?;
        return Ok(Staged { path: path.to_path_buf(), sink: Some(Sink::Stream(bytes)) });
    };
    let tmp = temporary(path, &target)?;
    // from here on, dropping `staged` removes the temporary file and its registration
    let mut staged = Staged { path: path.to_path_buf(), sink: None };
    let mut w = BufWriter::new(tmp);
    fill(&mut w).and_then(|_| w.flush()).map_err(|e| Error::io(path, e))?;
    let tmp = w.into_inner().map_err(|e| Error::io(path, e.into_error()))?;
    set_mode(&tmp, &target).map_err(|e| Error::io(path, e))?;
    tmp.as_file().sync_all().map_err(|e| Error::io(path, e))?;
    staged.sink = Some(Sink::Replace { tmp, target });
    Ok(staged)
}

/// Puts staged files in place: renames the temporary ones, writes the streams. A signal
/// that arrives meanwhile is handled only once every rename is done.
pub fn commit(mut files: Vec<Staged>) -> Result<()> {
    let mut registry = STAGED.lock().unwrap_or_else(|e| e.into_inner());
    let mut done = Ok(());
    for f in files.iter_mut() {
        done = put(f, &mut registry);
        if done.is_err() {
            break;
        }
    }
    // the files not committed unregister themselves when dropped, which takes the lock
    drop(registry);
    drop(files);
    done
}

/// Puts one staged file in place; `registry` is the held registration lock.
fn put(f: &mut Staged, registry: &mut Vec<PathBuf>) -> Result<()> {
    match f.sink.take() {
        Some(Sink::Replace { tmp, target }) => {
            let tmp_path = tmp.path().to_path_buf();
            let persisted = tmp.persist(&target);
            registry.retain(|p| *p != tmp_path);
            persisted.map(|_| ()).map_err(|e| Error::io(&f.path, e.error))
        }
        Some(Sink::Stream(bytes)) => {
            let mut out = std::fs::OpenOptions::new().write(true).open(&f.path).map_err(|e| Error::io(&f.path, e))?;
            out.write_all(&bytes).and_then(|_| out.flush()).map_err(|e| Error::io(&f.path, e))
        }
        None => Ok(()),
    }
}

/// Writes a file atomically: `fill` writes into a temporary file in the destination's
/// directory, which is renamed over `path` only once `fill` succeeded.
pub fn write_atomic<F>(path: &Path, fill: F) -> Result<()>
where
    F: FnOnce(&mut dyn Write) -> std::io::Result<()>,
{
    commit(vec![stage(path, fill)?])
}

/// Removes every temporary file in progress and holds the lock for good, so nothing is
/// renamed after it: for the binary's signal handler, which exits right after.
pub fn remove_staged() {
    let staged = STAGED.lock().unwrap_or_else(|e| e.into_inner());
    for p in staged.iter() {
        let _ = std::fs::remove_file(p);
    }
    std::mem::forget(staged);
}

/// Gives a staged file the mode of the file it replaces, or rw-r--r-- for a new one
/// (temporary files start private).
#[cfg(unix)]
fn set_mode(tmp: &tempfile::NamedTempFile, target: &Path) -> std::io::Result<()> {
    use std::os::unix::fs::PermissionsExt;
    let mode = std::fs::metadata(target).map(|m| m.permissions().mode() & 0o7777).unwrap_or(0o644);
    tmp.as_file().set_permissions(std::fs::Permissions::from_mode(mode))
}

#[cfg(not(unix))]
fn set_mode(_: &tempfile::NamedTempFile, _: &Path) -> std::io::Result<()> {
    Ok(())
}
