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
//!
//! [`ContinuousEnv`] is the continuous-control world beside them: speed and turn-rate commands, the
//! rover's position as the achieved goal.

mod continuous;
mod contract;
mod goals;
mod grid;
mod kind;
mod physics;
mod pool;
mod task;

pub use continuous::{ContinuousConfig, ContinuousEnv, ContinuousStep, continuous_reward, reached};
pub use contract::{
    Action, Collision, Env, GoalReward, Outcome, PhysicsInfo, ResetOptions, Step, StepInfo, sparse_reward,
};
pub use goals::{EvalSet, MAX_EPISODES, SPEC_SEPARATOR, draw_goals};
pub use grid::GridEnv;
pub use kind::EnvKind;
pub use physics::PhysicsEnv;
pub use pool::PoolEnv;
pub use task::{ObsEncoding, Observation, Task};
