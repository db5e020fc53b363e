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
    /// Training whose numbers went non-finite: it stops, keeping its last good checkpoint if it saved one.
    #[error(
        "training diverged at episode {episode}: level {level}'s loss is not finite \
         (lower the learning rate or clip harder); {}",
        match kept {
            Some(e) => format!("the checkpoint of episode {e} is kept"),
            None => "no checkpoint was saved before it (eval_every sets how often one is)".to_string(),
        }
    )]
    Diverged {
        /// The level (0: the moves).
        level: usize,
        /// The episode under way.
        episode: u64,
        /// The episode of the last checkpoint saved before it, if any.
        kept: Option<u64>,
    },
    /// A field whose start reaches no other free cell: it holds no task.
    #[error("terrain {name}: no free cell can be reached from the start: the goal set is empty")]
    NoGoals {
        /// The field's name.
        name: String,
    },
    /// An output that exists, named without leave to replace it.
    #[error("{path} exists: pass --force to replace it, or name another file")]
    Exists {
        /// The file.
        path: PathBuf,
    },
    /// An output whose name the writer cannot honour (a picture not named `.png`, a field file not `.json`).
    #[error("{path}: {what} is written as {expected}; name a file ending in {expected}")]
    Extension {
        /// The file.
        path: PathBuf,
        /// What was to be written there (`a picture`).
        what: &'static str,
        /// The extension it needs (`.png`).
        expected: &'static str,
    },
    /// A folder that marsnav was to write a run into, which holds something else.
    #[error("{path} {reason}")]
    NotOurs {
        /// The folder.
        path: PathBuf,
        /// What it holds and what to do instead.
        reason: String,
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
