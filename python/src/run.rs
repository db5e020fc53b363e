//! Training into a run folder and tabulating run folders, as `marsnav train` and `marsnav reproduce` do.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use pyo3::prelude::*;
use serde_json::Value;

use crate::value_error;
use marsnav::train::Quiet;
use marsnav::usecase::{PaperTable, RowRuns, TrainRequest, continue_run, tabulate as tabulate_runs, train_to_dir};

/// The keys of a training request that are `marsnav train`'s flags; every other key is a setting.
const FLAGS: [&str; 13] = [
    "config",
    "obs",
    "algo",
    "levels",
    "env",
    "episodes",
    "seed",
    "set",
    "record",
    "record_every",
    "terrain",
    "out",
    "overwrite",
];

/// `key=value` assignments for the settings in `value` under `prefix` (nested objects flattened with
/// dots; a value written as JSON, which TOML reads alike for numbers, booleans, strings and arrays).
fn assignments(prefix: &str, value: &Value, out: &mut Vec<String>) {
    match value {
        Value::Object(map) => {
            for (k, v) in map {
                assignments(&format!("{prefix}{}{k}", if prefix.is_empty() { "" } else { "." }), v, out);
            }
        }
        v => out.push(format!("{prefix}={v}")),
    }
}

/// A [`TrainRequest`] from a JSON object: `marsnav train`'s flags by name, any other key a setting.
fn request(json: &str) -> Result<TrainRequest, String> {
    let root: Value = serde_json::from_str(json).map_err(|e| format!("the configuration is not JSON: {e}"))?;
    let Value::Object(map) = root else { return Err("the configuration must be a dict".into()) };
    let text = |k: &str| -> Result<Option<String>, String> {
        match map.get(k) {
            None | Some(Value::Null) => Ok(None),
            Some(Value::String(s)) => Ok(Some(s.clone())),
            Some(Value::Number(n)) if k == "levels" => Ok(Some(n.to_string())),
            Some(v) => Err(format!("'{k}' must be a string, got {v}")),
        }
    };
    let count = |k: &str| -> Result<Option<u64>, String> {
        match map.get(k) {
            None | Some(Value::Null) => Ok(None),
            Some(v) => v.as_u64().map(Some).ok_or_else(|| format!("'{k}' must be a non-negative integer, got {v}")),
        }
    };
    fn parsed<T: std::str::FromStr<Err = marsnav::Error>>(s: Option<String>) -> Result<Option<T>, String> {
        s.map(|s| s.parse()).transpose().map_err(|e: marsnav::Error| e.to_string())
    }
    let mut r = TrainRequest {
        config: text("config")?.map(PathBuf::from),
        obs: parsed(text("obs")?)?,
        algo: parsed(text("algo")?)?,
        levels: parsed(text("levels")?)?,
        env: parsed(text("env")?)?,
        episodes: count("episodes")?,
        seed: count("seed")?,
        record: match map.get("record") {
            None | Some(Value::Null) => None,
            Some(Value::Bool(b)) => Some(*b),
            Some(v) => return Err(format!("'record' must be true or false, got {v}")),
        },
        record_every: count("record_every")?,
        terrain: text("terrain")?,
        out: text("out")?.map(PathBuf::from),
        overwrite: match map.get("overwrite") {
            None | Some(Value::Null) => false,
            Some(Value::Bool(b)) => *b,
            Some(v) => return Err(format!("'overwrite' must be true or false, got {v}")),
        },
        set: Vec::new(),
    };
    match map.get("set") {
        None | Some(Value::Null) => {}
        Some(Value::Array(items)) => {
            for i in items {
                r.set.push(i.as_str().ok_or_else(|| format!("'set' holds KEY=VALUE strings, got {i}"))?.to_string());
            }
        }
        Some(v @ Value::Object(_)) => assignments("", v, &mut r.set),
        Some(v) => return Err(format!("'set' must be a list of KEY=VALUE strings or a dict, got {v}")),
    }
    for (k, v) in map.iter().filter(|(k, _)| !FLAGS.contains(&k.as_str())) {
        assignments(k, v, &mut r.set);
    }
    Ok(r)
}

/// Trains as the JSON object `config` asks (the keys of `marsnav train`'s flags, any other key a
/// setting) into its run folder, the GIL released; returns `summary.json`'s text. Ctrl-C stops the run
/// as on the command line: it saves its checkpoint and summary, then `KeyboardInterrupt` is raised.
#[pyfunction]
pub fn train(py: Python<'_>, config: &str) -> PyResult<String> {
    let request = request(config).map_err(value_error)?;
    // Wrapped recordings cannot be made here: the wheel is built without them.
    let request = TrainRequest { record: Some(false), ..request };
    let spec = request.start(Path::new("runs")).map_err(value_error)?;
    in_thread(py, move |stop| train_to_dir(&spec, &mut Quiet, stop).map(|(s, _)| s))
}

/// Brings the run the JSON object `config` names (as [`train`] takes it) to its end, whatever its folder
/// holds ([`continue_run`]): trained when new, continued from its state when it stopped early, kept when
/// it ended. Returns `summary.json`'s text.
#[pyfunction]
pub fn continue_training(py: Python<'_>, config: &str) -> PyResult<String> {
    let request = request(config).map_err(value_error)?;
    let request = TrainRequest { record: Some(false), ..request };
    let spec = request.plan(Path::new("runs")).map_err(value_error)?;
    in_thread(py, move |stop| continue_run(&spec, &mut Quiet, stop).map(|r| r.summary))
}

/// Continues the run in `dir` (a single run, or a folder of several seeds) as `marsnav train --resume
/// DIR` does, up to `episodes` (by default the number planned); returns `summary.json`'s text.
#[pyfunction]
#[pyo3(signature = (dir, episodes=None))]
pub fn resume(py: Python<'_>, dir: PathBuf, episodes: Option<u64>) -> PyResult<String> {
    use marsnav::usecase::{FolderKind, Found, inspect_folder, resume_dir, resume_seeds};
    let several = matches!(inspect_folder(&dir).map_err(value_error)?, Found::Ours(FolderKind::Seeds { .. }));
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
    let done = worker.join().map_err(|_| value_error("the training thread panicked"))?.map_err(value_error)?;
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
    fn flags_and_settings_make_the_request() {
        let r =
            request(r#"{"algo": "dqn-her", "episodes": 5, "dqn": {"gamma": 0.9}, "her.k": 2, "set": ["window=50"]}"#)
                .unwrap();
        assert_eq!(r.episodes, Some(5));
        assert_eq!(r.set, vec!["window=50", "dqn.gamma=0.9", "her.k=2"]);
        assert!(request(r#"{"episodes": -3}"#).unwrap_err().contains("'episodes' must be a non-negative integer"));
        assert!(request("[1]").unwrap_err().contains("must be a dict"));
        assert!(request(r#"{"algo": "dqn-fast"}"#).unwrap_err().contains("dqn-fast"));
    }
}
