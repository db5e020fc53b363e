//! The environment contract every world keeps (grid now, physics later), in the goal-conditioned form
//! hindsight relabelling needs.
//!
//! - [`Env::reset`] starts an episode at the terrain's start with a goal (drawn from the reachable goal
//!   set, or fixed by [`ResetOptions::goal`]).
//! - [`Env::step`] returns a [`Step`]: `terminated` is a terminal *state* (goal reached or collision),
//!   `truncated` the time limit (length + width of the map). A learner bootstraps on truncation and not on
//!   termination.
//! - [`GoalReward`] is the reward as a function of (achieved goal, desired goal, info): relabelling calls
//!   it instead of copying the world's rules.
//!
//! The achieved goal is the agent's cell: a goal is reached when the agent stands on it.

mod grid;
mod physics;
mod pool;

pub use grid::GridEnv;
pub use physics::PhysicsEnv;
pub use pool::PoolEnv;

use serde::{Deserialize, Serialize};

use crate::error::Error;
use crate::grid::{Cell, DistanceField};
use crate::terrain::Terrain;

/// An action index: 0 up, 1 down, 2 left, 3 right (see [`crate::grid::Move`]).
pub type Action = usize;

/// What the agent observes: its own cell (the achieved goal) and the goal cell.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Observation {
    /// The agent's cell; also the achieved goal.
    pub agent: Cell,
    /// The desired goal.
    pub goal: Cell,
}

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
    pub pose: crate::physics::Pose2d,
    /// Simulated time since the episode began, s.
    pub sim_time: f32,
    /// The highest slip level met during the move.
    pub slip: f32,
    /// Whether the rover reached the target cell centre (rather than stopping on a contact or the move's
    /// time limit).
    pub arrived: bool,
    /// The contact that ended the move, if one did.
    pub contact: Option<crate::physics::Contact>,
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

/// How an episode ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Outcome {
    /// Reached the goal.
    Success,
    /// Hit an obstacle or left the map.
    Collision,
    /// Ran out of steps.
    Timeout,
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
    /// The world's name in reports: `"grid"` or `"physics"`.
    fn kind(&self) -> &'static str;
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

/// How an observation (agent cell, goal cell) becomes the network's input. Both carry exactly the two
/// cells; they differ in how easily a network learns from them.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ObsEncoding {
    /// The paper's: agent x, y and goal x, y, each scaled to [−1, 1] (4 inputs).
    Coords,
    /// Agent column, agent row, goal column and goal row, each one-hot (2·(width + height) inputs):
    /// the network no longer has to carve cell boundaries out of a continuous coordinate, and learns the
    /// obstacles' effect on values several times faster (see the README's figures).
    #[default]
    OneHot,
}

impl ObsEncoding {
    /// The name used in configuration files.
    pub fn name(self) -> &'static str {
        match self {
            ObsEncoding::Coords => "coords",
            ObsEncoding::OneHot => "one-hot",
        }
    }
}

/// The navigation task on a terrain: the start, the reachable goal set, the step limit and the
/// shortest-path lengths from the start (for SPL).
#[derive(Clone, Debug)]
pub struct Task {
    /// The terrain.
    pub terrain: Terrain,
    /// Free cells reachable from the start, the start excluded: the goal set.
    pub goals: Vec<Cell>,
    /// Free cells that cannot be reached from the start; left out of the goal set.
    pub unreachable: Vec<Cell>,
    /// Steps per episode: length + width of the map.
    pub step_limit: u32,
    from_start: DistanceField,
}

impl Task {
    /// The task on `terrain`; fails when no free cell besides the start can be reached.
    pub fn new(terrain: Terrain) -> Result<Self, Error> {
        let from_start = terrain.grid.distances_from(terrain.start);
        let goals: Vec<Cell> = from_start.reachable().filter(|&c| c != terrain.start).collect();
        let g = &terrain.grid;
        let unreachable =
            (0..g.len()).map(|i| g.cell(i)).filter(|&c| !g.is_blocked(c) && from_start.get(c).is_none()).collect();
        if goals.is_empty() {
            return Err(Error::Terrain {
                name: terrain.name.clone(),
                reason: "no free cell can be reached from the start: the goal set is empty".into(),
            });
        }
        let step_limit = terrain.step_limit();
        Ok(Self { terrain, goals, unreachable, step_limit, from_start })
    }

    /// The goal of an episode: `fixed` when given (it must be in the goal set), else one drawn uniformly
    /// from the goal set with `rng`.
    pub fn choose_goal(&self, fixed: Option<Cell>, rng: &mut impl rand::Rng) -> Result<Cell, Error> {
        use rand::RngExt;
        match fixed {
            Some(g) if self.shortest_path(g).is_some() && g != self.terrain.start => Ok(g),
            Some(g) => Err(Error::Terrain {
                name: self.terrain.name.clone(),
                reason: format!("goal {g} is not a free cell reachable from the start"),
            }),
            None => Ok(self.goals[rng.random_range(0..self.goals.len())]),
        }
    }

    /// Where an episode towards `goal` starts: the task's start, or `fixed` when it is a free cell
    /// reachable from there other than `goal`.
    pub fn choose_start(&self, fixed: Option<Cell>, goal: Cell) -> Result<Cell, Error> {
        match fixed {
            None => Ok(self.terrain.start),
            // The start is its own shortest path, of length 0.
            Some(s) if s != goal && self.shortest_path(s).is_some() => Ok(s),
            Some(s) => Err(Error::Terrain {
                name: self.terrain.name.clone(),
                reason: format!(
                    "start {s} is not a free cell reachable from the task's start, other than the goal {goal}"
                ),
            }),
        }
    }

    /// Moves along a shortest path from the start to `goal`; `None` when unreachable.
    pub fn shortest_path(&self, goal: Cell) -> Option<u32> {
        self.from_start.get(goal)
    }

    /// Length of the network input of `encoding` on this task's map.
    pub fn obs_dim(&self, encoding: ObsEncoding) -> usize {
        let g = &self.terrain.grid;
        match encoding {
            ObsEncoding::Coords => 4,
            ObsEncoding::OneHot => 2 * (g.width() as usize + g.height() as usize),
        }
    }

    /// Writes the network input of `obs` under `encoding` into `out` (`obs_dim(encoding)` values).
    pub fn encode(&self, encoding: ObsEncoding, obs: &Observation, out: &mut [f32]) {
        match encoding {
            ObsEncoding::Coords => self.encode_coords(obs, out),
            ObsEncoding::OneHot => {
                let w = self.terrain.grid.width() as usize;
                let h = self.terrain.grid.height() as usize;
                out.fill(0.0);
                out[obs.agent.x as usize] = 1.0;
                out[w + obs.agent.y as usize] = 1.0;
                out[w + h + obs.goal.x as usize] = 1.0;
                out[2 * w + h + obs.goal.y as usize] = 1.0;
            }
        }
    }

    /// The paper's observation vector: agent and goal cell, each coordinate scaled to [−1, 1].
    fn encode_coords(&self, obs: &Observation, out: &mut [f32]) {
        let sx = 2.0 / (self.terrain.grid.width().max(2) - 1) as f32;
        let sy = 2.0 / (self.terrain.grid.height().max(2) - 1) as f32;
        out[0] = obs.agent.x as f32 * sx - 1.0;
        out[1] = obs.agent.y as f32 * sy - 1.0;
        out[2] = obs.goal.x as f32 * sx - 1.0;
        out[3] = obs.goal.y as f32 * sy - 1.0;
    }
}
