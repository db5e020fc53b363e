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

use super::fields::{FieldSet, field_set};
use super::folder::{FolderKind, Found};
use crate::agent::hierarchy::HierSpec;
use crate::agent::nn::Mlp;
use crate::agent::{BEST_POLICY_DIR, Checkpoint, POLICY_DIR, PolicyMeta};
use crate::error::{Error, io_error};
use crate::output::{self, Summary, TrainedOn};
use crate::train::EvalReport;
use crate::train::{BestPolicy, Progress, TrainObserver, TrainRun, TrainState, WindowStats, hierarchy_of, train_from};
use crate::train::{EnvKind, RunConfig, TrainConfig};
use crate::world::env::{Env, GridEnv, ObsEncoding, PhysicsEnv};
use crate::world::physics::PhysicsConfig;
use crate::world::sensing::SensingConfig;
use crate::world::terrain::Terrain;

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
    /// The configuration, resolved ([`TrainConfig::resolve`]).
    pub config: RunConfig,
    /// The output folder (created; existing results in it are overwritten).
    pub out: PathBuf,
}

/// A fresh folder `root/ALGO-OBS-TERRAIN[-physics]-sSEED` for a run of `cfg` on `trained_on` (a pool's
/// spec or a terrain's name), with `-2`, `-3`, … appended when taken: e.g.
/// `runs/gdh-dqn-local-gusev-30x30-0-199-s0`.
pub fn default_out_dir(root: &Path, cfg: &TrainConfig, trained_on: &str) -> PathBuf {
    let world = if cfg.env == EnvKind::Grid { String::new() } else { format!("-{}", cfg.env) };
    let base = format!("{}-{}-{}{world}-s{}", cfg.algo, cfg.obs.name(), slug(trained_on), cfg.seed);
    let mut dir = root.join(&base);
    let mut n = 2;
    while dir.exists() {
        dir = root.join(format!("{base}-{n}"));
        n += 1;
    }
    dir
}

/// A terrain as a folder name: a generator spec without `gen:` and with its colons as dashes, a path
/// by its file's stem, anything but letters, digits, `.`, `_` and `-` as a dash; the specs of a set
/// ([`SPEC_SEPARATOR`](super::fields::SPEC_SEPARATOR)) each so, joined by `_`, the first two named and
/// the others counted.
pub fn slug(terrain: &str) -> String {
    let parts: Vec<&str> = terrain.split(super::fields::SPEC_SEPARATOR).collect();
    match parts.as_slice() {
        [one] => slug_one(one),
        [a, b] => format!("{}_{}", slug_one(a), slug_one(b)),
        [a, b, rest @ ..] => format!("{}_{}_and-{}-more", slug_one(a), slug_one(b), rest.len()),
        [] => unreachable!("split gives at least one part"),
    }
}

fn slug_one(terrain: &str) -> String {
    let t = terrain.strip_prefix("gen:").unwrap_or(terrain);
    let t = if t.contains(['/', '\\']) {
        Path::new(t).file_stem().map_or(t.into(), |s| s.to_string_lossy())
    } else {
        t.into()
    };
    let mut out = String::new();
    for c in t.chars() {
        let c = if c.is_ascii_alphanumeric() || "._-".contains(c) { c } else { '-' };
        if !(c == '-' && out.ends_with('-')) {
            out.push(c);
        }
    }
    out.trim_matches('-').to_string()
}

/// The world `kind` on `terrain`, observations encoded as `obs`, the rover sensing as `sensing`, its
/// random streams seeded by `seed`: the one constructor of every world a run, an evaluation or the
/// Python package uses.
pub fn make_env(
    kind: EnvKind,
    terrain: Terrain,
    physics: &PhysicsConfig,
    obs: ObsEncoding,
    sensing: &SensingConfig,
    seed: u64,
) -> Result<Box<dyn Env + Send + Sync>, Error> {
    Ok(match kind {
        EnvKind::Grid => Box::new(grid_env(terrain, obs, sensing, seed)?),
        EnvKind::Physics => {
            Box::new(PhysicsEnv::new(terrain, physics, seed)?.with_encoding(obs).with_sensing(*sensing)?)
        }
    })
}

