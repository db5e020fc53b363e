//! Every hyper-parameter of the DQN learner, with its default and its valid range.

use serde::{Deserialize, Serialize};

use crate::agent::nn::{AdamConfig, PropagationConfig};
use crate::error::Error;

/// Largest accepted hidden-layer width, batch and replay capacity: beyond them a typo would exhaust memory.
const MAX_WIDTH: usize = 1 << 16;
const MAX_BATCH: usize = 1 << 16;
const MAX_BUFFER: usize = 100_000_000;

/// Every hyper-parameter of the DQN learner, defaults beside them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DqnConfig {
    /// Hidden layer widths of the Q-network (the paper's low level: 256, 64; on the 20×30 map the wider
    /// default learns the goal-conditioned values of 451 × 451 cell pairs markedly better).
    pub hidden: Vec<usize>,
    /// Discount factor γ.
    pub gamma: f32,
    /// Adam's step size and moments.
    pub adam: AdamConfig,
    /// Step size at the end of training as a fraction of `adam.lr` (1: constant). A small final step size
    /// settles the greedy policy, which otherwise keeps switching between near-equal moves.
    pub lr_final_fraction: f32,
    /// Fraction of the training episodes after which the step size decays linearly to its final value;
    /// before, it stays at `adam.lr` (decaying from the start slows early learning into plateaus).
    pub lr_decay_start: f64,
    /// Transitions per gradient step.
    pub batch_size: usize,
    /// Capacity of the replay buffer, in transitions.
    pub buffer_size: usize,
    /// Decisions of this level (moves, for the low level) before the first gradient step.
    pub learning_starts: u64,
    /// Decisions of this level between gradient phases.
    pub train_freq: u64,
    /// Gradient steps per phase.
    pub gradient_steps: u32,
    /// Decisions of this level between target-network updates.
    pub target_update_interval: u64,
    /// Target update weight: 1 copies the online network (hard update), below 1 averages (soft, Polyak).
    pub tau: f32,
    /// Choose the bootstrap action with the online network and value it with the target network.
    pub double_dqn: bool,
    /// Threshold between the quadratic and linear parts of the Huber loss.
    pub huber_delta: f32,
    /// Maximum global L2 norm of the gradient.
    pub max_grad_norm: f32,
    /// ε at the start of training.
    pub epsilon_start: f64,
    /// ε after the decay, kept to the end.
    pub epsilon_end: f64,
    /// Fraction of the training episodes over which ε decays linearly.
    pub exploration_fraction: f64,
    /// ε at the end of training as a fraction of `epsilon_end`, reached linearly from
    /// `epsilon_final_start` on (1: `epsilon_end` to the end). Late in a run the greedy policy has nearly
    /// settled, and random moves mostly cost the far goals their step budget.
    pub epsilon_final_fraction: f64,
    /// Fraction of the training episodes after which ε decays from `epsilon_end` to its final value.
    pub epsilon_final_start: f64,
    /// Draw exploratory moves among those the network does not expect to collide.
    pub safe_exploration: bool,
    /// Q-value below which a move counts as an expected collision (collisions earn −1, other moves ≥ 0).
    pub collision_q_threshold: f32,
    /// Clip the bootstrap targets to the returns this level's rewards allow, as HER clips its targets:
    /// [−1, 1] for the moves' sparse reward, the range of the high-level reward's returns for a high
    /// level. Without it, values the level seldom corrects can feed on their own overestimates and
    /// unlearn it. Off for the moves by default (their one-hot inputs keep them in range; with
    /// coordinates they run away), on for the high levels.
    pub clip_targets: bool,
    /// A value-propagation head on the Q-network ([`Propagation`](crate::agent::nn::Propagation)):
    /// a learned cost per block of the local observation's coarse rings, the goal's value propagated
    /// over them, and each action's Q-value raised by how much nearer the goal its target lies.
    pub propagation: PropagationConfig,
    /// Weight of the belief planner's margin loss on the moves (0: off; the moves only). Each move
    /// stored for the goal it was made towards is labelled, in training alone, with the moves that
    /// start a shortest way to that goal over the belief of that moment (unknown cells free, as D* Lite
    /// reads it); the loss `max_a [Q(s, a) + margin·(a not labelled)] − max_{a labelled} Q(s, a)` asks
    /// the labelled moves to lead the others by `teacher_margin`, beside the TD loss. Acting reads the
    /// Q-network alone.
    pub teacher: f32,
    /// The lead the labelled moves are asked to hold over the others, in Q-value.
    pub teacher_margin: f32,
    /// The map the teacher's shortest ways run over: the rover's belief of that moment (`"belief"`),
    /// or the field's true map (`"terrain"`), a way the rover could not know, taught as what the ground
    /// it has seen tends to hide.
    pub teacher_map: TeacherMap,
}

/// The map the moves' teacher (`dqn.teacher`) finds its shortest ways over.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TeacherMap {
    /// What the rover has sensed so far, unknown cells free, as D* Lite reads it.
    #[default]
    Belief,
    /// The field's true map.
    Terrain,
}

impl Default for DqnConfig {
    fn default() -> Self {
        Self {
            hidden: vec![512, 128],
            gamma: 0.95,
            adam: AdamConfig::default(),
            lr_final_fraction: 0.1,
            lr_decay_start: 0.5,
            batch_size: 64,
            buffer_size: 100_000,
            learning_starts: 256,
            train_freq: 1,
            gradient_steps: 1,
            target_update_interval: 500,
            tau: 1.0,
            double_dqn: true,
            huber_delta: 1.0,
            max_grad_norm: 10.0,
            epsilon_start: 1.0,
            epsilon_end: 0.15,
            exploration_fraction: 0.1,
            epsilon_final_fraction: 1.0,
            epsilon_final_start: 0.75,
            safe_exploration: true,
            collision_q_threshold: -0.5,
            clip_targets: false,
            propagation: PropagationConfig::default(),
            teacher: 0.0,
            teacher_margin: 0.05,
            teacher_map: TeacherMap::Belief,
        }
    }
}

