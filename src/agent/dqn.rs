//! The goal-conditioned DQN learner: online and target networks, Adam, ε-greedy acting, the update.

use rand::RngExt;
use serde::{Deserialize, Serialize};

use super::config::DqnConfig;
use super::margin::margin_loss;
use crate::agent::nn::{Adam, Grads, Mlp, SingleBuffer, Workspace, argmax, argmax_masked, clip_grad_norm, huber};
use crate::agent::replay::Sample;
use crate::error::Error;
use crate::world::env::Env;

/// A batch of transitions as network inputs, built by the training loop. Buffers are reused.
#[derive(Clone, Debug, Default)]
pub struct Batch {
    /// `[len × obs_dim]` inputs before the move.
    pub obs: Vec<f32>,
    /// `[len × obs_dim]` inputs after the move.
    pub next_obs: Vec<f32>,
    /// Actions taken.
    pub actions: Vec<usize>,
    /// Rewards.
    pub rewards: Vec<f32>,
    /// Whether the transition is terminal (no bootstrap).
    pub terminated: Vec<bool>,
    /// `[len × n_actions]` actions that may be taken after the move (the bootstrap's max runs over
    /// them); empty when every action may.
    pub next_valid: Vec<bool>,
    /// Discount of each transition's bootstrap; empty: γ for every one.
    pub discounts: Vec<f32>,
    /// Per transition, the actions the belief planner labelled (bit `a` for action `a`; 0: none), read
    /// by the margin loss when `teacher` is above 0; empty: no labels.
    pub experts: Vec<u8>,
}

impl Batch {
    /// Empties the batch, keeping its memory.
    pub fn clear(&mut self) {
        self.obs.clear();
        self.next_obs.clear();
        self.actions.clear();
        self.rewards.clear();
        self.terminated.clear();
        self.next_valid.clear();
        self.discounts.clear();
        self.experts.clear();
    }

    /// Appends `sample`, encoded by `env`, with reward `reward`.
    pub fn push(&mut self, env: &dyn Env, sample: &Sample, reward: f32) {
        let (start, dim) = (self.obs.len(), env.obs_dim());
        self.obs.resize(start + dim, 0.0);
        env.encode(&sample.obs, &mut self.obs[start..]);
        self.next_obs.resize(start + dim, 0.0);
        env.encode(&sample.next, &mut self.next_obs[start..]);
        self.actions.push(sample.action as usize);
        self.rewards.push(reward);
        self.terminated.push(sample.terminated);
        self.experts.push(sample.expert);
    }

    /// Transitions in the batch.
    pub fn len(&self) -> usize {
        self.actions.len()
    }

    /// Whether the batch is empty.
    pub fn is_empty(&self) -> bool {
        self.actions.is_empty()
    }
}

/// What a [`Dqn`] learned: both networks, the optimiser's moments and the update count. Everything
/// else in a learner is scratch space.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DqnState {
    /// The online network.
    pub online: Mlp,
    /// The target network.
    pub target: Mlp,
    /// Adam's moments and step count.
    pub adam: Adam,
    /// Gradient steps taken.
    pub updates: u64,
}

/// A goal-conditioned DQN learner: the networks, the optimiser and their scratch space. Its settings
/// are read from the [`DqnConfig`] it is made with, except the step size, which the schedule passes to
/// every [`Dqn::learn`].
#[derive(Clone, Debug)]
pub struct Dqn {
    rule: UpdateRule,
    online: Mlp,
    target: Mlp,
    adam: Adam,
    grads: Grads,
    ws_online: Workspace,
    ws_target: Workspace,
    stacked: Vec<f32>,
    single: SingleBuffer,
    q_next: Vec<f32>,
    errors: Vec<f32>,
    d_errors: Vec<f32>,
    d_out: Vec<f32>,
    updates: u64,
    /// Bounds of the bootstrap targets: the returns the level's rewards allow.
    value_range: (f32, f32),
}

/// What a learner's update and its exploration read of its [`DqnConfig`]: everything but the step size
/// and the schedules, which stay with the configuration's owner.
#[derive(Clone, Copy, Debug, PartialEq)]
struct UpdateRule {
    batch_size: usize,
    gamma: f32,
    double_dqn: bool,
    huber_delta: f32,
    max_grad_norm: f32,
    tau: f32,
    adam: crate::agent::nn::AdamConfig,
    safe_exploration: bool,
    collision_q_threshold: f32,
    teacher: f32,
    teacher_margin: f32,
}

