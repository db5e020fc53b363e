//! Several seeds of one run, in parallel jobs, and their aggregate; a run or a folder of seeds taken up
//! again where it stopped.

use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use super::folder::{self, FolderKind, Found, seed_dir};
use super::run::{RunSpec, check_run, read_terrain, resume_dir, train_to_dir, write_terrain};
use crate::error::{Error, io_error};
use crate::output::{self, Band, SeedsSummary, Summary};
use crate::train::TrainConfig;
use crate::train::{EvalStats, TrainObserver, TrainRun, WindowStats};

/// Makes the observer of one training job (called once per job, from the thread that trains it).
pub type ObserverFactory<'a> = dyn Fn(&RunSpec) -> Box<dyn TrainObserver + Send + 'a> + Sync + 'a;

/// One seed's results: its summary, its training curve and its periodic evaluations.
#[derive(Clone, Debug, PartialEq)]
pub struct SeedRun {
    /// `summary.json`.
    pub summary: Summary,
    /// `curve.csv`.
    pub windows: Vec<WindowStats>,
    /// `eval.csv`.
    pub evals: Vec<(u64, EvalStats)>,
}

impl SeedRun {
    /// The results of a run just trained.
    pub fn of(summary: Summary, run: TrainRun) -> Self {
        Self { summary, windows: run.windows, evals: run.evals }
    }

    /// The results a run folder holds.
    pub fn read(dir: &Path) -> Result<Self, Error> {
        let text = |name: &str| {
            let path = dir.join(name);
            std::fs::read_to_string(&path).map(|t| (t, path.clone())).map_err(|e| io_error(&path, e))
        };
        let (summary, path) = text("summary.json")?;
        let summary = serde_json::from_str(&summary)
            .map_err(|e| Error::Report { path: path.clone(), reason: format!("not a run's summary: {e}") })?;
        let (curve, path) = text("curve.csv")?;
        let windows = output::parse_curve_csv(&curve, &path.display().to_string())?;
        // Runs of releases before eval.csv was read back may lack it: no evaluations to show then.
        let evals = match text("eval.csv") {
            Ok((evals, path)) => output::parse_eval_csv(&evals, &path.display().to_string())?,
            Err(_) => Vec::new(),
        };
        Ok(Self { summary, windows, evals })
    }
}

/// Runs `job(i)` for every `i` below `n`, `jobs` at a time in parallel threads; once `stop` is set, the
/// jobs not yet begun are left out (`None`).
pub(super) fn run_jobs<T: Send>(
    n: usize,
    jobs: usize,
    stop: &AtomicBool,
    job: impl Fn(usize) -> T + Sync,
) -> Vec<Option<T>> {
    let next = AtomicUsize::new(0);
    let results: std::sync::Mutex<Vec<Option<T>>> = std::sync::Mutex::new((0..n).map(|_| None).collect());
    std::thread::scope(|scope| {
        for _ in 0..jobs.clamp(1, n.max(1)) {
            scope.spawn(|| {
                while !stop.load(Ordering::SeqCst) {
                    let i = next.fetch_add(1, Ordering::SeqCst);
                    if i >= n {
                        break;
                    }
                    let result = job(i);
                    results.lock().expect("no thread panicked holding the lock")[i] = Some(result);
                }
            });
        }
    });
    results.into_inner().expect("threads joined")
}

/// Trains every spec of `specs` as [`train_to_dir`] does, `jobs` at a time in parallel threads, in order.
/// Once `stop` is set, the jobs under way stop and save as single runs do and the jobs not yet begun are
/// left out (`None`).
pub fn train_jobs(
    specs: &[RunSpec],
    jobs: usize,
    observer: &ObserverFactory,
    stop: &AtomicBool,
) -> Vec<Option<Result<(Summary, TrainRun), Error>>> {
    run_jobs(specs.len(), jobs, stop, |i| train_to_dir(&specs[i], observer(&specs[i]).as_mut(), stop))
}

