//! Training into a run folder and tabulating run folders, as `marsnav train` and `marsnav reproduce` do.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use pyo3::prelude::*;

use crate::value_error;
use marsnav::train::Quiet;
use marsnav::usecase::{PaperTable, RowRuns, TrainRequest, continue_run, tabulate as tabulate_runs, train_to_dir};

/// A library error of a training call, its command-line flags named as the Python call takes them.
fn train_error(e: impl std::fmt::Display) -> PyErr {
    let text = e
        .to_string()
        .replace("--resume", "marsnav.resume(out)")
        .replace("--overwrite", "\"overwrite\": True")
        .replace("another --out", "another \"out\"")
        .replace("a new --out", "a new \"out\"")
        .replace("with --out", "with \"out\"");
    value_error(text)
}

/// A [`TrainRequest`] from a JSON object, read by serde straight into the library's type: `marsnav
/// train`'s flags by name, any other key a setting. A key that does not fit is named as the dict holds
/// it.
fn request(json: &str) -> Result<TrainRequest, String> {
    let value: serde_json::Value =
        serde_json::from_str(json).map_err(|e| format!("the configuration is not JSON: {e}"))?;
    if !value.is_object() {
        return Err("the configuration must be a dict".into());
    }
    serde_path_to_error::deserialize(value).map_err(|e| {
        let path = e.path().to_string();
        let what = e.into_inner().to_string();
        if path == "." { what } else { format!("config[{path:?}]: {what}") }
    })
}

/// Trains as the JSON object `config` asks (the keys of `marsnav train`'s flags, any other key a
/// setting) into its run folder, the GIL released; returns `summary.json`'s text. Ctrl-C stops the run
/// as on the command line: it saves its checkpoint and summary, then `KeyboardInterrupt` is raised.
#[pyfunction]
pub fn train(py: Python<'_>, config: &str) -> PyResult<String> {
    let request = request(config).map_err(value_error)?;
    // Wrapped recordings cannot be made here: the wheel is built without them.
    let request = TrainRequest { record: Some(false), ..request };
    let spec = request.start(Path::new("runs")).map_err(train_error)?;
    in_thread(py, move |stop| train_to_dir(&spec, &mut Quiet, stop).map(|(s, _)| s))
}

/// Brings the run the JSON object `config` names (as [`train`] takes it) to its end, whatever its folder
/// holds ([`continue_run`]): trained when new, continued from its state when it stopped early, kept when
/// it ended. Returns `summary.json`'s text.
#[pyfunction]
pub fn continue_training(py: Python<'_>, config: &str) -> PyResult<String> {
    let request = request(config).map_err(value_error)?;
    let request = TrainRequest { record: Some(false), ..request };
    let spec = request.plan(Path::new("runs")).map_err(train_error)?;
    in_thread(py, move |stop| continue_run(&spec, &mut Quiet, stop).map(|r| r.summary))
}

/// Continues the run in `dir` (a single run, or a folder of several seeds) as `marsnav train --resume
/// DIR` does, up to `episodes` (by default the number planned); returns `summary.json`'s text.
#[pyfunction]
#[pyo3(signature = (dir, episodes=None))]
pub fn resume(py: Python<'_>, dir: PathBuf, episodes: Option<u64>) -> PyResult<String> {
    use marsnav::usecase::{FolderKind, Found, inspect_folder, resume_dir, resume_seeds};
    let several = matches!(inspect_folder(&dir).map_err(train_error)?, Found::Ours(FolderKind::Seeds { .. }));
    if several {
        let jobs = std::thread::available_parallelism().map_or(1, |n| n.get());
        return in_thread(py, move |stop| {
            let quiet =
                |_: &marsnav::usecase::RunSpec| -> Box<dyn marsnav::train::TrainObserver + Send> { Box::new(Quiet) };
            resume_seeds(&dir, episodes, jobs, &quiet, stop)
        });
    }
    in_thread(py, move |stop| resume_dir(&dir, episodes, &mut Quiet, stop).map(|(s, _)| s))
}

/// Runs `work` in a thread of its own with the GIL released, and its result as JSON text. Ctrl-C sets
/// the flag `work` stops at (a run then saves its checkpoint and summary), then `KeyboardInterrupt` is
/// raised.
fn in_thread<T: serde::Serialize + Send + 'static>(
    py: Python<'_>,
    work: impl FnOnce(&AtomicBool) -> Result<T, marsnav::Error> + Send + 'static,
) -> PyResult<String> {
    let stop = Arc::new(AtomicBool::new(false));
    let flag = stop.clone();
    let worker = std::thread::spawn(move || work(&flag));
    while !worker.is_finished() {
        py.detach(|| std::thread::sleep(Duration::from_millis(20)));
        if let Err(interrupt) = py.check_signals() {
            stop.store(true, Ordering::SeqCst);
            let _ = py.detach(|| worker.join());
            return Err(interrupt);
        }
    }
    let done = worker.join().map_err(|_| value_error("the training thread panicked"))?.map_err(train_error)?;
    serde_json::to_string_pretty(&done).map_err(value_error)
}

/// Tabulates the groups of run folders `groups` (`(folder of seed-S runs, settings label)`) as table
/// `table` of `marsnav reproduce` into `out`; returns `table-N.json`'s text.
#[pyfunction]
pub fn tabulate(table: &str, groups: Vec<(PathBuf, String)>, out: PathBuf, wall_s: f64) -> PyResult<String> {
    let table: PaperTable = table.parse().map_err(value_error)?;
    let groups: Vec<RowRuns> = groups.into_iter().map(|(dir, settings)| RowRuns { dir, settings }).collect();
    let t = tabulate_runs(table, &groups, &out, wall_s).map_err(value_error)?;
    serde_json::to_string_pretty(&t).map_err(value_error)
}

/// The names of the bundled terrains.
#[pyfunction]
pub fn bundled_terrains() -> Vec<&'static str> {
    marsnav::world::terrain::BUNDLED.iter().map(|(n, _)| *n).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_dict_is_read_into_the_request_by_its_names() {
        let r =
            request(r#"{"algo": "dqn-her", "episodes": 5, "dqn": {"gamma": 0.9}, "her.k": 2, "set": ["window=50"]}"#)
                .unwrap();
        assert_eq!(r.episodes, Some(5));
        assert_eq!(r.set, vec!["window=50"]);
        let cfg = r.config().unwrap();
        assert_eq!((cfg.dqn.gamma, cfg.her.k, cfg.window), (0.9, 2, 50));
        let e = request(r#"{"episodes": -3}"#).unwrap_err();
        assert!(e.starts_with("config[\"episodes\"]: invalid value: integer `-3`"), "{e}");
        assert!(request("[1]").unwrap_err().contains("must be a dict"));
        let e = request(r#"{"algo": "dqn-fast"}"#).unwrap_err();
        assert!(e.contains("config[\"algo\"]") && e.contains("unknown algorithm 'dqn-fast'"), "{e}");
    }
}
