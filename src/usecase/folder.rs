//! A run folder's identity: how marsnav knows a folder is one of its runs, and what it may clear.
//!
//! The failure model: `--out` and `--overwrite` name a folder, and a typo or a habit (`--out .`) can
//! name a user's project. So a run is written only into a folder that is missing, empty, or marked as
//! marsnav's own; and `--overwrite` clears only the entries marsnav writes into a run folder, after
//! checking that nothing else is there. A run folder is marked by [`MARKER`], written before anything
//! else; folders of releases before the marker are recognised by a training state carrying its format
//! tag, a summary naming the release that wrote it, or a policy's metadata.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::{Error, io_error};

/// The file that marks a folder as a marsnav run (hidden, so that listings of results skip it).
pub const MARKER: &str = ".marsnav-run.json";

/// What a marked folder holds.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FolderKind {
    /// One training run.
    Run,
    /// Several seeds of one run, each in `seed-S/`, with their aggregate.
    Seeds {
        /// The seeds, in order.
        seeds: Vec<u64>,
    },
}

/// The marker's content.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
struct Marker {
    /// Always `"marsnav-run"`.
    format: String,
    /// The release that made the folder.
    marsnav: String,
    /// What the folder holds.
    holds: FolderKind,
}

const MARKER_FORMAT: &str = "marsnav-run";

/// Marks `dir` (which exists) as a marsnav folder holding `kind`.
pub fn mark(dir: &Path, kind: FolderKind) -> Result<(), Error> {
    let marker = Marker { format: MARKER_FORMAT.into(), marsnav: env!("CARGO_PKG_VERSION").into(), holds: kind };
    crate::output::write_json(&dir.join(MARKER), &marker)
}

/// What a folder is to marsnav.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Found {
    /// Nothing at the path, or an empty folder: anyone's to fill.
    Free,
    /// A marsnav folder holding this.
    Ours(FolderKind),
    /// A folder that is not empty and not marsnav's; its entries, sorted.
    Foreign(Vec<String>),
    /// Something that is not a folder.
    NotAFolder,
}

/// The entries of `dir` (names, sorted; hidden temporaries of interrupted writes left out).
fn entries(dir: &Path) -> Result<Vec<String>, Error> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .map_err(|e| io_error(dir, e))?
        .filter_map(|e| e.ok().map(|e| e.file_name().to_string_lossy().into_owned()))
        .collect();
    names.sort();
    Ok(names)
}

/// What `dir` is ([`Found`]).
pub fn inspect(dir: &Path) -> Result<Found, Error> {
    let meta = match std::fs::symlink_metadata(dir) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Found::Free),
        Err(e) => return Err(io_error(dir, e)),
        Ok(m) => m,
    };
    if !meta.is_dir() {
        return Ok(Found::NotAFolder);
    }
    let names = entries(dir)?;
    if names.is_empty() {
        return Ok(Found::Free);
    }
    if let Some(kind) = read_marker(dir) {
        return Ok(Found::Ours(kind));
    }
    if let Some(kind) = older_run(dir) {
        return Ok(Found::Ours(kind));
    }
    Ok(Found::Foreign(names))
}

fn read_marker(dir: &Path) -> Option<FolderKind> {
    let text = std::fs::read_to_string(dir.join(MARKER)).ok()?;
    let m: Marker = serde_json::from_str(&text).ok()?;
    (m.format == MARKER_FORMAT).then_some(m.holds)
}

/// A run folder of a release before the marker: a state file with its format tag, a summary naming
/// the release that wrote it, or a policy's metadata.
fn older_run(dir: &Path) -> Option<FolderKind> {
    let summary: Option<serde_json::Value> =
        std::fs::read_to_string(dir.join("summary.json")).ok().and_then(|t| serde_json::from_str(&t).ok());
    if let Some(s) = summary.as_ref().filter(|s| s.get("marsnav_version").is_some()) {
        if let Some(seeds) = s.get("seeds").and_then(|v| serde_json::from_value::<Vec<u64>>(v.clone()).ok()) {
            return Some(FolderKind::Seeds { seeds });
        }
        return Some(FolderKind::Run);
    }
    let state = std::fs::read(dir.join("state.bin")).ok();
    if state.is_some_and(|b| b.starts_with(crate::train::TrainState::MAGIC)) {
        return Some(FolderKind::Run);
    }
    crate::agent::PolicyMeta::load(&dir.join(crate::agent::POLICY_DIR)).ok().map(|_| FolderKind::Run)
}

