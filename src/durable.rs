//! Durable writes: a file, or a folder of files, replaced whole or not at all.
//!
//! A run of hours lives in its state, its policies and its summary; a run killed while writing them (out
//! of memory, a pre-empted cluster job, a power cut) must leave the old version or the new one, never a
//! truncated mix. A file is written to a temporary file in the same folder, flushed and synced, then
//! renamed over the old one (a rename within one file system is atomic), and the folder is synced so
//! that the rename itself survives a power cut. A folder (a policy's weights and `policy.json`) is built
//! beside the old one and exchanged with it in one atomic step where the system allows it (Linux), so
//! that its files never disagree.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::error::{Error, io_error};

/// The temporary sibling of `path` a write goes through: hidden, so that listings skip it, and the same
/// for every write of `path`, so that what a killed writer left is overwritten (a file) or cleared (a
/// folder) by the next write. One run folder has one writer.
fn temp_path(path: &Path, tag: &str) -> PathBuf {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    path.with_file_name(format!(".{name}.{tag}"))
}

/// Syncs the folder holding `path`, so that a rename in it is on disk.
fn sync_parent(path: &Path) -> std::io::Result<()> {
    let parent = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    // Folders cannot be opened for syncing on every system; where they cannot, the rename still happened.
    match std::fs::File::open(parent) {
        Ok(dir) => dir.sync_all().or(Ok(())),
        Err(_) => Ok(()),
    }
}

/// A pause inside every durable write, between writing the temporary file and renaming it, so that the
/// kill test can stop a process in the middle of one: built only with the `test-hooks` feature (which
/// `.ci/run` enables for that test), and then read from `MARSNAV_TEST_WRITE_DELAY_MS`.
#[cfg(feature = "test-hooks")]
fn test_delay() {
    if let Some(ms) = std::env::var("MARSNAV_TEST_WRITE_DELAY_MS").ok().and_then(|v| v.parse::<u64>().ok()) {
        std::thread::sleep(std::time::Duration::from_millis(ms));
    }
}

#[cfg(not(feature = "test-hooks"))]
fn test_delay() {}

/// Writes `bytes` to `path` whole or not at all: readers see the old file or the new one.
pub fn write(path: &Path, bytes: &[u8]) -> Result<(), Error> {
    let tmp = temp_path(path, "tmp");
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        drop(f);
        test_delay();
        std::fs::rename(&tmp, path)?;
        sync_parent(path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(|e| io_error(path, e))
}

/// Writes the file `path` through a writer that needs a path of its own (a recording stream), whole or
/// not at all: `fill` writes a temporary sibling, which replaces `path` once `fill` has succeeded.
pub fn write_via(path: &Path, fill: impl FnOnce(&Path) -> Result<(), Error>) -> Result<(), Error> {
    let tmp = temp_path(path, "tmp");
    if let Err(e) = fill(&tmp) {
        let _ = std::fs::remove_file(&tmp);
        return Err(e);
    }
    let synced = std::fs::File::open(&tmp).and_then(|f| f.sync_all());
    let result = synced.and_then(|()| std::fs::rename(&tmp, path)).and_then(|()| sync_parent(path));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(|e| io_error(path, e))
}

/// Replaces the folder `dir` by one that `fill` writes (into an empty folder beside it), whole or not
/// at all: readers see the old folder's files or the new one's, never a mix. A crash can leave the
/// hidden build folder behind; the next replacement clears it.
pub fn replace_dir(dir: &Path, fill: impl FnOnce(&Path) -> Result<(), Error>) -> Result<(), Error> {
    let next = temp_path(dir, "next");
    if next.exists() {
        std::fs::remove_dir_all(&next).map_err(|e| io_error(&next, e))?;
    }
    std::fs::create_dir_all(&next).map_err(|e| io_error(&next, e))?;
    if let Err(e) = fill(&next) {
        let _ = std::fs::remove_dir_all(&next);
        return Err(e);
    }
    test_delay();
    swap_in(&next, dir).map_err(|e| io_error(dir, e))?;
    sync_parent(dir).map_err(|e| io_error(dir, e))?;
    // `next` now holds the old folder (or nothing).
    if next.exists() {
        std::fs::remove_dir_all(&next).map_err(|e| io_error(&next, e))?;
    }
    Ok(())
}

/// Puts folder `next` at `dir`, leaving the old `dir` (if any) at `next`.
#[cfg(target_os = "linux")]
fn swap_in(next: &Path, dir: &Path) -> std::io::Result<()> {
    use std::os::unix::ffi::OsStrExt;
    if !dir.exists() {
        return std::fs::rename(next, dir);
    }
    let c = |p: &Path| std::ffi::CString::new(p.as_os_str().as_bytes()).map_err(std::io::Error::other);
    let (a, b) = (c(next)?, c(dir)?);
    // SAFETY: both are valid NUL-terminated paths; renameat2 only reads them.
    let r = unsafe { libc::renameat2(libc::AT_FDCWD, a.as_ptr(), libc::AT_FDCWD, b.as_ptr(), libc::RENAME_EXCHANGE) };
    if r == 0 { Ok(()) } else { Err(std::io::Error::last_os_error()) }
}

/// Puts folder `next` at `dir`: the old one is moved aside first (a crash between the two renames leaves
/// no `dir` but both folders beside it).
#[cfg(not(target_os = "linux"))]
fn swap_in(next: &Path, dir: &Path) -> std::io::Result<()> {
    if !dir.exists() {
        return std::fs::rename(next, dir);
    }
    let old = temp_path(dir, "old");
    std::fs::rename(dir, &old)?;
    std::fs::rename(next, dir)?;
    std::fs::rename(&old, next)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_file_is_replaced_whole_and_leaves_no_temporary() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("state.bin");
        write(&p, b"first").unwrap();
        write(&p, b"second, longer").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"second, longer");
        assert_eq!(std::fs::read_dir(d.path()).unwrap().count(), 1, "no temporary file is left");
        let e = write(&d.path().join("no-such-folder/x"), b"x").unwrap_err().to_string();
        assert!(e.contains("no-such-folder"), "{e}");
    }

    #[test]
    fn a_folder_is_replaced_as_a_unit() {
        let d = tempfile::tempdir().unwrap();
        let dir = d.path().join("policy");
        let fill = |files: &'static [(&'static str, &'static str)]| {
            move |at: &Path| -> Result<(), Error> {
                for (name, text) in files {
                    write(&at.join(name), text.as_bytes())?;
                }
                Ok(())
            }
        };
        replace_dir(&dir, fill(&[("a", "1"), ("b", "1")])).unwrap();
        replace_dir(&dir, fill(&[("a", "2"), ("c", "2")])).unwrap();
        let mut names: Vec<String> =
            std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
        names.sort();
        assert_eq!(names, ["a", "c"], "the old folder's files are gone with it");
        assert_eq!(std::fs::read_to_string(dir.join("a")).unwrap(), "2");
        // A failed fill leaves the old folder as it was, and nothing beside it.
        let failing = |_: &Path| -> Result<(), Error> { Err(Error::Config("no".into())) };
        assert!(replace_dir(&dir, failing).is_err());
        assert_eq!(std::fs::read_to_string(dir.join("a")).unwrap(), "2");
        assert_eq!(std::fs::read_dir(d.path()).unwrap().count(), 1);
    }
}
