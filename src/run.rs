//! A training run on disk, and the evaluation of a saved policy: what `marsnav train` and `marsnav eval`
//! do, as library calls.
//!
//! A run folder holds `config.toml` (the configuration used), `terrain.txt`, `summary.json`, `curve.csv`,
//! `eval.csv`, `curve.png`, `policy/` (the checkpoint: `model.safetensors`, `policy.json` and the terrain
//! it was trained on, `terrain.txt`), `policy-best/` (the same for the best greedy evaluation,
//! [`BestPolicy`]) and `state.bin` (everything needed to continue training).
//! The checkpoint and the state are rewritten at every periodic evaluation and when training is stopped
//! early, so an interrupted run leaves its last policy behind and can resume ([`resume_dir`]).

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use serde::{Deserialize, Serialize};

use crate::agent::checkpoint_dir;
use crate::agent::{BEST_POLICY_DIR, Checkpoint, HierSpec, POLICY_DIR, PolicyMeta};
use crate::config::{EnvKind, TrainConfig};
use crate::env::{Env, GridEnv, ObsEncoding, PhysicsEnv};
use crate::error::{Error, io_error};
use crate::eval::{EvalReport, EvalStats, evaluate};
use crate::nn::Mlp;
use crate::physics::PhysicsConfig;
use crate::report::{self, SeedsSummary, Summary};
use crate::terrain::Terrain;
use crate::train::{BestPolicy, Progress, TrainObserver, TrainRun, TrainState, WindowStats, hierarchy_of, train_from};

/// File name of the terrain copy inside a run folder and a policy folder.
const TERRAIN_FILE: &str = "terrain.txt";

/// File name of the continuous field copy beside it, for a terrain made from a field file.
const FIELD_FILE: &str = "terrain.json";

/// File name of the training state inside a run folder.
const STATE_FILE: &str = "state.bin";

/// A training job: where, on what, how.
#[derive(Clone, Debug)]
pub struct RunSpec {
    /// The terrain to train on.
    pub terrain: Terrain,
    /// The configuration.
    pub config: TrainConfig,
    /// The output folder (created; existing results in it are overwritten).
    pub out: PathBuf,
}

/// A fresh folder `root/ALGO-TERRAIN-sSEED`, with `-2`, `-3`, … appended when taken.
pub fn default_out_dir(root: &Path, cfg: &TrainConfig, terrain: &Terrain) -> PathBuf {
    let base = format!("{}-{}-s{}", cfg.algo, terrain.name, cfg.seed);
    let mut dir = root.join(&base);
    let mut n = 2;
    while dir.exists() {
        dir = root.join(format!("{base}-{n}"));
        n += 1;
    }
    dir
}

/// The world `kind` on `terrain`, observations encoded as `obs`, its random streams seeded by `seed`.
pub fn make_env(
    kind: EnvKind,
    terrain: Terrain,
    physics: &PhysicsConfig,
    obs: ObsEncoding,
    seed: u64,
) -> Result<Box<dyn Env>, Error> {
    Ok(match kind {
        EnvKind::Grid => Box::new(GridEnv::new(terrain, seed)?.with_encoding(obs)),
        EnvKind::Physics => Box::new(PhysicsEnv::new(terrain, physics, seed)?.with_encoding(obs)),
    })
}

/// The world `spec` trains in: its terrain's, or a pool of generated fields ([`crate::config::PoolConfig`]).
fn env_of(spec: &RunSpec) -> Result<Box<dyn Env>, Error> {
    let c = &spec.config;
    if c.pool.fields.is_empty() {
        return make_env(c.env, spec.terrain.clone(), &c.physics, c.obs, c.seed);
    }
    let pool = crate::terrain::GenSpec::parse(&c.pool.fields)?.ok_or_else(|| {
        Error::Config(format!("pool.fields: '{}' is not a generator spec gen:PRESET:WxH:A-B", c.pool.fields))
    })?;
    let envs = pool
        .pool(&c.physics.raster)?
        .into_iter()
        .map(|t| make_env(c.env, t, &c.physics, c.obs, c.seed))
        .collect::<Result<Vec<_>, Error>>()?;
    Ok(Box::new(crate::env::PoolEnv::new(envs, c.pool.episodes_per_field, c.seed)?))
}