/// The grid world of [`make_env`], as its own type (for many worlds stepped in one call).
pub fn grid_env(terrain: Terrain, obs: ObsEncoding, sensing: &SensingConfig, seed: u64) -> Result<GridEnv, Error> {
    GridEnv::new(terrain, seed)?.with_encoding(obs).with_sensing(*sensing)
}

/// The world `spec` trains in, and the pool's fields when it trains on a pool.
struct World {
    env: Box<dyn Env>,
    pool: Option<FieldSet>,
}

/// The world `spec` trains in: its terrain's, or a pool of generated fields
/// ([`crate::train::PoolConfig`]), those without a reachable goal left out.
fn world_of(spec: &RunSpec) -> Result<World, Error> {
    let c = &spec.config;
    let sensing = c.sensing;
    if c.pool.fields.is_empty() {
        let env = make_env(c.env, spec.terrain.clone(), &c.physics, c.obs, &sensing, c.seed)?;
        return Ok(World { env, pool: None });
    }
    let set = field_set(&c.pool.fields, &c.physics.raster)?.eval_first(c.pool.eval_fields as usize);
    let sizes = |t: &Terrain| (t.grid.width(), t.grid.height());
    if let Some(other) = set.fields.iter().find(|t| sizes(t) != sizes(&set.fields[0])) {
        let (first, (w, h), (u, v)) = (&set.fields[0].name, sizes(&set.fields[0]), sizes(other));
        let why = if c.obs.is_map_bound() {
            Some("a map-bound observation needs fields of one size: train with --obs local")
        } else if c.algo.is_hierarchical() && c.hier.action_space == crate::agent::hierarchy::ActionSpace::Map {
            Some("subgoals over the whole map need fields of one size: use hier.action_space = \"window\"")
        } else {
            None
        };
        if let Some(why) = why {
            return Err(Error::Config(format!(
                "the pool mixes sizes ({first} is {w}×{h}, {} is {u}×{v}): {why}",
                other.name
            )));
        }
    }
    let envs = set
        .fields
        .iter()
        .map(|t| make_env(c.env, t.clone(), &c.physics, c.obs, &sensing, c.seed).map(|e| e as Box<dyn Env>))
        .collect::<Result<Vec<_>, Error>>()?;
    let env = Box::new(crate::world::env::PoolEnv::new(envs, c.pool.episodes_per_field, c.seed)?);
    Ok(World { env, pool: Some(set) })
}

/// The fields of `pool` that `episodes` training episodes of a run of `config` met, with their episodes:
/// the pool's draw replayed ([`PoolEnv::episodes_per_field_met`](crate::world::env::PoolEnv::episodes_per_field_met)).
fn fields_met(pool: &FieldSet, config: &RunConfig, episodes: u64) -> Vec<output::FieldMet> {
    let (n, every) = (pool.fields.len(), config.pool.episodes_per_field);
    let met = crate::world::env::PoolEnv::episodes_per_field_met(n, every, config.seed, episodes);
    pool.fields
        .iter()
        .zip(met)
        .filter(|&(_, episodes)| episodes > 0)
        .map(|(t, episodes)| output::FieldMet { field: t.name.clone(), episodes })
        .collect()
}

/// What a run of `spec` trains on, `pool` its pool's fields when it has one.
fn describe(spec: &RunSpec, pool: Option<&FieldSet>) -> TrainedOn {
    let env = spec.config.env;
    match pool {
        Some(set) => {
            let p = &spec.config.pool;
            let eval_set = set.eval_set(p.eval_fields as usize, p.eval_goal_count());
            TrainedOn { terrain: set.named_as(), fields: set.fields.len(), env, eval_set }
        }
        None => TrainedOn::single(&spec.terrain.name, env),
    }
}

/// Checks that `spec` can run: a terrain with goals (a pool with at least one field that has them), a
/// world that can be built on it, a hierarchy that fits it (its configuration was checked when it was
/// resolved). Returns the notes a user should see before it starts: the fields of a pool left out.
pub fn check_run(spec: &RunSpec) -> Result<Vec<String>, Error> {
    let world = world_of(spec)?;
    hierarchy_of(&spec.config, &*world.env)?;
    Ok(world.pool.and_then(|p| p.note()).into_iter().collect())
}

