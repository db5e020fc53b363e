//! The library's error type: every failure a user can cause, with what it needs to say where and why.

use std::path::PathBuf;

/// Everything that can go wrong in marsnav's library calls.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A terrain file that does not parse; names the file, line and column.
    #[error("{path}:{line}:{column}: {message}")]
    TerrainSyntax {
        /// The file (or the name of a bundled terrain).
        path: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What was found and what was expected.
        message: String,
    },
    /// A terrain that parses but cannot host the task.
    #[error("terrain {name}: {reason}")]
    Terrain {
        /// The terrain's name or file.
        name: String,
        /// Why it cannot be used.
        reason: String,
    },
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A configuration that does not parse or holds a value out of range.
    #[error("configuration: {0}")]
    Config(String),
    /// A checkpoint that cannot be read, or that does not fit the terrain or the network it is loaded into.
    #[error("checkpoint {path}: {reason}")]
    Checkpoint {
        /// The checkpoint file or folder.
        path: PathBuf,
        /// What does not fit.
        reason: String,
    },
    /// A name that is not one of the valid ones (algorithm, goal strategy, bundled terrain …).
    #[error("unknown {what} '{given}'; valid: {valid}")]
    Unknown {
        /// What kind of name.
        what: &'static str,
        /// The name given.
        given: String,
        /// The valid names, comma-separated.
        valid: String,
    },
    /// A results file (summary, curve, plot) could not be produced.
    #[error("report {path}: {reason}")]
    Report {
        /// The file being written.
        path: PathBuf,
        /// Why it failed.
        reason: String,
    },
}

/// Shorthand for an I/O error on `path`.
pub fn io_error(path: impl Into<PathBuf>, source: std::io::Error) -> Error {
    Error::Io { path: path.into(), source }
}

/// The library's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;