/// Checks that `spec` can run: a valid configuration, a terrain with goals, a world that can be built on
/// it, a hierarchy that fits it.
pub fn check(spec: &RunSpec) -> Result<(), Error> {
    spec.config.validate()?;
    let env = env_of(spec)?;
    hierarchy_of(&spec.config, &*env).map(|_| ())
}

/// Writes `terrain` into `dir`: its grid as `terrain.txt` and, when it was made from a continuous field,
/// the field as `terrain.json`.
pub fn write_terrain(dir: &Path, terrain: &Terrain) -> Result<(), Error> {
    report::write_text(&dir.join(TERRAIN_FILE), &terrain.to_ascii())?;
    if let Some(field) = &terrain.field {
        report::write_text(&dir.join(FIELD_FILE), &field.to_json())?;
    }
    Ok(())
}

/// Reads what [`write_terrain`] wrote, under the name `name`: the grid exactly as trained on (not
/// rasterised again), with its field when there is one.
pub fn read_terrain(dir: &Path, name: String) -> Result<Terrain, Error> {
    let mut t = Terrain::from_file(&dir.join(TERRAIN_FILE), &Default::default())?;
    let field_path = dir.join(FIELD_FILE);
    if field_path.exists() {
        let text = std::fs::read_to_string(&field_path).map_err(|e| io_error(&field_path, e))?;
        let field = crate::terrain::Field::from_json(&text, &field_path.display().to_string())?;
        t.cell_size = field.cell_size;
        t.field = Some(field);
    }
    t.name = name;
    Ok(t)
}

/// Saves the policy at every evaluation and the best one when it changes, then passes every event on.
struct Checkpointing<'a> {
    dir: PathBuf,
    best_dir: PathBuf,
    spec: &'a RunSpec,
    hierarchy: HierSpec,
    inner: &'a mut dyn TrainObserver,
}

impl Checkpointing<'_> {
    fn save(&self, dir: &Path, nets: &[Mlp], episodes: u64) -> Result<(), Error> {
        let t = &self.spec.terrain;
        let (net, high) = nets.split_first().expect("the low level");
        let meta = PolicyMeta {
            format: crate::agent::CHECKPOINT_FORMAT,
            algo: self.spec.config.algo.name().to_string(),
            sizes: net.sizes().to_vec(),
            obs: self.spec.config.obs,
            terrain: t.name.clone(),
            width: t.grid.width(),
            height: t.grid.height(),
            start: t.start,
            episodes,
            seed: self.spec.config.seed,
            hierarchy: (!high.is_empty()).then(|| self.hierarchy.clone()),
            high_sizes: high.iter().map(|n| n.sizes().to_vec()).collect(),
        };
        Checkpoint { meta, net: net.clone(), high: high.to_vec() }.save(dir)?;
        write_terrain(dir, t)
    }
}

impl TrainObserver for Checkpointing<'_> {
    fn on_episode(&mut self, progress: &Progress) {
        self.inner.on_episode(progress);
    }
    fn on_window(&mut self, window: &WindowStats) {
        self.inner.on_window(window);
    }
    fn on_eval(&mut self, episode: u64, report: &EvalReport, nets: &[Mlp]) -> Result<(), Error> {
        self.save(&self.dir, nets, episode)?;
        self.inner.on_eval(episode, report, nets)
    }
    fn on_best(&mut self, best: &BestPolicy) -> Result<(), Error> {
        self.save(&self.best_dir, &best.nets, best.episode)?;
        self.inner.on_best(best)
    }
    fn on_state(&mut self, state: &TrainState) -> Result<(), Error> {
        state.save(&self.spec.out.join(STATE_FILE))?;
        self.inner.on_state(state)
    }
    fn train_sink(&mut self, episode: u64) -> Option<&mut dyn crate::eval::EpisodeSink> {
        self.inner.train_sink(episode)
    }
    fn eval_sink(&mut self, episode: u64) -> Option<&mut dyn crate::eval::EpisodeSink> {
        self.inner.eval_sink(episode)
    }
}

