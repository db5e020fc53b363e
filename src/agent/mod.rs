//! The learning agent: a goal-conditioned DQN (online and target Q-networks, Adam, ε-greedy acting) and
//! the greedy [`Policy`] it leaves behind.
//!
//! One update, for a batch of transitions (s, g, a, r, s′, terminated):
//! `y = r + γ · (1 − terminated) · Q_target(s′, g, a*)`, with `a* = argmax_a Q_online(s′, g, a)` under
//! double DQN and `argmax_a Q_target(s′, g, a)` otherwise; the loss is the Huber loss of
//! `Q_online(s, g, a) − y`, its gradient clipped to a maximum L2 norm before Adam's step. A truncated
//! episode (time limit) is not terminal: its last transition bootstraps.
//!
//! The learners' parts, from the bottom up: the Q-network ([`nn`]), experience replay with hindsight
//! relabelling of the moves ([`replay`]), the DQN learner ([`Dqn`], [`DqnConfig`]), distance shaping
//! ([`ShapeConfig`]), the levels above it ([`hierarchy`]), a policy's folder on disk ([`Checkpoint`]), and
//! the classical [`planner`]s that act through the same [`Policy`] trait.

mod algo;
mod checkpoint;
mod config;
mod dqn;
pub mod hierarchy;
mod local;
mod margin;
pub mod nn;
pub mod planner;
mod policy;
pub mod replay;
mod shaping;
pub mod symmetric;
mod wall_follow;

pub use algo::{Actor, Algo, HighLearningKind, Recipe};
pub use checkpoint::{BEST_POLICY_DIR, CHECKPOINT_FORMAT, Checkpoint, POLICY_DIR, PolicyMeta, checkpoint_dir};
pub use config::{DqnConfig, TeacherMap};
pub use dqn::{Batch, Dqn, DqnState};
pub use local::LocalConfig;
pub use policy::{Acting, Policy, QPolicy, RepeatMask, SubgoalEnd, open_moves};
pub use shaping::ShapeConfig;
pub use wall_follow::WallFollow;