impl UpdateRule {
    fn of(cfg: &DqnConfig) -> Self {
        Self {
            batch_size: cfg.batch_size,
            gamma: cfg.gamma,
            double_dqn: cfg.double_dqn,
            huber_delta: cfg.huber_delta,
            max_grad_norm: cfg.max_grad_norm,
            tau: cfg.tau,
            adam: crate::agent::nn::AdamConfig { lr: f32::NAN, ..cfg.adam },
            safe_exploration: cfg.safe_exploration,
            collision_q_threshold: cfg.collision_q_threshold,
            teacher: cfg.teacher,
            teacher_margin: cfg.teacher_margin,
        }
    }
}

impl Dqn {
    /// A learner for `obs_dim` inputs and `n_actions` actions; weights drawn from `rng`.
    pub fn new(cfg: &DqnConfig, obs_dim: usize, n_actions: usize, rng: &mut impl rand::Rng) -> Self {
        Self::with_network(cfg, Mlp::new(&cfg.layer_sizes(obs_dim, n_actions), rng))
    }

    /// [`Dqn::new`] with a convolutional encoder of `spec` under the network's first layer
    /// ([`Mlp::encoded`]).
    pub fn encoded(
        cfg: &DqnConfig,
        obs_dim: usize,
        n_actions: usize,
        spec: crate::agent::nn::EncoderSpec,
        rng: &mut impl rand::Rng,
    ) -> Self {
        Self::with_network(cfg, Mlp::encoded(&cfg.layer_sizes(obs_dim, n_actions), spec, rng))
    }

    /// A learner whose online network starts as `online` (e.g. [`Mlp::with_head`]'s); the target
    /// network starts as its copy.
    pub fn with_network(cfg: &DqnConfig, online: Mlp) -> Self {
        let (obs_dim, n_actions) = (online.n_inputs(), online.n_outputs());
        let target = online.clone();
        let b = cfg.batch_size;
        Self {
            adam: Adam::new(&online),
            grads: online.grads(),
            ws_online: online.workspace(2 * b),
            ws_target: online.workspace(b),
            stacked: vec![0.0; 2 * b * obs_dim],
            single: online.single_buffer(),
            q_next: vec![0.0; b * n_actions],
            errors: vec![0.0; b],
            d_errors: vec![0.0; b],
            d_out: vec![0.0; b * n_actions],
            online,
            target,
            rule: UpdateRule::of(cfg),
            updates: 0,
            value_range: (f32::NEG_INFINITY, f32::INFINITY),
        }
    }

    /// Clips every bootstrap target to `[lo, hi]`, the range of returns the level's rewards allow (as
    /// HER clips its targets): values of actions that are seldom tried otherwise feed on their own
    /// overestimates through the max of the targets.
    pub fn with_value_range(mut self, lo: f32, hi: f32) -> Self {
        assert!(lo <= hi, "value range [{lo}, {hi}]");
        self.value_range = (lo, hi);
        self
    }

    /// The bounds of the bootstrap targets (infinite when they are not clipped).
    pub fn value_range(&self) -> (f32, f32) {
        self.value_range
    }

    /// The online Q-network.
    pub fn network(&self) -> &Mlp {
        &self.online
    }

    /// Gradient steps taken.
    pub fn updates(&self) -> u64 {
        self.updates
    }

    /// Q-values of one input.
    pub fn q_values(&mut self, x: &[f32]) -> &[f32] {
        self.online.forward_one(x, &mut self.single)
    }

    /// The greedy action for one input.
    pub fn greedy(&mut self, x: &[f32]) -> usize {
        argmax(self.online.forward_one(x, &mut self.single))
    }

    /// The greedy action for one input among the `valid` actions.
    pub fn greedy_masked(&mut self, x: &[f32], valid: &[bool]) -> usize {
        argmax_masked(self.online.forward_one(x, &mut self.single), valid)
    }

