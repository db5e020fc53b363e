//! What several commands read alike: the settings of `--config` and `--set`, a terrain, the jobs at once.

use std::path::Path;

use anyhow::Result;
use marsnav::train::TrainConfig;
use marsnav::world::env::Task;
use marsnav::world::terrain::{RasterConfig, Terrain};

/// The configuration of `--config` (or the defaults) with the `--set` overrides applied (checked when
/// each run resolves it).
pub(super) fn base_config(file: Option<&Path>, set: &[String]) -> Result<TrainConfig> {
    let cfg = match file {
        Some(path) => TrainConfig::from_file(path)?,
        None => TrainConfig::default(),
    };
    Ok(marsnav::train::set_keys(&cfg, set)?)
}

pub(super) fn default_jobs(jobs: Option<u64>) -> usize {
    jobs.map_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()), |j| j as usize)
}

#[cfg(feature = "rerun")]
pub(super) fn load_terrain(spec: &str, raster: &RasterConfig) -> Result<Terrain> {
    let terrain = Terrain::resolve(spec, raster)?;
    note_unreachable(&terrain)?;
    Ok(terrain)
}

/// The fields `specs` name (seed ranges expanded), those without a reachable goal left out with a note;
/// a single field gets the note on unreachable cells that `load_terrain` prints.
pub(super) fn load_fields(specs: &[String], raster: &RasterConfig) -> Result<Vec<Terrain>> {
    if specs.is_empty() {
        return Ok(Vec::new());
    }
    let set = marsnav::usecase::field_set(specs, raster)?;
    if let Some(note) = set.note() {
        eprintln!("note: {note}");
    }
    if let [one] = set.fields.as_slice() {
        note_unreachable(one)?;
    }
    Ok(set.fields)
}

/// Says on stderr which free cells of `terrain` cannot be reached from its start (they are not goals).
pub(super) fn note_unreachable(terrain: &Terrain) -> Result<()> {
    let task = Task::new(terrain.clone())?;
    if !task.unreachable.is_empty() {
        let shown: Vec<String> = task.unreachable.iter().take(8).map(ToString::to_string).collect();
        eprintln!(
            "note: terrain {}: {} free cell(s) cannot be reached from the start and are not goals: {}{}",
            terrain.name,
            task.unreachable.len(),
            shown.join(" "),
            if task.unreachable.len() > 8 { " …" } else { "" }
        );
    }
    Ok(())
}
