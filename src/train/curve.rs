//! The training curve: figures per window of episodes, and the accumulator that makes them.

use serde::{Deserialize, Serialize};

use crate::world::env::Outcome;

/// The training curve's figures over one window of episodes.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct WindowStats {
    /// Episodes done at the end of the window.
    pub episode: u64,
    /// Episodes in the window (the window size, or fewer for a last partial window).
    pub episodes: u64,
    /// Fraction of the window's episodes that reached the goal.
    pub success_rate: f64,
    /// Fraction that collided.
    pub collision_rate: f64,
    /// Fraction that timed out.
    pub timeout_rate: f64,
    /// Mean moves per episode.
    pub mean_steps: f64,
    /// ε at the end of the window.
    pub epsilon: f64,
    /// Mean Huber loss of the window's gradient steps (NaN before learning starts).
    pub loss: f64,
    /// Environment steps done at the end of the window.
    pub env_steps: u64,
    /// Fraction of level 1's subgoals in the window's episodes that the moves reached (NaN for the flat
    /// algorithms): whether the low level delivers what the level above asks of it.
    pub subgoal_rate: f64,
}

/// Level 1's subgoals of one episode: how many it chose (counted as each ends), how many the moves reached.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(super) struct SubgoalCount {
    pub(super) chosen: u64,
    pub(super) reached: u64,
}

/// Accumulates one window of episodes.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub(super) struct WindowAcc {
    pub(super) episodes: u64,
    successes: u64,
    collisions: u64,
    timeouts: u64,
    steps: u64,
    pub(super) loss_sum: f64,
    pub(super) loss_n: u64,
    subgoals: u64,
    subgoals_reached: u64,
}

impl WindowAcc {
    pub(super) fn add(&mut self, outcome: Outcome, steps: u32, subgoals: SubgoalCount) {
        self.episodes += 1;
        self.steps += steps as u64;
        self.subgoals += subgoals.chosen;
        self.subgoals_reached += subgoals.reached;
        match outcome {
            Outcome::Success => self.successes += 1,
            Outcome::Collision => self.collisions += 1,
            Outcome::Timeout => self.timeouts += 1,
        }
    }

    pub(super) fn finish(&mut self, episode: u64, epsilon: f64, env_steps: u64) -> WindowStats {
        let n = self.episodes.max(1) as f64;
        let w = WindowStats {
            episode,
            episodes: self.episodes,
            success_rate: self.successes as f64 / n,
            collision_rate: self.collisions as f64 / n,
            timeout_rate: self.timeouts as f64 / n,
            mean_steps: self.steps as f64 / n,
            epsilon,
            loss: if self.loss_n > 0 { self.loss_sum / self.loss_n as f64 } else { f64::NAN },
            env_steps,
            subgoal_rate: if self.subgoals > 0 {
                self.subgoals_reached as f64 / self.subgoals as f64
            } else {
                f64::NAN
            },
        };
        *self = Self::default();
        w
    }
}
