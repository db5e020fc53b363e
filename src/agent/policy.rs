//! Greedy policies: what evaluation runs and what a checkpoint holds.

use super::nn::{Mlp, SingleBuffer, argmax};
use super::symmetric::{ActionFrame, SymmetricValues};
use crate::world::env::{Action, Env, Observation};

/// Something that picks an action for an observation in an environment.
pub trait Policy {
    /// The action for `obs` in `env` (whose encoding turns `obs` into the policy's input).
    fn act(&mut self, env: &dyn Env, obs: &Observation) -> Action;
    /// Forgets the episode so far (a hierarchy's subgoals under way); called at every episode start.
    fn reset(&mut self) {}
    /// The subgoals under way after the last action, as (level that chose it, cell), top level first;
    /// empty for a flat policy.
    fn subgoals(&self) -> Vec<(usize, crate::world::Cell)> {
        Vec::new()
    }
    /// A planner's current plan from the agent's cell to the goal, after the last action; empty for a
    /// learned policy.
    fn plan(&self) -> Vec<crate::world::Cell> {
        Vec::new()
    }
}

/// The greedy policy of a Q-network: argmax over its outputs.
#[derive(Clone, Debug)]
pub struct QPolicy {
    net: Mlp,
    buf: SingleBuffer,
    input: Vec<f32>,
    symmetric: Option<SymmetricValues>,
}

impl QPolicy {
    /// The greedy policy of `net`.
    pub fn new(net: Mlp) -> Self {
        let buf = net.single_buffer();
        let input = vec![0.0; net.n_inputs()];
        Self { net, buf, input, symmetric: None }
    }

    /// The same policy acting on its values averaged over the grid's eight symmetries, for local
    /// inputs of window radius `window` ([`crate::agent::symmetric`]).
    pub fn symmetric(mut self, window: u16) -> Self {
        self.symmetric = Some(SymmetricValues::new(window, ActionFrame::Moves));
        self
    }

    /// The network.
    pub fn network(&self) -> &Mlp {
        &self.net
    }

    /// The values it acts on for `obs`: the network's Q-values, averaged over the symmetries when it
    /// acts symmetrically.
    pub fn q_values(&mut self, env: &dyn Env, obs: &Observation) -> &[f32] {
        env.encode(obs, &mut self.input);
        match &mut self.symmetric {
            Some(s) => s.q_values(&self.net, &mut self.buf, &self.input),
            None => self.net.forward_one(&self.input, &mut self.buf),
        }
    }
}

impl Policy for QPolicy {
    fn act(&mut self, env: &dyn Env, obs: &Observation) -> Action {
        argmax(self.q_values(env, obs))
    }
}
