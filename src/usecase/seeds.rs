//! Several seeds of one run, in parallel jobs, and their aggregate.

use std::sync::atomic::AtomicBool;

use super::run::{RunSpec, check_run, train_to_dir};
use crate::error::{Error, io_error};
use crate::output::{self, SeedsSummary, Summary};
use crate::train::TrainConfig;
use crate::train::{TrainObserver, TrainRun, WindowStats};

/// What one seed's training gives back.
type SeedResult = Result<(Summary, TrainRun), Error>;

/// Makes the observer of one training job (called once per job, from the thread that trains it).
pub type ObserverFactory<'a> = dyn Fn(&RunSpec) -> Box<dyn TrainObserver + Send + 'a> + Sync + 'a;

/// Trains every spec of `specs` as [`train_to_dir`] does, `jobs` at a time in parallel threads, in order.
/// Once `stop` is set, the jobs under way stop and save as single runs do and the jobs not yet begun are
/// left out (`None`).
pub fn train_jobs(
    specs: &[RunSpec],
    jobs: usize,
    observer: &ObserverFactory,
    stop: &AtomicBool,
) -> Vec<Option<Result<(Summary, TrainRun), Error>>> {
    let next = std::sync::atomic::AtomicUsize::new(0);
    let results: std::sync::Mutex<Vec<Option<SeedResult>>> =
        std::sync::Mutex::new(specs.iter().map(|_| None).collect());
    std::thread::scope(|scope| {
        for _ in 0..jobs.clamp(1, specs.len().max(1)) {
            scope.spawn(|| {
                while !stop.load(std::sync::atomic::Ordering::SeqCst) {
                    let i = next.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
                    let Some(spec) = specs.get(i) else { break };
                    let result = train_to_dir(spec, observer(spec).as_mut(), stop);
                    results.lock().expect("no thread panicked holding the lock")[i] = Some(result);
                }
            });
        }
    });
    results.into_inner().expect("threads joined")
}

/// `spec` once per seed of `seeds`, each into `spec.out/seed-S/`.
pub fn seed_specs(spec: &RunSpec, seeds: &[u64]) -> Vec<RunSpec> {
    seeds
        .iter()
        .map(|&seed| {
            let config = TrainConfig { seed, ..spec.config.clone() };
            RunSpec { terrain: spec.terrain.clone(), config, out: spec.out.join(format!("seed-{seed}")) }
        })
        .collect()
}

/// A multi-seed run's aggregate: its summary and its curve over seeds.
#[derive(Clone, Debug)]
pub struct SeedsRun {
    /// `summary.json`.
    pub summary: SeedsSummary,
    /// The training curve, mean, min and max over seeds per window.
    pub bands: Vec<output::WindowBand>,
}

/// Writes the aggregate of the seeds' `results` into `spec.out`: `summary.json` ([`SeedsSummary`]),
/// `curve.csv` (mean, min and max per window) and `curve.png` (mean with a shaded min–max band).
/// Results left out (a stopped run) are skipped; an error of any seed is returned.
pub fn aggregate_seeds(
    spec: &RunSpec,
    results: Vec<Option<Result<(Summary, TrainRun), Error>>>,
    wall_s: f64,
) -> Result<SeedsRun, Error> {
    let mut runs = Vec::with_capacity(results.len());
    for r in results.into_iter().flatten() {
        let (summary, run) = r?;
        runs.push((summary, run.windows));
    }
    if runs.is_empty() {
        return Err(Error::Config("stopped before any seed began".into()));
    }
    aggregate_runs(spec, runs, wall_s)
}

/// [`aggregate_seeds`] of runs given as their summaries and training curves (as read back from their
/// folders).
pub fn aggregate_runs(spec: &RunSpec, runs: Vec<(Summary, Vec<WindowStats>)>, wall_s: f64) -> Result<SeedsRun, Error> {
    let n = runs.len();
    let (summaries, curves): (Vec<Summary>, Vec<Vec<WindowStats>>) = runs.into_iter().unzip();
    let summary = SeedsSummary::of(summaries, wall_s);
    let bands = output::aggregate_windows(&curves.iter().map(Vec::as_slice).collect::<Vec<_>>());
    std::fs::create_dir_all(&spec.out).map_err(|e| io_error(&spec.out, e))?;
    output::write_text(&spec.out.join("config.toml"), &spec.config.to_toml())?;
    output::write_json(&spec.out.join("summary.json"), &summary)?;
    output::write_text(&spec.out.join("curve.csv"), &output::band_csv(&bands))?;
    let title = format!("{} on {} ({n} seeds)", spec.config.algo, spec.terrain.name);
    output::plot_bands(&spec.out.join("curve.png"), &title, &bands)?;
    Ok(SeedsRun { summary, bands })
}

/// Trains `spec` once per seed of `seeds`, `jobs` at a time in parallel threads, each seed into
/// `spec.out/seed-S/` as [`train_to_dir`] does; then writes the aggregate into `spec.out`
/// ([`aggregate_seeds`]). When `stop` is set, the seeds under way stop and save as single runs do, seeds
/// not yet begun are left out, and the aggregate covers the seeds that ran.
pub fn train_seeds(
    spec: &RunSpec,
    seeds: &[u64],
    jobs: usize,
    observer: &ObserverFactory,
    stop: &AtomicBool,
) -> Result<SeedsSummary, Error> {
    if seeds.is_empty() {
        return Err(Error::Config("at least one seed is needed".into()));
    }
    check_run(spec)?;
    std::fs::create_dir_all(&spec.out).map_err(|e| io_error(&spec.out, e))?;
    output::write_text(&spec.out.join("config.toml"), &spec.config.to_toml())?;
    let started = std::time::Instant::now();
    let results = train_jobs(&seed_specs(spec, seeds), jobs, observer, stop);
    Ok(aggregate_seeds(spec, results, started.elapsed().as_secs_f64())?.summary)
}