    /// An ε-greedy action among the `valid` actions: with probability ε one drawn uniformly among the
    /// `explore` actions, or among the valid ones when no action is to be explored.
    pub fn act_masked(
        &mut self,
        x: &[f32],
        epsilon: f64,
        valid: &[bool],
        explore: &[bool],
        rng: &mut impl rand::Rng,
    ) -> usize {
        if !rng.random_bool(epsilon.clamp(0.0, 1.0)) {
            return self.greedy_masked(x, valid);
        }
        let valid = if explore.contains(&true) { explore } else { valid };
        let n = valid.iter().filter(|&&v| v).count();
        if n == 0 {
            return rng.random_range(0..self.online.n_outputs());
        }
        let pick = rng.random_range(0..n);
        valid.iter().enumerate().filter(|(_, v)| **v).nth(pick).map_or(0, |(i, _)| i)
    }

    /// An ε-greedy action among the `valid` actions: with probability ε one drawn among the actions of
    /// positive `weight`, in proportion to it, or uniformly among the valid ones when none has any.
    pub fn act_weighted(
        &mut self,
        x: &[f32],
        epsilon: f64,
        valid: &[bool],
        weight: &[f64],
        rng: &mut impl rand::Rng,
    ) -> usize {
        if !rng.random_bool(epsilon.clamp(0.0, 1.0)) {
            return self.greedy_masked(x, valid);
        }
        self.explore_weighted(x, valid, weight, rng)
    }

    /// The exploratory draw of [`act_weighted`](Self::act_weighted) alone, for a caller that tossed the
    /// ε coin itself (and builds the weights only when exploring).
    pub fn explore_weighted(&mut self, x: &[f32], valid: &[bool], weight: &[f64], rng: &mut impl rand::Rng) -> usize {
        let total: f64 = weight.iter().filter(|w| **w > 0.0).sum();
        if total <= 0.0 {
            return self.act_masked(x, 1.0, valid, &[], rng);
        }
        let mut r = rng.random_range(0.0..total);
        let mut last = 0;
        for (i, &w) in weight.iter().enumerate().filter(|(_, w)| **w > 0.0) {
            if r < w {
                return i;
            }
            (r, last) = (r - w, i);
        }
        last
    }

    /// An ε-greedy action for one input. With [`DqnConfig::safe_exploration`], the random action is
    /// drawn among the moves whose Q-value lies above [`DqnConfig::collision_q_threshold`] (the moves the
    /// network does not expect to end in a collision), and among all moves when there is none.
    pub fn act(&mut self, x: &[f32], epsilon: f64, rng: &mut impl rand::Rng) -> usize {
        if !rng.random_bool(epsilon.clamp(0.0, 1.0)) {
            return self.greedy(x);
        }
        let n = self.online.n_outputs();
        if !self.rule.safe_exploration {
            return rng.random_range(0..n);
        }
        let threshold = self.rule.collision_q_threshold;
        let q = self.online.forward_one(x, &mut self.single);
        let safe = q.iter().filter(|&&v| v > threshold).count();
        if safe == 0 {
            return rng.random_range(0..n);
        }
        let pick = rng.random_range(0..safe);
        q.iter().enumerate().filter(|(_, v)| **v > threshold).nth(pick).map_or(0, |(i, _)| i)
    }