/// Brings `spec`'s run to its end, whatever its folder holds: a new or empty folder is trained, a run
/// of marsnav's with the same settings is continued from its state (to `spec.config.episodes`) or, when
/// it already got there, kept as it is. A run of other settings, or a folder that is not marsnav's, is
/// refused.
pub fn continue_run(spec: &RunSpec, observer: &mut dyn TrainObserver, stop: &AtomicBool) -> Result<SeedRun, Error> {
    match folder::inspect(&spec.out)? {
        Found::Free => {
            let (summary, run) = train_to_dir(spec, observer, stop)?;
            Ok(SeedRun::of(summary, run))
        }
        Found::Ours(FolderKind::Run) => {
            let saved = TrainConfig::from_file(&spec.out.join("config.toml"))?.resolve()?;
            let same = |c: &TrainConfig| TrainConfig { episodes: 0, record: Default::default(), ..c.clone() };
            if same(saved.config()) != same(spec.config.config()) {
                return Err(Error::NotOurs {
                    path: spec.out.clone(),
                    reason: "holds a run of other settings: choose another folder for these".into(),
                });
            }
            if let Ok(done) = SeedRun::read(&spec.out)
                && !done.summary.interrupted
                && done.summary.episodes >= spec.config.episodes
            {
                return Ok(done);
            }
            let (summary, run) = resume_dir(&spec.out, Some(spec.config.episodes), observer, stop)?;
            Ok(SeedRun::of(summary, run))
        }
        _ => folder::check(&spec.out, false).map(|_| unreachable!("refused above")),
    }
}