/// Trains as `spec` says and writes the run folder; returns the summary and the run.
pub fn train_to_dir(
    spec: &RunSpec,
    observer: &mut dyn TrainObserver,
    stop: &AtomicBool,
) -> Result<(Summary, TrainRun), Error> {
    run_in_dir(spec, None, observer, stop)
}

/// Continues the run in folder `dir` from its last saved state (written at every periodic evaluation
/// and when training is stopped early), up to `episodes` (by default the number it was started with),
/// and rewrites its results as if it had never stopped.
pub fn resume_dir(
    dir: &Path,
    episodes: Option<u64>,
    observer: &mut dyn TrainObserver,
    stop: &AtomicBool,
) -> Result<(Summary, TrainRun), Error> {
    let state_path = dir.join(STATE_FILE);
    if !state_path.exists() {
        return Err(Error::Checkpoint {
            path: dir.into(),
            reason: format!("no {STATE_FILE}: not a run folder, or stopped before its first evaluation"),
        });
    }
    let state = TrainState::load(&state_path)?;
    let mut config = TrainConfig::from_file(&dir.join("config.toml"))?;
    if let Some(n) = episodes {
        config.episodes = n;
    }
    let name = PolicyMeta::load(dir)
        .map(|m| m.terrain)
        .unwrap_or_else(|_| dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default());
    let terrain = read_terrain(dir, name)?;
    let spec = RunSpec { terrain, config, out: dir.to_path_buf() };
    run_in_dir(&spec, Some(state), observer, stop)
}

fn run_in_dir(
    spec: &RunSpec,
    state: Option<TrainState>,
    observer: &mut dyn TrainObserver,
    stop: &AtomicBool,
) -> Result<(Summary, TrainRun), Error> {
    spec.config.validate()?;
    let mut env = env_of(spec)?;
    let hierarchy = hierarchy_of(&spec.config, &*env)?;
    let out = &spec.out;
    std::fs::create_dir_all(out).map_err(|e| io_error(out, e))?;
    report::write_text(&out.join("config.toml"), &spec.config.to_toml())?;
    write_terrain(out, &spec.terrain)?;
    let mut checkpointing = Checkpointing {
        dir: out.join(POLICY_DIR),
        best_dir: out.join(BEST_POLICY_DIR),
        spec,
        hierarchy,
        inner: observer,
    };
    let run = train_from(&mut *env, &spec.config, state, &mut checkpointing, stop)?;
    let summary = Summary::of(&run, &spec.terrain.name, env.kind());
    report::write_json(&out.join("summary.json"), &summary)?;
    report::write_text(&out.join("curve.csv"), &report::curve_csv(&run.windows))?;
    report::write_text(&out.join("eval.csv"), &report::eval_csv(&run.evals))?;
    let title = format!("{} on {} (seed {})", run.config.algo, spec.terrain.name, run.config.seed);
    report::plot_curve(&out.join("curve.png"), &title, &run.windows, &run.evals)?;
    Ok((summary, run))
}

/// What `marsnav eval` reports.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EvalSummary {
    /// The policy folder.
    pub policy: PathBuf,
    /// The algorithm that trained it.
    pub algo: String,
    /// The terrain evaluated on.
    pub terrain: String,
    /// The world evaluated in.
    pub env: String,
    /// The figures.
    pub eval: EvalStats,
}

/// The terrain a policy was trained on (the copy in its folder).
pub fn policy_terrain(policy: &Path) -> Result<Terrain, Error> {
    terrain_of(policy, PolicyMeta::load(policy)?.terrain)
}

/// The terrain copy in a policy folder, under its name at training time.
fn terrain_of(policy: &Path, name: String) -> Result<Terrain, Error> {
    read_terrain(&checkpoint_dir(policy), name)
}

