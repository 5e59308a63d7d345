//! The crate's one error type: every variant names the file or folder it is about.

use std::path::PathBuf;

/// Why a run folder's file could not be read, written or locked.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The operating system refused an operation on a named file.
    #[error("{}: {action}: {source}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// What was being done, e.g. `read`, `rename temporary file into place`.
        action: &'static str,
        /// The OS error.
        source: std::io::Error,
    },
    /// A file whose content breaks the contract: bad JSON, a CSV row of the wrong width, another header, a record
    /// of another format or a newer version, fewer rows than a checkpoint expects.
    #[error("{}: {reason}", path.display())]
    Malformed {
        /// The file.
        path: PathBuf,
        /// What is wrong, with the line where there is one.
        reason: String,
    },
    /// Another process (or another open in this one) holds the run folder's lock.
    #[error("{} is in use by {holder}", dir.display())]
    Locked {
        /// The run folder.
        dir: PathBuf,
        /// Who holds it: pid, host and start time, as its lock file says.
        holder: String,
    },
}

impl Error {
    pub(crate) fn io(
        path: impl Into<PathBuf>,
        action: &'static str,
        source: std::io::Error,
    ) -> Self {
        Self::Io {
            path: path.into(),
            action,
            source,
        }
    }

    pub(crate) fn malformed(path: impl Into<PathBuf>, reason: impl Into<String>) -> Self {
        Self::Malformed {
            path: path.into(),
            reason: reason.into(),
        }
    }
}

/// Shorthand used throughout the crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;
