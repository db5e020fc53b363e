//! Hindsight Experience Replay: sampling a batch from a [`ReplayBuffer`] with part of its goals replaced
//! by goals the agent actually achieved later in the same episode.
//!
//! Relabelling happens when a batch is drawn (as in common HER buffers), not when an episode is stored:
//! with `k` relabelled goals per real one, a sampled transition keeps its goal with probability
//! 1/(k + 1) and gets a hindsight goal otherwise (k = 4: 80 % relabelled).
//!
//! The reward of a relabelled transition is recomputed through the world's [`GoalReward`], and so is its
//! termination: a transition whose achieved cell equals its new goal is a success and *terminates*
//! (reaching the goal ends an episode, so a relabelled success must not bootstrap past it). A collision
//! terminates whatever the goal.

use rand::RngExt;
use serde::{Deserialize, Serialize};

use super::buffer::ReplayBuffer;
use crate::names::named;
use crate::world::env::{GoalReward, Observation};

named! {
    /// Which achieved goals replace the desired one.
    pub enum GoalStrategy ("goal strategy") {
        /// A cell achieved at this step or later in the episode.
        Future = "future",
        /// The cell the episode ended in.
        Final = "final",
        /// A cell achieved anywhere in the episode.
        Episode = "episode",
    }
}

/// HER's settings.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct HerConfig {
    /// Where replacement goals come from.
    pub strategy: GoalStrategy,
    /// Relabelled goals per real goal (the fraction relabelled is k / (k + 1)).
    pub k: u32,
}

impl Default for HerConfig {
    fn default() -> Self {
        Self { strategy: GoalStrategy::Future, k: 4 }
    }
}

impl HerConfig {
    /// Probability that a sampled transition gets a hindsight goal.
    pub fn relabel_probability(&self) -> f64 {
        self.k as f64 / (self.k as f64 + 1.0)
    }
}

/// One sampled transition, goal possibly relabelled, reward and termination computed for that goal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// Agent and (possibly relabelled) goal before the move.
    pub obs: Observation,
    /// The action taken.
    pub action: u32,
    /// Agent and the same goal after the move.
    pub next: Observation,
    /// Reward for that goal.
    pub reward: f32,
    /// Whether the step is terminal for that goal.
    pub terminated: bool,
    /// Whether the goal was relabelled.
    pub relabelled: bool,
    /// Moves from `obs` to `next`: 1 for a move, the option's moves for a high level (the bootstrap's
    /// discount is γ per decision, or γ per move for a high level with `hier.discount = "per-move"`).
    pub moves: u32,
    /// The field of a pool it was made on (0 in a single world).
    pub field: u16,
    /// The moves the belief planner labelled for this goal when the move was made (bit `a` for move
    /// `a`; 0: none, and always 0 for a relabelled goal, whose way the labels do not know).
    pub expert: u8,
}

/// The absolute index of the transition whose achieved goal replaces the goal of the transition at
/// index `i` (held in `buffer`) under `strategy`.
pub fn goal_index<T: Copy>(buffer: &ReplayBuffer<T>, i: u64, strategy: GoalStrategy, rng: &mut impl rand::Rng) -> u64 {
    let s = buffer.get(i).expect("sampled index is held");
    let first = s.episode_start.max(buffer.oldest());
    let last = s.episode_end - 1;
    match strategy {
        GoalStrategy::Future => rng.random_range(i..=last),
        GoalStrategy::Final => last,
        GoalStrategy::Episode => rng.random_range(first..=last),
    }
}