/// Where and how [`eval_policy`] evaluates.
#[derive(Clone, Debug, Default)]
pub struct EvalSpec {
    /// The terrain (by default the one the policy was trained on).
    pub terrain: Option<Terrain>,
    /// The world.
    pub env: EnvKind,
    /// The physics world's settings (with `env` physics).
    pub physics: PhysicsConfig,
}

/// A saved policy and the world it is to run in, checked to fit each other.
pub(crate) fn load_for(policy: &Path, spec: &EvalSpec) -> Result<(Checkpoint, Box<dyn Env>), Error> {
    let ckpt = Checkpoint::load(policy)?;
    let terrain = match &spec.terrain {
        Some(t) => t.clone(),
        None => terrain_of(policy, ckpt.meta.terrain.clone())?,
    };
    let env = make_env(spec.env, terrain, &spec.physics, ckpt.meta.obs, ckpt.meta.seed)?;
    ckpt.check_fits(env.task(), env.obs_dim(), env.n_actions(), policy)?;
    Ok((ckpt, env))
}

/// Evaluates the policy in folder `policy` greedily on every reachable goal, in the world and on the
/// terrain `spec` says.
pub fn eval_policy(policy: &Path, spec: &EvalSpec) -> Result<(EvalSummary, EvalReport), Error> {
    let (ckpt, mut env) = load_for(policy, spec)?;
    let mut greedy = ckpt.policy(env.task().terrain.grid.len());
    let report = evaluate(&mut *env, greedy.as_mut(), None)?;
    let summary = EvalSummary {
        policy: checkpoint_dir(policy),
        algo: ckpt.meta.algo,
        terrain: env.task().terrain.name.clone(),
        env: env.kind().to_string(),
        eval: report.stats,
    };
    Ok((summary, report))
}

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
    pub bands: Vec<report::WindowBand>,
}

/// Writes the aggregate of the seeds' `results` into `spec.out`: `summary.json` ([`SeedsSummary`]),
/// `curve.csv` (mean, min and max per window) and `curve.png` (mean with a shaded min–max band).
/// Results left out (a stopped run) are skipped; an error of any seed is returned.
pub fn aggregate_seeds(
    spec: &RunSpec,
    results: Vec<Option<Result<(Summary, TrainRun), Error>>>,
    wall_s: f64,
) -> Result<SeedsRun, Error> {
    let mut summaries = Vec::with_capacity(results.len());
    let mut curves = Vec::with_capacity(results.len());
    for r in results.into_iter().flatten() {
        let (summary, run) = r?;
        summaries.push(summary);
        curves.push(run.windows);
    }
    if summaries.is_empty() {
        return Err(Error::Config("stopped before any seed began".into()));
    }
    let n = summaries.len();
    let summary = SeedsSummary::of(summaries, wall_s);
    let bands = report::aggregate_windows(&curves.iter().map(Vec::as_slice).collect::<Vec<_>>());
    std::fs::create_dir_all(&spec.out).map_err(|e| io_error(&spec.out, e))?;
    report::write_text(&spec.out.join("config.toml"), &spec.config.to_toml())?;
    report::write_json(&spec.out.join("summary.json"), &summary)?;
    report::write_text(&spec.out.join("curve.csv"), &report::band_csv(&bands))?;
    let title = format!("{} on {} ({n} seeds)", spec.config.algo, spec.terrain.name);
    report::plot_bands(&spec.out.join("curve.png"), &title, &bands)?;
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
    check(spec)?;
    std::fs::create_dir_all(&spec.out).map_err(|e| io_error(&spec.out, e))?;
    report::write_text(&spec.out.join("config.toml"), &spec.config.to_toml())?;
    let started = std::time::Instant::now();
    let results = train_jobs(&seed_specs(spec, seeds), jobs, observer, stop);
    Ok(aggregate_seeds(spec, results, started.elapsed().as_secs_f64())?.summary)
}
