//! Claiming an output file before anything is opened: marsnav never writes over a file it was not told
//! to replace, and never writes a file under a name its own readers or the encoder would not honour.
//!
//! The failure model: a path a user names may be one of their own files (an input given twice, a
//! typo). So a path is checked before any writer opens it — its extension is one the writer produces,
//! it is not a folder, and it does not exist unless the user passed `--force` — and the file is then
//! written through [`crate::durable`], so that a failed write leaves whatever was there whole.

use std::path::Path;

use crate::error::Error;

/// What a command writes into a file of its own, with the extension its writer produces.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FileKind {
    /// A picture (`terrain show --png`, plots): PNG.
    Picture,
    /// A continuous field file (`terrain generate`): JSON, which is how terrain readers tell it from
    /// an ASCII map.
    Field,
    /// A recording for the Rerun viewer.
    Recording,
    /// A table for people: Markdown.
    Table,
    /// A report for programs: JSON.
    Report,
}

impl FileKind {
    /// The extension (with its dot) the writer produces.
    pub fn extension(self) -> &'static str {
        match self {
            FileKind::Picture => ".png",
            FileKind::Field => ".json",
            FileKind::Recording => ".rrd",
            FileKind::Table => ".md",
            FileKind::Report => ".json",
        }
    }

    fn what(self) -> &'static str {
        match self {
            FileKind::Picture => "a picture",
            FileKind::Field => "a field file",
            FileKind::Recording => "a recording",
            FileKind::Table => "a Markdown table",
            FileKind::Report => "a JSON report",
        }
    }
}

/// Checks that `kind` may be written at `path`: the name ends in the kind's extension (any case), the
/// path is not a folder, and nothing is there unless `force`. Call it before opening anything.
pub fn claim_file(path: &Path, kind: FileKind, force: bool) -> Result<(), Error> {
    let expected = kind.extension();
    let named = path.extension().map(|e| format!(".{}", e.to_string_lossy()));
    if !named.is_some_and(|e| e.eq_ignore_ascii_case(expected)) {
        return Err(Error::Extension { path: path.into(), what: kind.what(), expected });
    }
    if path.is_dir() {
        return Err(Error::NotOurs { path: path.into(), reason: "is a folder: name a file".into() });
    }
    if !force && std::fs::symlink_metadata(path).is_ok() {
        return Err(Error::Exists { path: path.into() });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_claim_checks_the_name_the_folder_and_what_is_there() {
        let d = tempfile::tempdir().unwrap();
        let png = d.path().join("a.png");
        claim_file(&png, FileKind::Picture, false).unwrap();
        claim_file(&d.path().join("A.PNG"), FileKind::Picture, false).unwrap();
        let e = claim_file(&d.path().join("a.json"), FileKind::Picture, false).unwrap_err().to_string();
        assert!(e.ends_with("a.json: a picture is written as .png; name a file ending in .png"), "{e}");
        assert!(claim_file(&d.path().join("noext"), FileKind::Field, true).is_err(), "no extension, even forced");
        std::fs::write(&png, "mine").unwrap();
        let e = claim_file(&png, FileKind::Picture, false).unwrap_err().to_string();
        assert!(e.contains("a.png exists: pass --force"), "{e}");
        claim_file(&png, FileKind::Picture, true).unwrap();
        std::fs::create_dir(d.path().join("dir.rrd")).unwrap();
        let e = claim_file(&d.path().join("dir.rrd"), FileKind::Recording, true).unwrap_err().to_string();
        assert!(e.contains("is a folder"), "{e}");
    }
}