/// Draws `n` transitions uniformly into `out` (cleared first), relabelling goals as `her` says
/// (`None`: plain replay, every goal kept).
pub fn sample_her(
    buffer: &ReplayBuffer,
    her: Option<&HerConfig>,
    reward: &dyn GoalReward,
    n: usize,
    rng: &mut impl rand::Rng,
    out: &mut Vec<Sample>,
) {
    out.clear();
    let p = her.map_or(0.0, HerConfig::relabel_probability);
    for _ in 0..n {
        let Some(i) = buffer.sample_index(rng) else { return };
        let s = buffer.get(i).expect("sampled index is held");
        let t = s.transition;
        let mut goal = t.obs.goal;
        let mut relabelled = false;
        if let Some(h) = her.filter(|_| rng.random_bool(p)) {
            let j = goal_index(buffer, i, h.strategy, rng);
            goal = buffer.get(j).expect("index within a held episode").transition.next;
            relabelled = true;
        }
        out.push(Sample {
            obs: t.obs.with_goal(goal),
            action: t.action,
            next: Observation { agent: t.next, goal, view: t.next_view },
            reward: reward.compute_reward(t.next, goal, &t.info),
            terminated: reward.compute_terminated(t.next, goal, &t.info),
            relabelled,
            moves: 1,
            field: 0,
            expert: if relabelled { 0 } else { t.expert },
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::agent::replay::Transition;
    use crate::world::Cell;
    use crate::world::env::{Collision, StepInfo, sparse_reward};
    use rand::SeedableRng;

    struct Sparse;
    impl GoalReward for Sparse {
        fn compute_reward(&self, a: Cell, d: Cell, info: &StepInfo) -> f32 {
            sparse_reward(a, d, info)
        }
        fn compute_terminated(&self, a: Cell, d: Cell, info: &StepInfo) -> bool {
            info.collision.is_some() || a == d
        }
    }

    /// An episode walking east along row 0 from x = 0 towards goal (9, 9), never reaching it.
    fn walk(len: u16) -> Vec<Transition> {
        (0..len)
            .map(|x| Transition {
                obs: Observation::at(Cell::new(x, 0), Cell::new(9, 9)),
                action: 3,
                next: Cell::new(x + 1, 0),
                next_view: Default::default(),
                info: StepInfo { collision: None, steps: x as u32 + 1, physics: None },
                expert: 0,
            })
            .collect()
    }

    fn draw(strategy: GoalStrategy, buffer: &ReplayBuffer) -> Vec<Sample> {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let mut out = Vec::new();
        sample_her(buffer, Some(&HerConfig { strategy, k: 4 }), &Sparse, 4000, &mut rng, &mut out);
        out
    }

    #[test]
    fn strategies_draw_goals_where_they_should() {
        let mut b = ReplayBuffer::new(100);
        b.push_episode(&walk(5));
        let future = draw(GoalStrategy::Future, &b);
        let relabelled = future.iter().filter(|s| s.relabelled).count() as f64 / future.len() as f64;
        assert!((relabelled - 0.8).abs() < 0.03, "relabelled fraction {relabelled}");
        for s in future.iter().filter(|s| s.relabelled) {
            assert!(s.obs.goal.x > s.obs.agent.x, "future goal behind the agent: {s:?}");
            assert_eq!(s.terminated, s.next.agent == s.obs.goal);
            assert_eq!(s.reward, if s.terminated { 1.0 } else { 0.0 });
        }
        // `future` includes the current step's own achieved cell, so some samples are successes.
        assert!(future.iter().any(|s| s.relabelled && s.reward == 1.0));
        for s in draw(GoalStrategy::Final, &b).iter().filter(|s| s.relabelled) {
            assert_eq!(s.obs.goal, Cell::new(5, 0));
        }
        let episode = draw(GoalStrategy::Episode, &b);
        assert!(episode.iter().any(|s| s.relabelled && s.obs.goal.x <= s.obs.agent.x));
        for s in episode.iter().filter(|s| !s.relabelled) {
            assert_eq!((s.obs.goal, s.reward, s.terminated), (Cell::new(9, 9), 0.0, false));
        }
    }

    #[test]
    fn a_collision_stays_a_terminal_penalty_under_any_goal() {
        let mut ep = walk(2);
        ep[1].next = ep[1].obs.agent;
        ep[1].info.collision = Some(Collision::Obstacle(Cell::new(2, 0)));
        let mut b = ReplayBuffer::new(10);
        b.push_episode(&ep);
        for s in draw(GoalStrategy::Episode, &b).iter().filter(|s| s.obs.agent == Cell::new(1, 0)) {
            assert_eq!((s.reward, s.terminated), (-1.0, true));
        }
    }

    #[test]
    fn parses_strategy_names() {
        assert_eq!("final".parse::<GoalStrategy>().unwrap(), GoalStrategy::Final);
        let err = "best".parse::<GoalStrategy>().unwrap_err().to_string();
        assert!(err.contains("future, final, episode"), "{err}");
    }
}
