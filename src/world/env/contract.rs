//! The episode contract: observations, steps and their outcomes, the goal-conditioned reward, and the
//! [`Env`] trait every world implements.

use serde::{Deserialize, Serialize};

use super::kind::EnvKind;
use super::task::{Observation, Task};
use crate::error::Error;
use crate::names::named;
use crate::world::Cell;
use crate::world::sensing::{Belief, SensingConfig};

/// An action index: 0 up, 1 down, 2 left, 3 right (see [`crate::world::Move`]).
pub type Action = usize;

/// Why a move failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Collision {
    /// The move entered an obstacle cell.
    Obstacle(Cell),
    /// The move left the map.
    Border,
}

/// What happened in one step, besides the observation and reward.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct StepInfo {
    /// Set when the move ended in a collision; the episode then ends (in the grid world the agent stays
    /// in its cell).
    pub collision: Option<Collision>,
    /// Steps taken in the episode so far, this one included.
    pub steps: u32,
    /// The physics world's details of the move; `None` in the grid world.
    pub physics: Option<PhysicsInfo>,
}

/// What the physics world adds to a step's info.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PhysicsInfo {
    /// The rover's continuous pose at the end of the move.
    pub pose: crate::world::physics::Pose2d,
    /// Simulated time since the episode began, s.
    pub sim_time: f32,
    /// The highest slip level met during the move.
    pub slip: f32,
    /// Whether the rover reached the target cell centre (rather than stopping on a contact or the move's
    /// time limit).
    pub arrived: bool,
    /// The contact that ended the move, if one did.
    pub contact: Option<crate::world::physics::Contact>,
}

/// One transition as returned by [`Env::step`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Step {
    /// The observation after the move.
    pub obs: Observation,
    /// +1 on reaching the goal, −1 on a collision, 0 otherwise.
    pub reward: f32,
    /// A terminal state: goal reached or collision.
    pub terminated: bool,
    /// The step limit ran out in a non-terminal state.
    pub truncated: bool,
    /// Collision details and the step count.
    pub info: StepInfo,
}

named! {
    /// How an episode ended.
    pub enum Outcome ("outcome") {
        /// Reached the goal.
        Success = "success",
        /// Hit an obstacle or left the map.
        Collision = "collision",
        /// Ran out of steps.
        Timeout = "timeout",
    }
}

impl Step {
    /// How the episode ended, if this step ended it.
    pub fn outcome(&self) -> Option<Outcome> {
        if self.terminated {
            Some(if self.info.collision.is_some() { Outcome::Collision } else { Outcome::Success })
        } else if self.truncated {
            Some(Outcome::Timeout)
        } else {
            None
        }
    }

    /// Whether the episode is over.
    pub fn done(&self) -> bool {
        self.terminated || self.truncated
    }
}

/// Options of [`Env::reset`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ResetOptions {
    /// Reseeds the environment's random stream before drawing the goal.
    pub seed: Option<u64>,
    /// A fixed goal instead of a random one; must belong to the goal set.
    pub goal: Option<Cell>,
    /// A start other than the task's (exploring starts, for training): a free cell reachable from the
    /// task's start, other than the goal.
    pub start: Option<Cell>,
}

impl ResetOptions {
    /// Reset with a fixed goal.
    pub fn goal(goal: Cell) -> Self {
        Self { goal: Some(goal), ..Self::default() }
    }
}

/// The goal-conditioned reward of a world, as a function of (achieved goal, desired goal, info). The
/// defaults are the rule every world of marsnav shares ([`sparse_reward`]; a collision or the goal ends
/// the episode).
pub trait GoalReward {
    /// The reward of a step that achieved `achieved` when `desired` was the goal.
    fn compute_reward(&self, achieved: Cell, desired: Cell, info: &StepInfo) -> f32 {
        sparse_reward(achieved, desired, info)
    }
    /// Whether that step ends the episode in a terminal state.
    fn compute_terminated(&self, achieved: Cell, desired: Cell, info: &StepInfo) -> bool {
        info.collision.is_some() || achieved == desired
    }
}

/// The reward every world of marsnav shares: +1 on the goal, −1 on a collision (which ends the episode
/// whatever the goal), 0 otherwise.
pub fn sparse_reward(achieved: Cell, desired: Cell, info: &StepInfo) -> f32 {
    if info.collision.is_some() {
        -1.0
    } else if achieved == desired {
        1.0
    } else {
        0.0
    }
}

/// A navigation environment. Object safe, so that a learner can run in any world.
pub trait Env: GoalReward {
    /// Which world this is.
    fn kind(&self) -> EnvKind;
    /// The task: terrain, goal set and shortest paths from the start.
    fn task(&self) -> &Task;
    /// Number of discrete actions.
    fn n_actions(&self) -> usize {
        4
    }
    /// Length of the network input [`Env::encode`] writes.
    fn obs_dim(&self) -> usize;
    /// Writes the network input for `obs` into `out` (`obs_dim` values).
    fn encode(&self, obs: &Observation, out: &mut [f32]);
    /// What the rover has sensed in the episode so far; `None` for a world without a sensor.
    fn belief(&self) -> Option<&Belief> {
        None
    }
    /// The sensor's settings; `None` for a world without a sensor.
    fn sensing(&self) -> Option<&SensingConfig> {
        None
    }
    /// The rover's continuous pose, in a world that has one (the physics world); `None` on the grid.
    fn pose(&self) -> Option<crate::world::physics::Pose2d> {
        None
    }
    /// Fields behind this env: one for a world, a [pool](super::PoolEnv)'s count for a pool.
    fn fields(&self) -> usize {
        1
    }
    /// The field in use (its index among [`Env::fields`]).
    fn field(&self) -> usize {
        0
    }
    /// The task of field `i` (`i` < [`Env::fields`]).
    fn field_task(&self, i: usize) -> &Task {
        debug_assert_eq!(i, 0, "a world has one field");
        self.task()
    }
    /// The task of the largest field (by cells; the first of equals): what sizes a learner's per-map
    /// parts for a pool of several sizes.
    fn largest_task(&self) -> &Task {
        let area = |i: usize| self.field_task(i).terrain.grid.len();
        let best = (0..self.fields()).fold(0, |b, i| if area(i) > area(b) { i } else { b });
        self.field_task(best)
    }
    /// Makes field `i` the one in use (an evaluation over a pool's fields); a world has field 0 only.
    fn select_field(&mut self, i: usize) {
        debug_assert_eq!(i, 0, "a world has one field");
    }
    /// Starts an episode.
    fn reset(&mut self, options: ResetOptions) -> Result<Observation, Error>;
    /// Takes one move. Call [`Env::reset`] after a step that ended the episode.
    fn step(&mut self, action: Action) -> Step;
    /// The state of the env's random streams, so that a training run can stop between episodes and
    /// continue exactly.
    fn random_state(&self) -> Vec<u8>;
    /// Restores what [`Env::random_state`] returned.
    fn set_random_state(&mut self, state: &[u8]) -> Result<(), Error>;
}
