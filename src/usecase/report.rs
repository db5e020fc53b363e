//! Reading run folders back: what `marsnav report DIR…` tabulates.

use std::path::Path;

use crate::error::{Error, io_error};
use crate::output::{RunRow, SeedsSummary, Summary};

/// The figures of the run folder `dir` from its `summary.json`: a single run's, or the mean over the
/// seeds of a multi-seed run.
pub fn read_run(dir: &Path) -> Result<RunRow, Error> {
    let path = dir.join("summary.json");
    let text = std::fs::read_to_string(&path).map_err(|e| io_error(&path, e))?;
    let bad = |e: serde_json::Error| Error::Report { path: path.clone(), reason: format!("not a run summary: {e}") };
    let value: serde_json::Value = serde_json::from_str(&text).map_err(bad)?;
    let name = dir.display().to_string();
    let name = name.trim_end_matches('/');
    if value.get("per_seed").is_some() {
        Ok(RunRow::of_seeds(name, &serde_json::from_value::<SeedsSummary>(value).map_err(bad)?))
    } else {
        Ok(RunRow::of_summary(name, &serde_json::from_value::<Summary>(value).map_err(bad)?))
    }
}