    /// One gradient step of size `lr` on `batch` (at most `batch_size` transitions); returns the Huber
    /// loss.
    pub fn learn(&mut self, batch: &Batch, lr: f32) -> f32 {
        let n = batch.len();
        let rule = self.rule;
        assert!(n > 0 && n <= rule.batch_size, "batch of {n} for batch_size {}", rule.batch_size);
        assert!(
            batch.experts.is_empty() || batch.experts.len() == n,
            "labels for {} of {n} transitions",
            batch.experts.len()
        );
        let a_n = self.online.n_outputs();
        let dim = self.online.n_inputs();
        // Bootstrap values of s′ under the target network.
        let q_t = self.target.forward(&batch.next_obs, n, &mut self.ws_target);
        self.q_next[..n * a_n].copy_from_slice(q_t);
        // Under double DQN the online network values s and chooses a* at s′: one pass over [s; s′]
        // (the backward pass below uses the first n rows of its activations).
        let rows = if rule.double_dqn { 2 * n } else { n };
        self.stacked[..n * dim].copy_from_slice(&batch.obs);
        if rule.double_dqn {
            self.stacked[n * dim..2 * n * dim].copy_from_slice(&batch.next_obs);
        }
        let q_all = self.online.forward(&self.stacked[..rows * dim], rows, &mut self.ws_online);
        let (q, q_online_next) = q_all.split_at(n * a_n);
        let q_sel = if rule.double_dqn { q_online_next } else { &self.q_next[..n * a_n] };
        let masked = !batch.next_valid.is_empty();
        for i in 0..n {
            let row = i * a_n..(i + 1) * a_n;
            let a_star =
                if masked { argmax_masked(&q_sel[row.clone()], &batch.next_valid[row]) } else { argmax(&q_sel[row]) };
            let bootstrap = if batch.terminated[i] { 0.0 } else { self.q_next[i * a_n + a_star] };
            let gamma = batch.discounts.get(i).copied().unwrap_or(rule.gamma);
            let y = (batch.rewards[i] + gamma * bootstrap).clamp(self.value_range.0, self.value_range.1);
            self.errors[i] = q[i * a_n + batch.actions[i]] - y;
        }
        let loss = huber(&self.errors[..n], rule.huber_delta, &mut self.d_errors[..n]);
        let d_out = &mut self.d_out[..n * a_n];
        d_out.fill(0.0);
        for i in 0..n {
            d_out[i * a_n + batch.actions[i]] = self.d_errors[i];
        }
        let loss = loss + margin_loss(self.rule.teacher, self.rule.teacher_margin, a_n, q, &batch.experts, d_out);
        self.online.backward(&self.stacked[..n * dim], n, &mut self.ws_online, d_out, &mut self.grads);
        clip_grad_norm(&mut self.grads, rule.max_grad_norm);
        self.adam.step(&mut self.online, &self.grads, &rule.adam, lr);
        self.updates += 1;
        loss
    }

    /// A copy of what the learner has learned.
    pub fn state(&self) -> DqnState {
        DqnState {
            online: self.online.clone(),
            target: self.target.clone(),
            adam: self.adam.clone(),
            updates: self.updates,
        }
    }

    /// Continues from `state`, which must come from a learner of the same shape.
    pub fn restore(&mut self, state: DqnState) -> Result<(), Error> {
        if state.online.sizes() != self.online.sizes() || state.target.sizes() != self.online.sizes() {
            return Err(Error::Config(format!(
                "saved networks have layer sizes {:?}, this learner {:?}",
                state.online.sizes(),
                self.online.sizes()
            )));
        }
        (self.online, self.target, self.adam, self.updates) = (state.online, state.target, state.adam, state.updates);
        Ok(())
    }