/// Whether marsnav writes an entry of this name into a folder holding `kind`: results, policies, the
/// state, recordings and transfer reports, the seeds' folders, and the hidden temporaries of
/// interrupted writes.
fn written_by_marsnav(name: &str, kind: &FolderKind) -> bool {
    const RUN: [&str; 12] = [
        MARKER,
        "config.toml",
        "terrain.txt",
        "terrain.json",
        "summary.json",
        "curve.csv",
        "eval.csv",
        "curve.png",
        "policy",
        "policy-best",
        "state.bin",
        "recording.rrd",
    ];
    let temporary = name.starts_with('.') && [".tmp", ".next", ".old"].iter().any(|t| name.ends_with(t));
    let report = (name.starts_with("record-") && name.ends_with(".rrd")) || name.starts_with("transfer");
    match kind {
        FolderKind::Run => temporary || report || RUN.contains(&name),
        FolderKind::Seeds { .. } => {
            temporary
                || ["summary.json", "curve.csv", "curve.png", "config.toml", MARKER].contains(&name)
                || name.strip_prefix("seed-").is_some_and(|s| s.parse::<u64>().is_ok())
        }
    }
}

/// Checks that a new run may be written into `dir`, changing nothing: a missing or empty folder may
/// be; a marsnav folder only with `overwrite`, and only when marsnav wrote everything in it (then the
/// folder's kind is returned: it is to be cleared first, [`claim`]); anything else is refused, naming
/// what it holds.
pub fn check(dir: &Path, overwrite: bool) -> Result<Option<FolderKind>, Error> {
    match inspect(dir)? {
        Found::Free => Ok(None),
        Found::NotAFolder => {
            Err(Error::NotOurs { path: dir.into(), reason: "is not a folder: choose another --out".into() })
        }
        Found::Foreign(names) => Err(Error::NotOurs {
            path: dir.into(),
            reason: format!(
                "is not a marsnav run and is not empty (it holds {}): a run is written only into a new or \
                 empty folder; choose another --out",
                listing(&names)
            ),
        }),
        Found::Ours(_) if !overwrite => Err(Error::RunExists { path: dir.into() }),
        Found::Ours(kind) => {
            let mut foreign = Vec::new();
            collect_foreign(dir, &kind, Path::new(""), &mut foreign)?;
            if !foreign.is_empty() {
                return Err(Error::NotOurs {
                    path: dir.into(),
                    reason: format!(
                        "holds files marsnav did not write ({}): --overwrite clears only marsnav's runs; move \
                         them out or choose another --out",
                        listing(&foreign)
                    ),
                });
            }
            Ok(Some(kind))
        }
    }
}

/// Makes `dir` ready for a new run as [`check`] allows: a marsnav run to overwrite is cleared of what
/// marsnav wrote (the folder itself stays).
pub fn claim(dir: &Path, overwrite: bool) -> Result<(), Error> {
    if check(dir, overwrite)?.is_some() {
        for name in entries(dir)? {
            let path = dir.join(&name);
            let removed = if path.is_dir() { std::fs::remove_dir_all(&path) } else { std::fs::remove_file(&path) };
            removed.map_err(|e| io_error(&path, e))?;
        }
    }
    Ok(())
}

/// Checks that a transfer report may be written as the folder `dir`: a missing or empty folder may be;
/// a report that marsnav wrote (its `transfer.json` reads as one) only when `replace`; anything else is
/// refused, naming what it holds.
pub fn check_report_dir(dir: &Path, replace: bool) -> Result<(), Error> {
    let is_report = || {
        let text = std::fs::read_to_string(dir.join("transfer.json")).ok();
        let value = text.and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok());
        value.is_some_and(|v| v.get("agreement").is_some() && v.get("policy").is_some())
    };
    match inspect(dir)? {
        Found::Free => Ok(()),
        Found::NotAFolder => {
            Err(Error::NotOurs { path: dir.into(), reason: "is not a folder: choose another --out".into() })
        }
        _ if is_report() && replace => Ok(()),
        _ if is_report() => Err(Error::NotOurs {
            path: dir.into(),
            reason: "holds a transfer report already: pass --force to replace it, or choose another --out".into(),
        }),
        _ => Err(Error::NotOurs {
            path: dir.into(),
            reason: format!(
                "is not a transfer report and is not empty (it holds {}): choose another --out",
                listing(&entries(dir)?)
            ),
        }),
    }
}

