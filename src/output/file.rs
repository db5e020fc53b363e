//! Writing result files, each whole or not at all ([`crate::durable`]).

use std::path::Path;

use serde::Serialize;

use crate::error::Error;

/// Writes `value` as pretty JSON to `path`.
pub fn write_json(path: &Path, value: &impl Serialize) -> Result<(), Error> {
    let text = serde_json::to_string_pretty(value).expect("results serialise");
    crate::durable::write(path, (text + "\n").as_bytes())
}

/// Writes `text` to `path`, whole or not at all.
pub fn write_text(path: &Path, text: &str) -> Result<(), Error> {
    crate::durable::write(path, text.as_bytes())
}
