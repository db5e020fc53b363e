//! Evaluating a saved policy: the policy folder, the world it runs in, and what `marsnav eval` reports.

use std::path::{Path, PathBuf};

use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::run::{make_env, read_terrain};
use crate::agent::planner::Planner;
use crate::agent::{Checkpoint, Policy, PolicyMeta, checkpoint_dir};
use crate::error::Error;
use crate::train::EnvKind;
use crate::train::{EpisodeResult, EvalReport, EvalStats, evaluate};
use crate::world::Cell;
use crate::world::env::{Env, ObsEncoding};
use crate::world::physics::PhysicsConfig;
use crate::world::sensing::SensingConfig;
use crate::world::terrain::{GenSpec, RasterConfig, Terrain};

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
    let sensing = ckpt.meta.sensing();
    let env = make_env(spec.env, terrain, &spec.physics, ckpt.meta.obs, &sensing, ckpt.meta.seed)?;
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

/// What is evaluated over a field set: a saved policy, or a classical planner.
#[derive(Clone, Debug, PartialEq)]
pub enum Agent {
    /// A policy folder (or a run folder holding `policy/`).
    Policy(PathBuf),
    /// A planner, sensing as `sensing` says (D* Lite plans on what it sensed; A* sees the whole map).
    Planner(Planner, SensingConfig),
}

/// Most episodes one draw of goals makes (per field): more would not run in any reasonable time, and a
/// mistyped count must not take the machine's memory first.
pub const MAX_EPISODES: usize = 10_000_000;

/// `n` goals from `all`: shuffled by `seed`, repeated as often as `n` needs (`None`: `all` as it is);
/// more than [`MAX_EPISODES`] are refused.
pub fn draw_goals(all: &[Cell], n: Option<usize>, seed: u64) -> Result<Vec<Cell>, Error> {
    let Some(n) = n else { return Ok(all.to_vec()) };
    if n > MAX_EPISODES {
        return Err(Error::Config(format!("{n} episodes: at most {MAX_EPISODES} per field")));
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::with_capacity(n);
    while out.len() < n && !all.is_empty() {
        let mut round = all.to_vec();
        round.shuffle(&mut rng);
        out.extend(round.into_iter().take(n - out.len()));
    }
    Ok(out)
}

/// An [`Agent`] ready to run: a policy's checkpoint read from its folder, or a planner.
enum Loaded<'a> {
    Policy(&'a Path, Box<Checkpoint>),
    Planner(Planner, SensingConfig),
}

/// Where and how [`eval_fields`] evaluates.
#[derive(Clone, Debug, Default)]
pub struct FieldSetSpec {
    /// The fields (empty: the terrain a policy was trained on).
    pub fields: Vec<Terrain>,
    /// The world.
    pub env: EnvKind,
    /// The physics world's settings (with `env` physics).
    pub physics: PhysicsConfig,
    /// Goals per field, drawn by `seed` without repeats (`None`: every reachable goal once).
    pub goals: Option<usize>,
    /// Seed of the goal draws (field `i` draws with `seed + i`).
    pub seed: u64,
    /// Whether each field's report lists its episodes ([`FieldEval::episodes`]).
    pub per_episode: bool,
}

/// One field's figures.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FieldEval {
    /// The field's name.
    pub terrain: String,
    /// Its figures.
    #[serde(flatten)]
    pub stats: EvalStats,
    /// Its episodes in the order run (goal, outcome, moves, shortest path), when asked for
    /// ([`FieldSetSpec::per_episode`]).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub episodes: Vec<EpisodeResult>,
}

/// What `marsnav eval` reports over a field set.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FieldSetSummary {
    /// The policy folder, or the planner's name.
    pub policy: String,
    /// The algorithm that trained the policy, or the planner's name.
    pub algo: String,
    /// The world evaluated in.
    pub env: String,
    /// The figures over every episode of every field.
    pub pooled: EvalStats,
    /// Each field's figures, in order.
    pub fields: Vec<FieldEval>,
}

/// The fields `specs` name, each a terrain file, a bundled name or a generator spec (a seed range
/// `gen:PRESET:WxH:A-B` gives one field per seed), rasterised under `raster`; refused when they come to
/// nothing.
pub fn field_set(specs: &[String], raster: &RasterConfig) -> Result<Vec<Terrain>, Error> {
    let mut fields = Vec::new();
    for spec in specs {
        match GenSpec::parse(spec)? {
            Some(g) => fields.extend(g.pool(raster)?),
            None => fields.push(Terrain::resolve(spec, raster)?),
        }
    }
    if fields.is_empty() {
        return Err(Error::Config("the field set is empty: name at least one terrain".into()));
    }
    Ok(fields)
}

/// Evaluates `agent` greedily on every field of `spec`, field by field (the same goals for any agent
/// given the same seed), and pools the episodes.
pub fn eval_fields(agent: &Agent, spec: &FieldSetSpec) -> Result<(FieldSetSummary, Vec<EvalReport>), Error> {
    if spec.goals == Some(0) {
        return Err(Error::Config("--goals must be at least 1".into()));
    }
    let loaded = match agent {
        Agent::Policy(dir) => Loaded::Policy(dir, Box::new(Checkpoint::load(dir)?)),
        Agent::Planner(p, sensing) => Loaded::Planner(*p, *sensing),
    };
    let (name, algo) = match &loaded {
        Loaded::Policy(dir, c) => (checkpoint_dir(dir).display().to_string(), c.meta.algo.clone()),
        Loaded::Planner(p, _) => (p.name().to_string(), p.name().to_string()),
    };
    let fields = match (&loaded, spec.fields.is_empty()) {
        (_, false) => spec.fields.clone(),
        (Loaded::Policy(dir, c), true) => vec![terrain_of(dir, c.meta.terrain.clone())?],
        (Loaded::Planner(..), true) => return Err(Error::Config("a planner needs a terrain to run on".into())),
    };
    let (mut reports, mut rows, mut all) = (Vec::new(), Vec::new(), Vec::<EpisodeResult>::new());
    let mut kind = String::new();
    for (i, terrain) in fields.into_iter().enumerate() {
        let (mut env, mut policy): (Box<dyn Env>, Box<dyn Policy>) = match &loaded {
            Loaded::Policy(dir, c) => {
                let sensing = c.meta.sensing();
                let env = make_env(spec.env, terrain, &spec.physics, c.meta.obs, &sensing, c.meta.seed)?;
                c.check_fits(env.task(), env.obs_dim(), env.n_actions(), dir)?;
                let policy = c.policy(env.task().terrain.grid.len());
                (env, policy)
            }
            Loaded::Planner(p, sensing) => {
                (make_env(spec.env, terrain, &spec.physics, ObsEncoding::default(), sensing, 0)?, p.policy())
            }
        };
        kind = env.kind().to_string();
        let goals = spec
            .goals
            .map(|n| {
                let all = &env.task().goals;
                draw_goals(all, Some(n.min(all.len())), spec.seed.wrapping_add(i as u64))
            })
            .transpose()?;
        let report = evaluate(&mut *env, policy.as_mut(), goals.as_deref())?;
        let episodes = if spec.per_episode { report.episodes.clone() } else { Vec::new() };
        rows.push(FieldEval { terrain: env.task().terrain.name.clone(), stats: report.stats, episodes });
        all.extend_from_slice(&report.episodes);
        reports.push(report);
    }
    let summary = FieldSetSummary { policy: name, algo, env: kind, pooled: EvalStats::of(&all), fields: rows };
    Ok((summary, reports))
}
