//! Exploration of the high levels during training: ε-greedy subgoals, the exploratory ones drawn
//! uniformly or weighted towards cells the moves rarely reached (`hier.explore_novelty`).

use rand::RngExt;
use rand_chacha::ChaCha8Rng;

use crate::agent::Dqn;
use crate::agent::hierarchy::{Chooser, SubgoalSpace};
use crate::world::CellFrame;
use crate::world::env::{Env, Observation};

/// ε-greedy subgoals of the high levels during training.
pub(super) struct Explore<'a> {
    pub(super) agents: &'a mut [Dqn],
    pub(super) env: &'a dyn Env,
    pub(super) x: &'a mut [f32],
    pub(super) epsilon: f64,
    pub(super) rng: &'a mut ChaCha8Rng,
    /// [`HierConfig::explore_novelty`](crate::agent::hierarchy::HierConfig::explore_novelty).
    pub(super) novelty: f64,
    pub(super) visits: &'a [u32],
    /// The numbering of `visits`: every field of a pool's by position.
    pub(super) frame: &'a CellFrame,
    /// Each high level's action space, level 1 first.
    pub(super) spaces: &'a [SubgoalSpace],
    pub(super) weight: &'a mut Vec<f64>,
}

impl Chooser for Explore<'_> {
    fn choose(&mut self, level: usize, obs: &Observation, valid: &[bool], fresh: &[bool]) -> usize {
        self.env.encode(obs, self.x);
        if self.novelty == 0.0 {
            // Uniform: the random stream of the releases before novelty weights.
            return self.agents[level].act_masked(self.x, self.epsilon, valid, fresh, self.rng);
        }
        // The coin first, as in `act_weighted`: the weights are built only for an exploratory choice.
        if !self.rng.random_bool(self.epsilon.clamp(0.0, 1.0)) {
            return self.agents[level].greedy_masked(self.x, valid);
        }
        let pool = if fresh.contains(&true) { fresh } else { valid };
        self.spaces[level - 1].novelty_weights(self.frame, obs.agent, pool, self.visits, self.novelty, self.weight);
        self.agents[level].explore_weighted(self.x, valid, self.weight, self.rng)
    }

    fn low_value(&mut self, obs: &Observation) -> f32 {
        self.env.encode(obs, self.x);
        let q = self.agents[0].q_values(self.x);
        q.iter().copied().fold(f32::NEG_INFINITY, f32::max)
    }
}
