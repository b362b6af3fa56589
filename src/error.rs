//! Errors of the library. Which exit code each means is the binary's business.
//!
//! Every error about user data names the file, and where it can the line, so a user
//! running tetbound over a corpus can find the offending input at once.

use std::fmt;
use std::path::{Path, PathBuf};

/// Everything that can go wrong in tetbound.
#[derive(Debug)]
pub enum Error {
    /// A file could not be parsed: `line` is 1-based, 0 when no single line is at fault.
    Parse { file: PathBuf, line: usize, msg: String },
    /// A file parsed but describes an invalid mesh (bad indices, repeated vertices...).
    Mesh { file: PathBuf, msg: String },
    /// Reading or writing a file failed at the operating-system level.
    Io { file: PathBuf, source: std::io::Error },
    /// The user asked for something that cannot be done as asked.
    Usage(String),
    /// An option value out of its range, or options that do not go together.
    Options(String),
    /// The run ended without a certified mesh: the bound was not reached (or a check the
    /// user asked for failed, such as --require-bijective); the message says which.
    NotReached(String),
}

impl Error {
    /// A parse error at `line` (1-based) of `file`.
    pub fn parse(file: &Path, line: usize, msg: impl Into<String>) -> Error {
        Error::Parse { file: file.to_path_buf(), line, msg: msg.into() }
    }

    /// An invalid-mesh error for `file`.
    pub fn mesh(file: &Path, msg: impl Into<String>) -> Error {
        Error::Mesh { file: file.to_path_buf(), msg: msg.into() }
    }

    /// An operating-system error on `file`.
    pub fn io(file: &Path, source: std::io::Error) -> Error {
        Error::Io { file: file.to_path_buf(), source }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Parse { file, line, msg } if *line > 0 => {
                write!(f, "{}:{}: {}", file.display(), line, msg)
            }
            Error::Parse { file, msg, .. } => write!(f, "{}: {}", file.display(), msg),
            Error::Mesh { file, msg } => write!(f, "{}: invalid mesh: {}", file.display(), msg),
            Error::Io { file, source } => write!(f, "{}: {}", file.display(), source),
            Error::Usage(msg) | Error::Options(msg) => write!(f, "{}", msg),
            Error::NotReached(msg) => write!(f, "not certified: {}", msg),
        }
    }
}

impl std::error::Error for Error {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Error::Io { source, .. } => Some(source),
            _ => None,
        }
    }
}

/// Result with tetbound's error.
pub type Result<T> = std::result::Result<T, Error>;
