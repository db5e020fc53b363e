//! Writing result files.

use std::path::Path;

use serde::Serialize;

use crate::error::{Error, io_error};

/// Writes `value` as pretty JSON to `path`.
pub fn write_json(path: &Path, value: &impl Serialize) -> Result<(), Error> {
    let text = serde_json::to_string_pretty(value).expect("results serialise");
    std::fs::write(path, text + "\n").map_err(|e| io_error(path, e))
}

/// Writes `text` to `path`.
pub fn write_text(path: &Path, text: &str) -> Result<(), Error> {
    std::fs::write(path, text).map_err(|e| io_error(path, e))
}
