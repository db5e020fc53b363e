//! Greedy evaluation (ε = 0): one episode per goal cell, with success, collision and timeout rates,
//! mean steps and SPL.
//!
//! SPL (success weighted by path length) = mean over episodes of S_i · ℓ_i / max(p_i, ℓ_i), with S_i
//! success (0/1), ℓ_i the shortest path from the start to the goal (4-connected BFS on the grid) and p_i
//! the moves taken.

use serde::{Deserialize, Serialize};

use super::config::PoolConfig;
use super::subgoals::{SubgoalCounts, SubgoalTally};
use crate::agent::Policy;
use crate::error::Error;
use crate::world::Cell;
use crate::world::env::{Action, Env, EvalSet, Observation, Outcome, ResetOptions, Step};
use crate::world::sensing::{Belief, SensingConfig};

/// One evaluation episode.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct EpisodeResult {
    /// The goal.
    pub goal: Cell,
    /// How it ended.
    pub outcome: Outcome,
    /// Moves taken.
    pub steps: u32,
    /// Moves along a shortest path from the start to the goal.
    pub shortest: u32,
    /// Moves of the straight way: the Manhattan distance from the start to the goal, the shortest path
    /// were there no obstacle (0 in results written before it was recorded).
    #[serde(default)]
    pub straight: u32,
    /// What level 1's subgoals did (none for a flat policy or a planner).
    #[serde(default, skip_serializing_if = "SubgoalCounts::is_empty")]
    pub subgoals: SubgoalCounts,
}

impl EpisodeResult {
    /// How many moves longer than the straight way its shortest path is: the way round
    /// ([`crate::train::DETOUR_BANDS`]).
    pub fn detour(&self) -> u32 {
        self.shortest.saturating_sub(self.straight)
    }

    /// This episode's term of SPL.
    pub fn spl(&self) -> f64 {
        if self.outcome == Outcome::Success {
            self.shortest as f64 / self.steps.max(self.shortest).max(1) as f64
        } else {
            0.0
        }
    }
}

/// The figures of an evaluation, rates as fractions 0–1.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct EvalStats {
    /// Episodes that reached the goal.
    pub success_rate: f64,
    /// Episodes that ended in a collision.
    pub collision_rate: f64,
    /// Episodes that ran out of steps.
    pub timeout_rate: f64,
    /// Mean moves per episode, over all episodes.
    pub mean_steps: f64,
    /// Success weighted by path length.
    pub spl: f64,
    /// Goals evaluated (one episode each).
    pub goals: usize,
}

impl EvalStats {
    /// The figures of `episodes`.
    pub fn of(episodes: &[EpisodeResult]) -> Self {
        let n = episodes.len().max(1) as f64;
        let rate = |o| episodes.iter().filter(|e| e.outcome == o).count() as f64 / n;
        Self {
            success_rate: rate(Outcome::Success),
            collision_rate: rate(Outcome::Collision),
            timeout_rate: rate(Outcome::Timeout),
            mean_steps: episodes.iter().map(|e| e.steps as f64).sum::<f64>() / n,
            spl: episodes.iter().map(EpisodeResult::spl).sum::<f64>() / n,
            goals: episodes.len(),
        }
    }

    /// Whether this evaluation ranks above `other`: a higher success rate, or the same with a higher SPL
    /// (shorter paths). The rule by which a run keeps its best policy.
    pub fn beats(&self, other: &EvalStats) -> bool {
        (self.success_rate, self.spl) > (other.success_rate, other.spl)
    }
}

/// An evaluation: its figures and every episode.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EvalReport {
    /// The figures.
    pub stats: EvalStats,
    /// One entry per goal, in the order evaluated.
    pub episodes: Vec<EpisodeResult>,
}

/// What an episode did, move by move: recordings ([`crate::output::recording`]) are one.
pub trait EpisodeSink {
    /// An episode starts at `obs` (its goal included).
    fn begin(&mut self, obs: &Observation);
    /// A move: the action, what it did, and the subgoals under way when it was chosen as (level, cell),
    /// top level first.
    fn step(&mut self, action: Action, step: &Step, subgoals: &[(usize, Cell)]);
    /// The episode ended.
    fn end(&mut self, outcome: Outcome);
    /// What the rover has sensed after the reset or the move just reported, and a planner's plan from
    /// there (empty for a learned policy).
    fn sensed(&mut self, _sensed: &Sensed) {}
}

/// What an [`EpisodeSink`] is shown of the rover's sensing.
#[derive(Clone, Copy, Debug)]
pub struct Sensed<'a> {
    /// The belief map so far.
    pub belief: &'a Belief,
    /// The sensor's settings (range, window).
    pub sensing: &'a SensingConfig,
    /// The rover's cell.
    pub agent: Cell,
    /// A planner's plan from `agent` to the goal.
    pub plan: &'a [Cell],
}

/// Shows `sink` what `env` has sensed, with `plan`.
pub(crate) fn report_sensed(sink: &mut dyn EpisodeSink, env: &dyn Env, agent: Cell, plan: &[Cell]) {
    if let (Some(belief), Some(sensing)) = (env.belief(), env.sensing()) {
        sink.sensed(&Sensed { belief, sensing, agent, plan });
    }
}

/// The goals of an evaluation, field by field: a field's index among the env's
/// [fields](crate::world::env::Env::fields) and its goals (every reachable goal when `None`).
pub type EvalPlan = Vec<(usize, Option<Vec<Cell>>)>;

