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
    /// Reading or writing a file failed. The message holds the system's reason, and the error offers no
    /// `source()`, so that a report of the chain does not say it twice.
    #[error("{path}: {error}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The system's error.
        error: std::io::Error,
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
    /// A run folder named for a new run that already holds one.
    #[error(
        "{path} already holds a run: continue it with --resume, choose another --out, or pass --overwrite to \
         replace it"
    )]
    RunExists {
        /// The folder.
        path: PathBuf,
    },
    /// Training whose numbers went non-finite: it stops, keeping its last good checkpoint.
    #[error(
        "training diverged at episode {episode}: level {level}'s loss is not finite \
         (lower the learning rate or clip harder); the last good checkpoint is kept"
    )]
    Diverged {
        /// The level (0: the moves).
        level: usize,
        /// The episode under way.
        episode: u64,
    },
    /// A size whose memory this machine does not have, refused before allocating it.
    #[error("{what}: about {needed} needed, more than the {available} this machine has")]
    TooLarge {
        /// What was asked for (`a 20000×20000 field`).
        what: String,
        /// The estimate, e.g. `38.4 GB`.
        needed: String,
        /// The machine's memory, e.g. `24.0 GB`.
        available: String,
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
pub fn io_error(path: impl Into<PathBuf>, error: std::io::Error) -> Error {
    Error::Io { path: path.into(), error }
}

/// The library's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;