/// `spec` once per seed of `seeds`, each into `spec.out/seed-S/`.
pub fn seed_specs(spec: &RunSpec, seeds: &[u64]) -> Vec<RunSpec> {
    seeds
        .iter()
        .map(|&seed| {
            let config = spec.config.with_seed(seed);
            RunSpec { terrain: spec.terrain.clone(), config, out: seed_dir(&spec.out, seed) }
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
    seeds: &[u64],
    results: Vec<Option<Result<SeedRun, Error>>>,
    wall_s: f64,
) -> Result<SeedsRun, Error> {
    let mut runs = Vec::with_capacity(results.len());
    for r in results.into_iter().flatten() {
        runs.push(r?);
    }
    if runs.is_empty() {
        return Err(Error::Config("stopped before any seed began".into()));
    }
    aggregate_runs(spec, seeds, runs, wall_s)
}

/// [`aggregate_seeds`] of runs that ended (given or read back from their folders), of the planned
/// `seeds`: a seed without a run counts as not run yet, and the aggregate then says it is interrupted.
pub fn aggregate_runs(spec: &RunSpec, seeds: &[u64], runs: Vec<SeedRun>, wall_s: f64) -> Result<SeedsRun, Error> {
    let n = runs.len();
    let bands = output::aggregate_windows(&runs.iter().map(|r| r.windows.as_slice()).collect::<Vec<_>>());
    let evals = eval_bands(&runs);
    let summary = SeedsSummary::of(seeds, runs.into_iter().map(|r| r.summary).collect(), wall_s);
    std::fs::create_dir_all(&spec.out).map_err(|e| io_error(&spec.out, e))?;
    folder::mark(&spec.out, FolderKind::Seeds { seeds: seeds.to_vec() })?;
    output::write_text(&spec.out.join("config.toml"), &spec.config.to_toml())?;
    output::write_json(&spec.out.join("summary.json"), &summary)?;
    output::write_text(&spec.out.join("curve.csv"), &output::band_csv(&bands))?;
    let on = output::run_header(summary.algo, summary.obs, &summary.terrain, summary.fields, summary.env);
    output::plot_bands(&spec.out.join("curve.png"), &format!("{on} ({n} seeds)"), &bands, &evals)?;
    Ok(SeedsRun { summary, bands })
}

/// The greedy evaluations' success over seeds, at each evaluation every seed made.
fn eval_bands(runs: &[SeedRun]) -> Vec<(u64, Band)> {
    let Some(first) = runs.first() else { return Vec::new() };
    first
        .evals
        .iter()
        .filter_map(|&(episode, _)| {
            let at: Option<Vec<f64>> =
                runs.iter().map(|r| r.evals.iter().find(|(e, _)| *e == episode).map(|(_, s)| s.success_rate)).collect();
            at.map(|v| (episode, Band::of(v)))
        })
        .collect()
}

/// Trains `spec` once per seed of `seeds`, `jobs` at a time in parallel threads, each seed into
/// `spec.out/seed-S/` as [`train_to_dir`] does; then writes the aggregate into `spec.out`
/// ([`aggregate_seeds`]). When `stop` is set, the seeds under way stop and save as single runs do, seeds
/// not yet begun are left out, and the aggregate covers the seeds that ran and says it is interrupted;
/// [`resume_seeds`] finishes it.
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
    folder::mark(&spec.out, FolderKind::Seeds { seeds: seeds.to_vec() })?;
    output::write_text(&spec.out.join("config.toml"), &spec.config.to_toml())?;
    write_terrain(&spec.out, &spec.terrain)?;
    let started = std::time::Instant::now();
    let specs = seed_specs(spec, seeds);
    let results = run_jobs(specs.len(), jobs, stop, |i| {
        train_to_dir(&specs[i], observer(&specs[i]).as_mut(), stop).map(|(s, r)| SeedRun::of(s, r))
    });
    Ok(aggregate_seeds(spec, seeds, results, started.elapsed().as_secs_f64())?.summary)
}

/// The seeds a folder of several seeds was made for, and the run they share (`out` the folder).
pub fn seeds_of(dir: &Path) -> Result<(RunSpec, Vec<u64>), Error> {
    let seeds = match folder::inspect(dir)? {
        Found::Ours(FolderKind::Seeds { seeds }) => seeds,
        _ => {
            return Err(Error::Checkpoint {
                path: dir.into(),
                reason: "not a folder of several seeds (one that `train --seeds N` made)".into(),
            });
        }
    };
    let config = TrainConfig::from_file(&dir.join("config.toml"))?;
    // The terrain the seeds share: the folder's copy, or (from releases before it kept one) a seed's.
    let copy = std::iter::once(dir.to_path_buf())
        .chain(seeds.iter().map(|&s| seed_dir(dir, s)))
        .find(|d| d.join("terrain.txt").exists())
        .ok_or_else(|| Error::Checkpoint {
            path: dir.into(),
            reason: "holds no terrain.txt, nor does any of its seeds: nothing to train on".into(),
        })?;
    let name = read_json::<serde_json::Value>(&copy.join("summary.json"))
        .and_then(|v| v.get("terrain").and_then(|t| t.as_str()).map(str::to_string))
        .unwrap_or_else(|| dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default());
    let terrain = read_terrain(&copy, name)?;
    Ok((RunSpec { terrain, config: config.resolve()?, out: dir.to_path_buf() }, seeds))
}

/// A JSON file's value, when it is there and reads as one.
fn read_json<T: serde::de::DeserializeOwned>(path: &Path) -> Option<T> {
    serde_json::from_str(&std::fs::read_to_string(path).ok()?).ok()
}

/// Takes a folder of several seeds up again as a whole: every seed that did not reach `episodes` (by
/// default the number planned) is continued from its state, or trained when it never began, `jobs` at a
/// time; seeds that got there are kept. The aggregate is then written again over every seed that ran.
pub fn resume_seeds(
    dir: &Path,
    episodes: Option<u64>,
    jobs: usize,
    observer: &ObserverFactory,
    stop: &AtomicBool,
) -> Result<SeedsSummary, Error> {
    let (mut spec, seeds) = seeds_of(dir)?;
    if let Some(n) = episodes {
        spec.config = spec.config.with_episodes(n)?;
    }
    let started = std::time::Instant::now();
    let specs = seed_specs(&spec, &seeds);
    let results = run_jobs(specs.len(), jobs, stop, |i| continue_run(&specs[i], observer(&specs[i]).as_mut(), stop));
    // Seeds left out by a stop keep what their folders hold.
    let results =
        results.into_iter().zip(&specs).map(|(r, s)| r.or_else(|| SeedRun::read(&s.out).ok().map(Ok))).collect();
    let before = read_json::<SeedsSummary>(&dir.join("summary.json")).map_or(0.0, |s| s.wall_s);
    Ok(aggregate_seeds(&spec, &seeds, results, before + started.elapsed().as_secs_f64())?.summary)
}