    /// Moves the target network towards the online one by τ (τ = 1: a copy).
    pub fn update_target(&mut self) {
        if self.rule.tau >= 1.0 {
            self.target.copy_from(&self.online);
        } else {
            self.target.soft_update_from(&self.online, self.rule.tau);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn schedules_decay_linearly_and_hold() {
        let cfg = DqnConfig {
            epsilon_start: 1.0,
            epsilon_end: 0.2,
            exploration_fraction: 0.5,
            lr_final_fraction: 0.1,
            lr_decay_start: 0.5,
            ..DqnConfig::default()
        };
        assert_eq!(cfg.epsilon(0.0), 1.0);
        assert!((cfg.epsilon(0.25) - 0.6).abs() < 1e-12);
        assert_eq!(cfg.epsilon(0.9), 0.2);
        let lr = cfg.adam.lr;
        assert_eq!(cfg.learning_rate(0.3), lr);
        assert!((cfg.learning_rate(0.75) - 0.55 * lr).abs() < 1e-9);
        assert!((cfg.learning_rate(1.0) - 0.1 * lr).abs() < 1e-9);
        // The late decay to a fraction of epsilon_end starts at epsilon_final_start and ends with the run.
        let late = DqnConfig { epsilon_final_fraction: 0.0, epsilon_final_start: 0.8, ..cfg.clone() };
        assert_eq!(late.epsilon(0.25), cfg.epsilon(0.25));
        assert_eq!(late.epsilon(0.8), 0.2);
        assert!((late.epsilon(0.9) - 0.1).abs() < 1e-12);
        assert_eq!(late.epsilon(1.0), 0.0);
        let bad = DqnConfig { epsilon_final_fraction: 1.5, ..DqnConfig::default() };
        assert!(bad.validate().unwrap_err().to_string().contains("dqn.epsilon_final_fraction"));
    }

    /// One input, reward 1 every step, the next state the same input: Q converges to the fixed point
    /// of its target, 1 / (1 − γ) when the step bootstraps and 1 when it is terminal.
    fn fixed_point(terminated: bool) -> f32 {
        fixed_point_with(terminated, Vec::new())
    }

    fn fixed_point_with(terminated: bool, discounts: Vec<f32>) -> f32 {
        fixed_point_in(terminated, discounts, (f32::NEG_INFINITY, f32::INFINITY))
    }

    fn fixed_point_in(terminated: bool, discounts: Vec<f32>, range: (f32, f32)) -> f32 {
        let cfg = DqnConfig { hidden: vec![8], gamma: 0.5, batch_size: 4, double_dqn: true, ..DqnConfig::default() };
        let mut dqn =
            Dqn::new(&cfg, 2, 2, &mut rand_chacha::ChaCha8Rng::seed_from_u64(0)).with_value_range(range.0, range.1);
        let x = [0.5f32, -0.5];
        let batch = Batch {
            obs: x.repeat(4),
            next_obs: x.repeat(4),
            actions: vec![0; 4],
            rewards: vec![1.0; 4],
            terminated: vec![terminated; 4],
            next_valid: Vec::new(),
            discounts,
            experts: Vec::new(),
        };
        for i in 0..3000 {
            dqn.learn(&batch, cfg.adam.lr);
            if i % 20 == 0 {
                dqn.update_target();
            }
        }
        dqn.q_values(&x)[0]
    }

    /// With the teacher on, the labelled move becomes the greedy one and leads by about the margin,
    /// though the TD loss alone (every move valued 0) gives no reason to prefer it.
    #[test]
    fn the_labelled_move_becomes_greedy() {
        let cfg =
            DqnConfig { hidden: vec![16], batch_size: 8, teacher: 1.0, teacher_margin: 0.1, ..DqnConfig::default() };
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let mut dqn = Dqn::new(&cfg, 3, 4, &mut rng);
        let obs: Vec<f32> = (0..24).map(|i| ((i * 7 % 11) as f32 / 11.0) - 0.5).collect();
        // Inputs 0–3 labelled move 2 (left), inputs 4–7 moves 0 or 3; every taken move terminal at 0.
        let experts = vec![0b0100, 0b0100, 0b0100, 0b0100, 0b1001, 0b1001, 0b1001, 0b1001];
        let batch = Batch {
            obs: obs.clone(),
            next_obs: obs.clone(),
            actions: vec![1; 8],
            rewards: vec![0.0; 8],
            terminated: vec![true; 8],
            experts,
            ..Batch::default()
        };
        for _ in 0..2000 {
            dqn.learn(&batch, cfg.adam.lr);
        }
        for i in 0..8 {
            let q = dqn.q_values(&obs[i * 3..(i + 1) * 3]).to_vec();
            let best = argmax(&q);
            let labelled = batch.experts[i] & (1 << best) != 0;
            assert!(labelled, "input {i}: greedy move {best} not labelled, Q {q:?}");
            let lead =
                q[best] - (0..4).filter(|&a| batch.experts[i] & (1 << a) == 0).map(|a| q[a]).fold(f32::MIN, f32::max);
            assert!(lead > 0.08, "input {i}: lead {lead}, Q {q:?}");
        }
        // Without the teacher the same labels change nothing: the loss is the TD loss alone.
        let off = DqnConfig { teacher: 0.0, ..cfg.clone() };
        let mut a = Dqn::new(&off, 3, 4, &mut rand_chacha::ChaCha8Rng::seed_from_u64(5));
        let mut b = a.clone();
        let unlabelled = Batch { experts: Vec::new(), ..batch.clone() };
        assert_eq!(a.learn(&batch, off.adam.lr), b.learn(&unlabelled, off.adam.lr));
        assert_eq!(a.network(), b.network());
    }

    #[test]
    fn bootstraps_unless_terminal() {
        let q = fixed_point(false);
        assert!((q - 2.0).abs() < 0.05, "bootstrapped Q {q}, expected 1 / (1 − 0.5) = 2");
        let q = fixed_point(true);
        assert!((q - 1.0).abs() < 0.05, "terminal Q {q}, expected the reward alone");
        // A per-transition discount (an option of two moves at γ = 0.5 per move: 0.25) replaces γ.
        let q = fixed_point_with(false, vec![0.25; 4]);
        assert!((q - 4.0 / 3.0).abs() < 0.05, "Q {q}, expected 1 / (1 − 0.25)");
        // Targets clipped to a value range hold Q inside it.
        let q = fixed_point_in(false, Vec::new(), (-1.0, 1.5));
        assert!((q - 1.5).abs() < 0.05, "clipped Q {q}, expected the bound 1.5");
    }

    /// A learner of one input whose Q-values are 0.9, 0.1, 0.5 and 0.2 whatever the input.
    fn constant_q() -> Dqn {
        let cfg = DqnConfig { hidden: vec![4], ..DqnConfig::default() };
        let mut dqn = Dqn::new(&cfg, 1, 4, &mut rand_chacha::ChaCha8Rng::seed_from_u64(3));
        let last = dqn.online.n_layers() - 1;
        let (w, b) = dqn.online.layer_mut(last);
        w.fill(0.0);
        b.copy_from_slice(&[0.9, 0.1, 0.5, 0.2]);
        dqn
    }

    #[test]
    fn masked_choices_never_pick_an_invalid_action() {
        let mut dqn = constant_q();
        let valid = [false, true, false, true];
        assert_eq!(dqn.greedy_masked(&[0.0], &valid), 3, "the best valid action, not the best one");
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
        let picks: Vec<usize> = (0..200).map(|_| dqn.act_masked(&[0.0], 1.0, &valid, &valid, &mut rng)).collect();
        assert!(picks.iter().all(|&a| valid[a]) && picks.contains(&1) && picks.contains(&3));
        // Exploration draws among the actions to explore; without any, among the valid ones.
        let explore = [false, true, false, false];
        assert!((0..50).all(|_| dqn.act_masked(&[0.0], 1.0, &valid, &explore, &mut rng) == 1));
        let none = [false; 4];
        assert!((0..50).map(|_| dqn.act_masked(&[0.0], 1.0, &valid, &none, &mut rng)).any(|a| a == 3));
        assert_eq!(dqn.act_masked(&[0.0], 0.0, &valid, &explore, &mut rng), 3, "greedy ignores it");
    }

    #[test]
    fn weighted_exploration_draws_in_proportion_to_the_weights() {
        let mut dqn = constant_q();
        let valid = [false, true, true, true];
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
        let mut counts = [0usize; 4];
        let weight = [0.0, 1.0, 0.0, 3.0];
        for _ in 0..4000 {
            counts[dqn.act_weighted(&[0.0], 1.0, &valid, &weight, &mut rng)] += 1;
        }
        assert_eq!((counts[0], counts[2]), (0, 0), "weight 0 is never drawn: {counts:?}");
        let share = counts[3] as f64 / 4000.0;
        assert!((share - 0.75).abs() < 0.03, "weights 1 : 3 give 3/4 to the second: {share}");
        // No positive weight: uniform among the valid ones; no exploration: greedy among them.
        let picks: Vec<usize> = (0..200).map(|_| dqn.act_weighted(&[0.0], 1.0, &valid, &[0.0; 4], &mut rng)).collect();
        assert!(picks.iter().all(|&a| valid[a]) && (1..4).all(|a| picks.contains(&a)));
        assert_eq!(dqn.act_weighted(&[0.0], 0.0, &valid, &weight, &mut rng), 2, "the best valid action");
    }

    #[test]
    fn safe_exploration_avoids_moves_expected_to_collide() {
        let cfg = DqnConfig { hidden: vec![4], ..DqnConfig::default() };
        let mut dqn = Dqn::new(&cfg, 1, 4, &mut rand_chacha::ChaCha8Rng::seed_from_u64(1));
        // Set the output layer so that moves 0 and 2 look like collisions (Q = −1) whatever the input.
        let last = dqn.online.n_layers() - 1;
        let (w, b) = dqn.online.layer_mut(last);
        w.fill(0.0);
        b.copy_from_slice(&[-1.0, 0.3, -1.0, 0.2]);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2);
        let picks: Vec<usize> = (0..400).map(|_| dqn.act(&[0.0], 1.0, &mut rng)).collect();
        assert!(picks.iter().all(|&a| a == 1 || a == 3));
        assert!(picks.contains(&1) && picks.contains(&3));
    }
}