/// What a run's evaluations cover on `env`: every reachable goal of a world; for a pool, its first
/// [`eval_field_count`](PoolConfig::eval_field_count) fields with
/// [`eval_goal_count`](PoolConfig::eval_goal_count) goals each, drawn as [`EvalSet`] draws them.
pub fn eval_plan(env: &dyn Env, pool: &PoolConfig) -> Result<EvalPlan, Error> {
    if env.fields() == 1 {
        return Ok(vec![(env.field(), None)]);
    }
    let set = EvalSet { terrain: String::new(), fields: env.fields(), goals: pool.eval_goal_count(), seed: 0 };
    (0..pool.eval_field_count(env.fields())).map(|i| Ok((i, set.goals_of(i, &env.field_task(i).goals)?))).collect()
}

/// Runs `policy` greedily over `plan`, field by field, and pools the episodes; the field in use is the
/// same after as before.
pub fn evaluate_plan(
    env: &mut dyn Env,
    policy: &mut dyn Policy,
    plan: &EvalPlan,
    mut sink: Option<&mut dyn EpisodeSink>,
) -> Result<EvalReport, Error> {
    let current = env.field();
    let mut episodes = Vec::new();
    for (field, goals) in plan {
        env.select_field(*field);
        let ran = run_goals(env, policy, goals.as_deref(), &mut sink, &mut episodes);
        if ran.is_err() {
            env.select_field(current);
            ran?;
        }
    }
    env.select_field(current);
    Ok(EvalReport { stats: EvalStats::of(&episodes), episodes })
}

/// Runs `policy` greedily once towards each goal of `goals` (every reachable goal when `None`).
pub fn evaluate(env: &mut dyn Env, policy: &mut dyn Policy, goals: Option<&[Cell]>) -> Result<EvalReport, Error> {
    evaluate_with(env, policy, goals, None)
}

/// [`evaluate`], reporting every episode to `sink`.
pub fn evaluate_with(
    env: &mut dyn Env,
    policy: &mut dyn Policy,
    goals: Option<&[Cell]>,
    mut sink: Option<&mut dyn EpisodeSink>,
) -> Result<EvalReport, Error> {
    let mut episodes = Vec::new();
    run_goals(env, policy, goals, &mut sink, &mut episodes)?;
    Ok(EvalReport { stats: EvalStats::of(&episodes), episodes })
}

/// Runs `policy` greedily once towards each goal of `goals` (every reachable goal when `None`) into
/// `episodes`, reporting to `sink`.
fn run_goals(
    env: &mut dyn Env,
    policy: &mut dyn Policy,
    goals: Option<&[Cell]>,
    sink: &mut Option<&mut dyn EpisodeSink>,
    episodes: &mut Vec<EpisodeResult>,
) -> Result<(), Error> {
    let goals = goals.map_or_else(|| env.task().goals.clone(), <[Cell]>::to_vec);
    episodes.reserve(goals.len());
    let mut tally = SubgoalTally::new(env.sensing().map(|s| s.window));
    for goal in goals {
        let shortest = env.task().shortest_path(goal).unwrap_or(0);
        let straight = env.task().terrain.start.manhattan(goal);
        let mut obs = env.reset(ResetOptions::goal(goal))?;
        policy.reset();
        if let Some(s) = sink.as_deref_mut() {
            s.begin(&obs);
            report_sensed(s, &*env, obs.agent, &[]);
        }
        let (outcome, steps, at) = loop {
            let action = policy.act(&*env, &obs);
            tally.moved(obs.agent, policy.subgoal(1), policy.subgoal_ended(1));
            let step = env.step(action);
            if let Some(s) = sink.as_deref_mut() {
                s.step(action, &step, &policy.subgoals());
                report_sensed(s, &*env, step.obs.agent, &policy.plan());
            }
            obs = step.obs;
            if let Some(outcome) = step.outcome() {
                break (outcome, step.info.steps, step.obs.agent);
            }
        };
        if let Some(s) = sink.as_deref_mut() {
            s.end(outcome);
        }
        episodes.push(EpisodeResult { goal, outcome, steps, shortest, straight, subgoals: tally.finish(at) });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_evaluation_ranks_by_success_then_by_spl() {
        let e = |success_rate, spl| EvalStats { success_rate, spl, goals: 10, ..EvalStats::default() };
        assert!(e(0.9, 0.1).beats(&e(0.8, 0.8)), "success first");
        assert!(e(0.9, 0.8).beats(&e(0.9, 0.7)), "then SPL");
        assert!(!e(0.9, 0.8).beats(&e(0.9, 0.8)), "a tie does not beat");
    }

    #[test]
    fn spl_weights_success_by_path_length() {
        let e = |outcome, steps, shortest| EpisodeResult {
            goal: Cell::new(0, 0),
            outcome,
            steps,
            shortest,
            straight: shortest,
            subgoals: SubgoalCounts::default(),
        };
        let s = EvalStats::of(&[
            e(Outcome::Success, 4, 4),
            e(Outcome::Success, 8, 4),
            e(Outcome::Collision, 2, 4),
            e(Outcome::Timeout, 20, 4),
        ]);
        assert!((s.spl - (1.0 + 0.5) / 4.0).abs() < 1e-12);
        assert_eq!((s.success_rate, s.collision_rate, s.timeout_rate), (0.5, 0.25, 0.25));
        assert_eq!(s.mean_steps, 8.5);
    }
}
