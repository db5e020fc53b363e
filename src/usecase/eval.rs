//! Evaluating a saved policy: the policy folder, the world it runs in, and what `marsnav eval` reports.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::fields::field_set;
use super::held_out::{TrainingFields, trained_on_note};
use super::run::{make_env, read_terrain};
use crate::agent::planner::Planner;
use crate::agent::{Actor, Algo, Checkpoint, Policy, PolicyMeta, checkpoint_dir};
use crate::error::Error;
use crate::train::EnvKind;
use crate::train::{
    Agreement, AgreementSink, DetourStats, EpisodeResult, EpisodeSink, EvalReport, EvalStats, ReplacedMoves,
    SubgoalStats, TeacherMoves, by_detour, evaluate, evaluate_with,
};
use crate::world::env::{Env, EvalSet, ObsEncoding};
use crate::world::physics::PhysicsConfig;
use crate::world::sensing::SensingConfig;
use crate::world::terrain::Terrain;

/// What `marsnav eval` reports.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EvalSummary {
    /// The policy folder.
    pub policy: PathBuf,
    /// The algorithm that trained it.
    pub algo: Algo,
    /// The terrain evaluated on.
    pub terrain: String,
    /// The world evaluated in.
    pub env: EnvKind,
    /// The figures.
    pub eval: EvalStats,
    /// Whether the policy trained on the terrain ([`TrainingFields`]): the figures are then not held out.
    #[serde(default)]
    pub trained_on: bool,
}

/// The terrain a policy was trained on (the copy in its folder).
pub fn policy_terrain(policy: &Path) -> Result<Terrain, Error> {
    terrain_of(policy, PolicyMeta::load(policy)?.terrain)
}

/// The terrain copy in a policy folder, under its name at training time.
fn terrain_of(policy: &Path, name: String) -> Result<Terrain, Error> {
    let dir = checkpoint_dir(policy);
    if !dir.join("terrain.txt").exists() {
        return Err(Error::Checkpoint {
            path: dir.join("terrain.txt"),
            reason: "missing: the copy of the terrain the policy trained on; name a terrain with --terrain".into(),
        });
    }
    read_terrain(&dir, name)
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
    let terrain = env.task().terrain.name.clone();
    let summary = EvalSummary {
        policy: checkpoint_dir(policy),
        algo: ckpt.meta.algo,
        trained_on: TrainingFields::of(&ckpt.meta.terrain).contains(&terrain),
        terrain,
        env: env.kind(),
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

/// What level 1's subgoals did over `episodes`.
fn subgoal_stats(episodes: &[EpisodeResult]) -> Option<SubgoalStats> {
    SubgoalStats::of(episodes.iter().map(|e| (e.subgoals, e.steps)))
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
    /// Goals named one by one, run in order, in place of a draw: cells of a single field, each
    /// checked against its goal set ([`Task::check_goal`](crate::world::env::Task::check_goal)).
    pub named: Vec<crate::world::Cell>,
    /// Seed of the goal draws (field `i` draws with `seed + i`).
    pub seed: u64,
    /// Whether each field's report lists its episodes ([`FieldEval::episodes`]).
    pub per_episode: bool,
    /// Whether to count how often the moves start a shortest way over the rover's belief to their goal
    /// ([`FieldEval::agreement`]; a diagnostic beside the agent, which acts as always). Every world of
    /// an evaluation keeps the rover's belief, whether the agent reads it or not.
    pub agreement: bool,
    /// The radius at which the agreement judges which moves the window settles
    /// ([`Agreement::unsettled`]; `None`: the policy's window).
    pub settled_within: Option<u16>,
    /// Whether to replace each move of a policy that leaves the belief's shortest way to its goal by one
    /// that keeps to it ([`TeacherMoves`]): a diagnostic of what the levels above the moves are worth,
    /// which searches at act time, so its figures are not the policy's. Not for a planner.
    pub teacher_moves: bool,
}

/// One field's figures.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FieldEval {
    /// The field's name.
    pub terrain: String,
    /// Its figures.
    #[serde(flatten)]
    pub stats: EvalStats,
    /// What a hierarchy's level-1 subgoals did (none for a flat policy or a planner).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub subgoals: Option<SubgoalStats>,
    /// Its episodes in the order run (goal, outcome, moves, shortest path), when asked for
    /// ([`FieldSetSpec::per_episode`]).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub episodes: Vec<EpisodeResult>,
    /// How often its moves started a shortest way over the belief to their goal, when asked for
    /// ([`FieldSetSpec::agreement`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub agreement: Option<Agreement>,
    /// The moves the belief planner's replaced, with [`FieldSetSpec::teacher_moves`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub teacher_moves: Option<ReplacedMoves>,
}

/// What `marsnav eval` reports over a field set.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FieldSetSummary {
    /// The policy folder, or the planner's name.
    pub policy: String,
    /// The algorithm that trained the policy, or the planner.
    pub algo: Actor,
    /// The world evaluated in.
    pub env: EnvKind,
    /// The fields and goals run, when they were the policy's own evaluation set (no terrain given).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub eval_set: Option<EvalSet>,
    /// The figures over every episode of every field.
    pub pooled: EvalStats,
    /// What a hierarchy's level-1 subgoals did over every episode (none for a flat policy or a planner).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub subgoals: Option<SubgoalStats>,
    /// The figures over every episode per band of the way round
    /// ([`DETOUR_BANDS`](crate::train::DETOUR_BANDS)), the bands without goals left out.
    #[serde(default)]
    pub by_detour: Vec<DetourStats>,
    /// The moves' agreement with the belief planner over every field, when asked for
    /// ([`FieldSetSpec::agreement`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub agreement: Option<Agreement>,
    /// The moves the belief planner's replaced over every field, with [`FieldSetSpec::teacher_moves`]:
    /// the figures are then the diagnostic's, not the policy's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub teacher_moves: Option<ReplacedMoves>,
    /// Each field's figures, in order.
    pub fields: Vec<FieldEval>,
    /// The fields evaluated that the policy trained on ([`TrainingFields`]), in order: its figures
    /// over them are not held out. Empty for a planner.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub trained_on: Vec<String>,
}