/// Names, shortened after a few: `a, b, c, d, e, f and 3 more`.
pub(super) fn listing(names: &[String]) -> String {
    let shown: Vec<&str> = names.iter().take(6).map(String::as_str).collect();
    let more = names.len().saturating_sub(shown.len());
    if more > 0 { format!("{} and {more} more", shown.join(", ")) } else { shown.join(", ") }
}

/// The entries under `dir` (shown under `shown`) that marsnav did not write into a folder of `kind`.
fn collect_foreign(dir: &Path, kind: &FolderKind, shown: &Path, out: &mut Vec<String>) -> Result<(), Error> {
    for name in entries(dir)? {
        let inner = shown.join(&name);
        if !written_by_marsnav(&name, kind) {
            out.push(inner.display().to_string());
        } else if matches!(kind, FolderKind::Seeds { .. }) && name.starts_with("seed-") && dir.join(&name).is_dir() {
            collect_foreign(&dir.join(&name), &FolderKind::Run, &inner, out)?;
        }
    }
    Ok(())
}

/// The folder of seed `seed` inside a multi-seed run folder.
pub fn seed_dir(dir: &Path, seed: u64) -> PathBuf {
    dir.join(format!("seed-{seed}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_marsnavs_folders_are_cleared_and_only_of_what_marsnav_wrote() {
        let d = tempfile::tempdir().unwrap();
        let run = d.path().join("run");
        assert_eq!(inspect(&run).unwrap(), Found::Free);
        std::fs::create_dir(&run).unwrap();
        assert_eq!(inspect(&run).unwrap(), Found::Free, "an empty folder is free");
        std::fs::write(run.join("config.toml"), "x").unwrap();
        assert_eq!(inspect(&run).unwrap(), Found::Foreign(vec!["config.toml".into()]));
        mark(&run, FolderKind::Run).unwrap();
        std::fs::create_dir(run.join("policy")).unwrap();
        std::fs::write(run.join("record-grid.rrd"), "x").unwrap();
        assert_eq!(inspect(&run).unwrap(), Found::Ours(FolderKind::Run));
        assert!(matches!(claim(&run, false), Err(Error::RunExists { .. })));
        claim(&run, true).unwrap();
        assert_eq!(inspect(&run).unwrap(), Found::Free, "cleared, the folder kept");
        // A user's file inside a run stops the clearing, and the run stays whole.
        mark(&run, FolderKind::Seeds { seeds: vec![0, 1] }).unwrap();
        std::fs::create_dir(run.join("seed-0")).unwrap();
        std::fs::write(run.join("seed-0/summary.json"), "{}").unwrap();
        std::fs::write(run.join("seed-0/notes.md"), "mine").unwrap();
        let e = claim(&run, true).unwrap_err().to_string();
        assert!(e.contains("seed-0/notes.md") && e.contains("did not write"), "{e}");
        assert!(run.join("seed-0/summary.json").exists());
        let file = d.path().join("f");
        std::fs::write(&file, "x").unwrap();
        assert_eq!(inspect(&file).unwrap(), Found::NotAFolder);
        assert!(claim(&file, true).unwrap_err().to_string().contains("is not a folder"));
    }

    #[test]
    fn a_run_of_an_earlier_release_is_recognised_by_what_it_wrote() {
        let d = tempfile::tempdir().unwrap();
        std::fs::write(d.path().join("summary.json"), r#"{"marsnav_version": "0.1.0", "seeds": [3, 4]}"#).unwrap();
        assert_eq!(inspect(d.path()).unwrap(), Found::Ours(FolderKind::Seeds { seeds: vec![3, 4] }));
        std::fs::write(d.path().join("summary.json"), r#"{"name": "mine"}"#).unwrap();
        assert!(matches!(inspect(d.path()).unwrap(), Found::Foreign(_)));
    }
}