impl DqnConfig {
    /// Layer widths of a Q-network of these settings for `obs_dim` inputs and `n_actions` actions.
    pub fn layer_sizes(&self, obs_dim: usize, n_actions: usize) -> Vec<usize> {
        std::iter::once(obs_dim).chain(self.hidden.iter().copied()).chain([n_actions]).collect()
    }

    /// The defaults of a high level (a level that picks subgoal cells): a wider last hidden layer for
    /// the larger action space, a shorter horizon in decisions (γ per subgoal, `hier.discount`), faster
    /// target updates counted in its own decisions (a few per episode). Random subgoals are drawn among
    /// the valid cells, so the collision-aware exploration of the low level does not apply.
    pub fn high_level() -> Self {
        Self {
            hidden: vec![256, 128],
            gamma: 0.9,
            buffer_size: 100_000,
            learning_starts: 64,
            target_update_interval: 200,
            epsilon_end: 0.05,
            safe_exploration: false,
            clip_targets: true,
            ..Self::default()
        }
    }

    /// Checks ranges; the error names the field as `section.field`.
    pub fn validate(&self) -> Result<(), Error> {
        self.validate_as("dqn")
    }

    /// [`validate`](Self::validate) for the configuration section `section`.
    pub fn validate_as(&self, section: &str) -> Result<(), Error> {
        let bad = |m: String| Err(Error::Config(m.replace("dqn.", &format!("{section}."))));
        if self.hidden.is_empty() || self.hidden.contains(&0) {
            return bad(format!("dqn.hidden must be non-empty widths above 0, got {:?}", self.hidden));
        }
        if !(0.0..=1.0).contains(&self.gamma) {
            return bad(format!("dqn.gamma must lie in [0, 1], got {}", self.gamma));
        }
        self.propagation.validate_as(section)?;
        if !(self.adam.lr > 0.0 && self.adam.lr.is_finite()) {
            return bad(format!("dqn.adam.lr must be a positive finite number, got {}", self.adam.lr));
        }
        if self.hidden.iter().any(|&w| w > MAX_WIDTH) || self.batch_size > MAX_BATCH || self.buffer_size > MAX_BUFFER {
            return bad(format!(
                "dqn.hidden widths at most {MAX_WIDTH}, dqn.batch_size at most {MAX_BATCH}, dqn.buffer_size at most {MAX_BUFFER}"
            ));
        }
        if self.batch_size == 0 || self.buffer_size == 0 || self.train_freq == 0 || self.target_update_interval == 0 {
            return bad("dqn.batch_size, buffer_size, train_freq and target_update_interval must be at least 1".into());
        }
        if !(self.lr_final_fraction > 0.0 && self.lr_final_fraction <= 1.0) {
            return bad(format!("dqn.lr_final_fraction must lie in (0, 1], got {}", self.lr_final_fraction));
        }
        if !(self.tau > 0.0 && self.tau <= 1.0) {
            return bad(format!("dqn.tau must lie in (0, 1], got {}", self.tau));
        }
        if !(0.0..=1.0).contains(&self.lr_decay_start) {
            return bad(format!("dqn.lr_decay_start must lie in [0, 1], got {}", self.lr_decay_start));
        }
        for (name, v) in [
            ("epsilon_start", self.epsilon_start),
            ("epsilon_end", self.epsilon_end),
            ("exploration_fraction", self.exploration_fraction),
            ("epsilon_final_fraction", self.epsilon_final_fraction),
            ("epsilon_final_start", self.epsilon_final_start),
        ] {
            if !(0.0..=1.0).contains(&v) {
                return bad(format!("dqn.{name} must lie in [0, 1], got {v}"));
            }
        }
        if !(self.teacher >= 0.0
            && self.teacher.is_finite()
            && self.teacher_margin >= 0.0
            && self.teacher_margin.is_finite())
        {
            return bad(format!(
                "dqn.teacher and dqn.teacher_margin must be finite and at least 0, got {} and {}",
                self.teacher, self.teacher_margin
            ));
        }
        if !(self.huber_delta > 0.0 && self.max_grad_norm > 0.0) {
            return bad("dqn.huber_delta and dqn.max_grad_norm must be positive".into());
        }
        Ok(())
    }

    /// Adam's step size after `progress` (fraction of the training episodes done, 0–1).
    pub fn learning_rate(&self, progress: f64) -> f32 {
        let start = self.lr_decay_start;
        let p = if progress <= start || start >= 1.0 { 0.0 } else { ((progress - start) / (1.0 - start)).min(1.0) };
        self.adam.lr * (1.0 + (self.lr_final_fraction - 1.0) * p as f32)
    }

    /// ε after `progress` (fraction of the training episodes done, 0–1).
    pub fn epsilon(&self, progress: f64) -> f64 {
        if self.exploration_fraction > 0.0 && progress < self.exploration_fraction {
            return self.epsilon_start + (self.epsilon_end - self.epsilon_start) * progress / self.exploration_fraction;
        }
        let start = self.epsilon_final_start;
        if progress <= start || start >= 1.0 {
            return self.epsilon_end;
        }
        let p = ((progress - start) / (1.0 - start)).min(1.0);
        self.epsilon_end * (1.0 + (self.epsilon_final_fraction - 1.0) * p)
    }
}