impl FieldSetSummary {
    /// One line when some of the fields are ones the policy trained on ([`trained_on_note`]).
    pub fn trained_on_note(&self) -> Option<String> {
        trained_on_note(&self.trained_on, self.fields.len())
    }
}

/// Evaluates `agent` greedily on every field of `spec`, field by field (the same goals for any agent
/// given the same seed), and pools the episodes. A policy given no fields runs on its training's
/// evaluation set ([`PolicyMeta::eval_set`]: a pool's fields and goals, which its summary's figures
/// came from), or else on the terrain it was trained on. The summary lists the fields the policy
/// trained on ([`FieldSetSummary::trained_on`]).
pub fn eval_fields(agent: &Agent, spec: &FieldSetSpec) -> Result<(FieldSetSummary, Vec<EvalReport>), Error> {
    if spec.goals == Some(0) {
        return Err(Error::Config("--goals must be at least 1".into()));
    }
    if !spec.named.is_empty() && spec.goals.is_some() {
        return Err(Error::Config("name goals or a number of goals to draw, not both".into()));
    }
    let loaded = match agent {
        Agent::Policy(dir) => Loaded::Policy(dir, Box::new(Checkpoint::load(dir)?)),
        Agent::Planner(p, sensing) => Loaded::Planner(*p, *sensing),
    };
    if spec.settled_within.is_some() && !spec.agreement {
        return Err(Error::Config("--settled-within judges the agreement: give --agreement with it".into()));
    }
    if spec.teacher_moves && matches!(loaded, Loaded::Planner(..)) {
        return Err(Error::Config(
            "the belief planner's moves replace a policy's: name a policy, not a planner".into(),
        ));
    }
    let (name, algo) = match &loaded {
        Loaded::Policy(dir, c) => (checkpoint_dir(dir).display().to_string(), Actor::Learned(c.meta.algo)),
        Loaded::Planner(p, _) => (p.name().to_string(), Actor::Planner(*p)),
    };
    let own_set = match (&loaded, spec.fields.is_empty()) {
        (Loaded::Policy(_, c), true) => c.meta.eval_set.clone().filter(|e| e.fields > 1 || e.goals.is_some()),
        _ => None,
    };
    let fields = match (&loaded, &own_set, spec.fields.is_empty()) {
        (_, _, false) => spec.fields.clone(),
        (_, Some(set), true) => field_set(&set.specs(), &spec.physics.raster)?.fields,
        (Loaded::Policy(dir, c), None, true) => vec![terrain_of(dir, c.meta.terrain.clone())?],
        (Loaded::Planner(..), _, true) => return Err(Error::Config("a planner needs a terrain to run on".into())),
    };
    // The draw of goals: the one asked for, else the policy's own set's.
    let draw = match (&own_set, spec.goals) {
        (Some(set), None) => set.clone(),
        _ => EvalSet { terrain: String::new(), fields: fields.len(), goals: spec.goals, seed: spec.seed },
    };
    if !spec.named.is_empty() && fields.len() != 1 {
        return Err(Error::Config(format!(
            "named goals are cells of one field, and this set has {}: give --terrain a single field",
            fields.len()
        )));
    }
    let (mut reports, mut rows, mut all) = (Vec::new(), Vec::new(), Vec::<EpisodeResult>::new());
    let mut kind = spec.env;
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
        kind = env.kind();
        let goals = if spec.named.is_empty() {
            draw.goals_of(i, &env.task().goals)?
        } else {
            Some(spec.named.iter().map(|&g| env.task().check_goal(g)).collect::<Result<_, _>>()?)
        };
        let mut sink =
            spec.agreement.then(|| spec.settled_within.map_or_else(AgreementSink::new, AgreementSink::settled_within));
        let sensed = sink.as_mut().map(|s| s as &mut dyn EpisodeSink);
        let (report, teacher_moves) = if spec.teacher_moves {
            let mut replacing = TeacherMoves::new(policy.as_mut());
            let report = evaluate_with(&mut *env, &mut replacing, goals.as_deref(), sensed)?;
            (report, Some(replacing.counts()))
        } else {
            (evaluate_with(&mut *env, policy.as_mut(), goals.as_deref(), sensed)?, None)
        };
        let agreement = sink.map(|s| s.agreement());
        let episodes = if spec.per_episode { report.episodes.clone() } else { Vec::new() };
        let subgoals = subgoal_stats(&report.episodes);
        let terrain = env.task().terrain.name.clone();
        rows.push(FieldEval { terrain, stats: report.stats, subgoals, episodes, agreement, teacher_moves });
        all.extend_from_slice(&report.episodes);
        reports.push(report);
    }
    let (pooled, subgoals, by_detour) = (EvalStats::of(&all), subgoal_stats(&all), by_detour(&all));
    let pooled_agreement = spec.agreement.then(|| {
        let mut total = Agreement::default();
        rows.iter().filter_map(|r| r.agreement.as_ref()).for_each(|a| total.add(a));
        total
    });
    let pooled_teacher_moves = spec.teacher_moves.then(|| {
        let mut total = ReplacedMoves::default();
        rows.iter().filter_map(|r| r.teacher_moves.as_ref()).for_each(|m| total.add(m));
        total
    });
    let trained_on = match &loaded {
        Loaded::Policy(_, c) => TrainingFields::of(&c.meta.terrain).among(rows.iter().map(|r| r.terrain.as_str())),
        Loaded::Planner(..) => Vec::new(),
    };
    let summary = FieldSetSummary {
        policy: name,
        algo,
        env: kind,
        eval_set: own_set,
        pooled,
        subgoals,
        by_detour,
        agreement: pooled_agreement,
        teacher_moves: pooled_teacher_moves,
        fields: rows,
        trained_on,
    };
    Ok((summary, reports))
}