/// What a run of `spec` trains on ([`TrainedOn`]): the header, folder name and summary say it.
pub fn trained_on(spec: &RunSpec) -> Result<TrainedOn, Error> {
    Ok(describe(spec, world_of(spec)?.pool.as_ref()))
}

/// Writes `terrain` into `dir`: its grid as `terrain.txt` and, when it was made from a continuous field,
/// the field as `terrain.json`.
pub fn write_terrain(dir: &Path, terrain: &Terrain) -> Result<(), Error> {
    output::write_text(&dir.join(TERRAIN_FILE), &terrain.to_ascii())?;
    if let Some(field) = &terrain.field {
        output::write_text(&dir.join(FIELD_FILE), &field.to_json())?;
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
        let field = crate::world::terrain::Field::from_json(&text, &field_path.display().to_string())?;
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
    on: TrainedOn,
    hierarchy: HierSpec,
    inner: &'a mut dyn TrainObserver,
}

impl Checkpointing<'_> {
    fn save(&self, dir: &Path, nets: &[Mlp], episodes: u64) -> Result<(), Error> {
        let t = &self.spec.terrain;
        let (net, high) = nets.split_first().expect("the low level");
        let meta = PolicyMeta {
            format: crate::agent::CHECKPOINT_FORMAT,
            algo: self.spec.config.algo,
            sizes: net.sizes().to_vec(),
            obs: self.spec.config.obs,
            terrain: self.on.terrain.clone(),
            fields: self.on.fields,
            env: self.on.env,
            eval_set: Some(self.on.eval_set.clone()),
            width: t.grid.width(),
            height: t.grid.height(),
            start: t.start,
            episodes,
            seed: self.spec.config.seed,
            hierarchy: (!high.is_empty()).then(|| self.hierarchy.clone()),
            high_sizes: high.iter().map(|n| n.sizes().to_vec()).collect(),
            sensing: (self.spec.config.obs == ObsEncoding::Local).then_some(self.spec.config.sensing),
            acting: self.spec.config.acting(),
        };
        let ckpt = Checkpoint { meta, net: net.clone(), high: high.to_vec() };
        // The weights, the metadata and the terrain change together.
        crate::durable::replace_dir(dir, |at| {
            ckpt.write_into(at)?;
            write_terrain(at, t)
        })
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
    fn train_sink(&mut self, episode: u64) -> Option<&mut dyn crate::train::EpisodeSink> {
        self.inner.train_sink(episode)
    }
    fn eval_sink(&mut self, episode: u64) -> Option<&mut dyn crate::train::EpisodeSink> {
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

/// Refuses what is not a single run's folder to continue: no folder, a file, a folder of another kind.
fn check_run_dir(dir: &Path) -> Result<(), Error> {
    let bad = |reason: String| Err(Error::Checkpoint { path: dir.into(), reason });
    match super::folder::inspect(dir)? {
        Found::NotAFolder => return bad("not a folder: --resume takes a run folder".into()),
        Found::Free if !dir.exists() => return bad("no such folder to resume".into()),
        Found::Ours(FolderKind::Seeds { .. }) => {
            return bad("a folder of several seeds: resume it as a whole (resume_seeds)".into());
        }
        _ => {}
    }
    if dir.join("config.toml").exists() && dir.join(TERRAIN_FILE).exists() {
        return Ok(());
    }
    bad("not a run folder to resume: it holds no config.toml and terrain.txt".into())
}

/// Where [`resume_dir`] continues a run folder from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ResumePoint {
    /// Episodes done in the saved state (`None`: no state yet, the run starts over).
    pub state_episode: Option<u64>,
    /// Episodes behind the policy in `policy/` (`None`: none saved yet). Later than the state's when the
    /// run was killed between writing the policy and writing the state: the resumed run rewrites it.
    pub policy_episode: Option<u64>,
}

/// Where the run in `dir` would continue from, read without resuming it. A run whose state is gone
/// although it saved results (it finished, or evaluated at least once) is refused: starting it over would
/// replace them.
pub fn resume_point(dir: &Path) -> Result<ResumePoint, Error> {
    check_run_dir(dir)?;
    let state_path = dir.join(STATE_FILE);
    let state_episode = if state_path.exists() { Some(TrainState::load(&state_path)?.run.episodes) } else { None };
    let policy_episode = PolicyMeta::load(&dir.join(POLICY_DIR)).ok().map(|m| m.episodes);
    if state_episode.is_none() {
        let finished = std::fs::read_to_string(dir.join("summary.json"))
            .ok()
            .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
            .is_some_and(|v| v.get("interrupted") == Some(&serde_json::Value::Bool(false)));
        let saved = match (finished, policy_episode) {
            (true, _) => Some("the run finished".to_string()),
            (false, Some(e)) => Some(format!("the run saved its policy at episode {e}")),
            (false, None) if dir.join("summary.json").exists() => Some("the run wrote its summary".to_string()),
            _ => None,
        };
        if let Some(saved) = saved {
            return Err(Error::Checkpoint {
                path: dir.into(),
                reason: format!(
                    "{saved} but its training state ({STATE_FILE}) is gone, so it cannot continue; starting over \
                     would replace its results: pass --overwrite with --out to train it again from episode 0, \
                     or train into a new --out"
                ),
            });
        }
    }
    Ok(ResumePoint { state_episode, policy_episode })
}

/// Continues the run in folder `dir` from its last saved state (written at every periodic evaluation,
/// when training is stopped early and when it ends), up to `episodes` (by default the number it was
/// started with), and rewrites its results as if it had never stopped. A run killed before its first
/// state starts over from its `config.toml` ([`resume_point`] tells which).
pub fn resume_dir(
    dir: &Path,
    episodes: Option<u64>,
    observer: &mut dyn TrainObserver,
    stop: &AtomicBool,
) -> Result<(Summary, TrainRun), Error> {
    resume_point(dir)?;
    let state_path = dir.join(STATE_FILE);
    let config_path = dir.join("config.toml");
    let state = if state_path.exists() { Some(TrainState::load(&state_path)?) } else { None };
    let mut config = TrainConfig::from_file(&config_path)?;
    if let Some(n) = episodes {
        config.episodes = n;
    }
    let config = config.resolve()?;
    let name = PolicyMeta::load(dir)
        .map(|m| m.terrain)
        .unwrap_or_else(|_| dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default());
    let terrain = read_terrain(dir, name)?;
    let spec = RunSpec { terrain, config, out: dir.to_path_buf() };
    run_in_dir(&spec, state, observer, stop)
}

fn run_in_dir(
    spec: &RunSpec,
    state: Option<TrainState>,
    observer: &mut dyn TrainObserver,
    stop: &AtomicBool,
) -> Result<(Summary, TrainRun), Error> {
    let World { mut env, pool } = world_of(spec)?;
    let on = describe(spec, pool.as_ref());
    let hierarchy = hierarchy_of(&spec.config, &*env)?;
    let out = &spec.out;
    std::fs::create_dir_all(out).map_err(|e| io_error(out, e))?;
    // The mark first: a run killed at any moment after this is known as marsnav's.
    super::folder::mark(out, FolderKind::Run)?;
    output::write_text(&out.join("config.toml"), &spec.config.to_toml())?;
    write_terrain(out, &spec.terrain)?;
    let mut checkpointing = Checkpointing {
        dir: out.join(POLICY_DIR),
        best_dir: out.join(BEST_POLICY_DIR),
        spec,
        on: on.clone(),
        hierarchy,
        inner: observer,
    };
    let run = train_from(&mut *env, &spec.config, state, &mut checkpointing, stop)?;
    let mut summary = Summary::of(&run, &on);
    if let Some(set) = &pool {
        summary.fields_met = fields_met(set, &spec.config, run.episodes - run.practice_episodes);
    }
    output::write_json(&out.join("summary.json"), &summary)?;
    output::write_text(&out.join("curve.csv"), &output::curve_csv(&run.windows))?;
    output::write_text(&out.join("eval.csv"), &output::eval_csv(&run.evals))?;
    let title = format!("{} on {} (seed {})", run.config.algo, on.terrain_label(), run.config.seed);
    output::plot_curve(&out.join("curve.png"), &title, &run.windows, &run.evals)?;
    Ok((summary, run))
}
