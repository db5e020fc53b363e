//! A training run on disk, and the evaluation of a saved policy: what `marsnav train` and `marsnav eval`
//! do, as library calls.
//!
//! A run folder holds `config.toml` (the configuration used), `summary.json`, `curve.csv`, `eval.csv`,
//! `curve.png` and `policy/` (the checkpoint: `model.safetensors`, `policy.json` and the terrain it was
//! trained on, `terrain.txt`). The checkpoint is rewritten at every periodic evaluation, so an interrupted
//! run leaves its last policy behind.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use serde::{Deserialize, Serialize};

use crate::agent::checkpoint_dir;
use crate::agent::{Checkpoint, PolicyMeta, QPolicy};
use crate::config::TrainConfig;
use crate::env::{Env, GridEnv};
use crate::error::{Error, io_error};
use crate::eval::{EvalReport, EvalStats, evaluate};
use crate::nn::Mlp;
use crate::report::{self, Summary};
use crate::terrain::Terrain;
use crate::train::{Progress, TrainObserver, TrainRun, WindowStats, train};

/// File name of the terrain copy inside a policy folder.
const TERRAIN_FILE: &str = "terrain.txt";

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

/// Saves the policy at every evaluation, then passes every event on.
struct Checkpointing<'a> {
    dir: PathBuf,
    spec: &'a RunSpec,
    inner: &'a mut dyn TrainObserver,
}

impl Checkpointing<'_> {
    fn save(&self, net: &Mlp, episodes: u64) -> Result<(), Error> {
        let t = &self.spec.terrain;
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
        };
        Checkpoint { meta, net: net.clone() }.save(&self.dir)?;
        report::write_text(&self.dir.join(TERRAIN_FILE), &t.to_ascii())
    }
}

impl TrainObserver for Checkpointing<'_> {
    fn on_episode(&mut self, progress: &Progress) {
        self.inner.on_episode(progress);
    }
    fn on_window(&mut self, window: &WindowStats) {
        self.inner.on_window(window);
    }
    fn on_eval(&mut self, episode: u64, report: &EvalReport, net: &Mlp) -> Result<(), Error> {
        self.save(net, episode)?;
        self.inner.on_eval(episode, report, net)
    }
}

/// Trains as `spec` says and writes the run folder; returns the summary and the run.
pub fn train_to_dir(
    spec: &RunSpec,
    observer: &mut dyn TrainObserver,
    stop: &AtomicBool,
) -> Result<(Summary, TrainRun), Error> {
    spec.config.validate()?;
    let out = &spec.out;
    std::fs::create_dir_all(out).map_err(|e| io_error(out, e))?;
    report::write_text(&out.join("config.toml"), &spec.config.to_toml())?;
    let mut env = GridEnv::new(spec.terrain.clone(), spec.config.seed)?.with_encoding(spec.config.obs);
    let mut checkpointing = Checkpointing { dir: out.join("policy"), spec, inner: observer };
    let run = train(&mut env, &spec.config, &mut checkpointing, stop)?;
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
    let path = checkpoint_dir(policy).join(TERRAIN_FILE);
    let mut t = Terrain::from_file(&path)?;
    if let Ok(c) = Checkpoint::load(policy) {
        t.name = c.meta.terrain;
    }
    Ok(t)
}

/// Evaluates the policy in folder `policy` greedily on every reachable goal of `terrain` (by default
/// the terrain it was trained on).
pub fn eval_policy(policy: &Path, terrain: Option<Terrain>) -> Result<(EvalSummary, EvalReport), Error> {
    let ckpt = Checkpoint::load(policy)?;
    let terrain = match terrain {
        Some(t) => t,
        None => policy_terrain(policy)?,
    };
    let mut env = GridEnv::new(terrain, ckpt.meta.seed)?.with_encoding(ckpt.meta.obs);
    ckpt.check_fits(env.task(), env.obs_dim(), env.n_actions(), policy)?;
    let report = evaluate(&mut env, &mut QPolicy::new(ckpt.net), None)?;
    let summary = EvalSummary {
        policy: checkpoint_dir(policy),
        algo: ckpt.meta.algo,
        terrain: env.task().terrain.name.clone(),
        env: env.kind().to_string(),
        eval: report.stats,
    };
    Ok((summary, report))
}
