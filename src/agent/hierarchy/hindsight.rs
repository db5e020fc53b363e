//! The high levels' transitions and their relabelling: one [`OptionTransition`] per subgoal attempt.
//!
//! **GDH-DQN** ([`HighLearning::Hindsight`]):
//! - *Hindsight action*: the chosen subgoal is replaced by the cell the level below actually reached, so
//!   every transition reads as if the level below were optimal (its failures do not make a good subgoal
//!   look bad, and the level learns while the one below is still learning).
//! - *Reward*: the sparse task reward for the level's goal (+1 when the reached cell is the goal), plus
//!   [`HighReward::bonus`] for the achieved subgoal when the reached cell is new in the episode, or minus
//!   [`HighReward::penalty`] when the relabelled subgoal is a cell already reached earlier (its start
//!   included). After hindsight relabelling every subgoal counts as achieved, so the two terms split
//!   subgoals into progress and going back.
//! - *Not replayed*: an option that ended in a collision (the high level must not learn obstacle cells
//!   as subgoals), one whose reached cell the action space cannot name (outside a window), and one that
//!   ended where it began (its hindsight action, the agent's own cell, is never executed).
//! - *Missed subgoals* (beyond the paper, after HAC's subgoal testing): an option that missed its
//!   subgoal is also replayed with the chosen action, the task reward minus [`HighReward::miss`], so that
//!   the level learns which subgoals the level below cannot reach ([`OptionTransition::missed`]).
//! - *Goal relabelling* on top (HER over the level's own episode of options), rewards recomputed for the
//!   new goal.
//! - *Virtual options* (beyond the paper): a level sees a few options per episode, but every stretch of
//!   at most `reach` moves of the episode's path is an option the level below demonstrably completed —
//!   from the stretch's first cell, the subgoal "its last cell" was reached. [`sample_virtual_options`] draws
//!   such stretches from the stored paths ([`PathStep`]) as hindsight transitions with the same reward
//!   and goal relabelling, which gives a high level about as many transitions as the low level has.
//!
//! **H-DQN** ([`HighLearning::Plain`], Kulkarni et al.): the chosen action is kept, the top level earns the
//! extrinsic reward summed over the option, a level below the top the intrinsic reward of its own goal
//! (+1 on it, −1 on a collision); every option is replayed, none relabelled. In both, the transition
//! starts from the state *at the moment the subgoal was chosen* and a reached goal (or a collision, for
//! H-DQN) is terminal.

use rand::RngExt;

use super::options::EndedOption;
use super::subgoal::SubgoalSpace;
use crate::agent::replay::{HerConfig, ReplayBuffer, Sample, goal_index};
use crate::world::Cell;
use crate::world::env::Observation;
use crate::world::sensing::View;

/// One subgoal attempt, as a high level stores it.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct OptionTransition {
    /// The agent's cell when the subgoal was chosen, and the level's goal.
    pub obs: Observation,
    /// The chosen subgoal.
    pub subgoal: Cell,
    /// Its action index.
    pub action: u32,
    /// The cell the level below reached.
    pub reached: Cell,
    /// The window seen there (empty unless the observation is local).
    pub reached_view: View,
    /// The action naming `reached` from `obs.agent`, if the space can name it.
    pub reached_action: Option<u32>,
    /// Extrinsic reward summed over the option.
    pub reward: f32,
    /// The episode ended in a collision during the option.
    pub collision: bool,
    /// The episode reached a terminal state during the option.
    pub terminated: bool,
    /// `reached` had already been reached before the option began.
    pub revisit: bool,
    /// Moves made under the option.
    pub moves: u32,
    /// This copy teaches the missed chosen subgoal, not the hindsight action.
    pub missed: bool,
    /// The field of a pool the option ran on (0 in a single world): its subgoals are judged on it.
    pub field: u16,
}

impl OptionTransition {
    /// The transition of an ended option of a level acting in `space`.
    pub fn of(ended: &EndedOption, space: &SubgoalSpace) -> Self {
        let f = &ended.frame;
        Self {
            obs: Observation { agent: f.start, goal: f.goal, view: f.view },
            subgoal: f.subgoal,
            action: f.action,
            reached: ended.reached,
            reached_view: ended.reached_view,
            reached_action: space.index(f.start, ended.reached),
            reward: f.reward,
            collision: ended.collision,
            terminated: ended.terminated,
            revisit: ended.revisit,
            moves: f.moves,
            missed: false,
            field: 0,
        }
    }

    /// The copy that teaches the chosen subgoal as missed, when it was (judged as `space` does).
    pub fn missed(&self, space: &SubgoalSpace) -> Option<Self> {
        let achieved = space.achieved(self.obs.agent, self.action, self.subgoal, self.reached);
        (!achieved && !self.collision).then_some(Self { missed: true, ..*self })
    }
}

/// GDH-DQN's high-level reward terms.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HighReward {
    /// For an achieved subgoal on a cell new in the episode.
    pub bonus: f32,
    /// For a subgoal on a cell already reached.
    pub penalty: f32,
    /// For a missed subgoal.
    pub miss: f32,
}

/// How a high level learns from its options.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum HighLearning {
    /// GDH-DQN: hindsight actions, the high-level reward, goal relabelling.
    Hindsight {
        /// The reward terms.
        reward: HighReward,
        /// Goal relabelling.
        her: HerConfig,
    },
    /// H-DQN: the options as they happened.
    Plain {
        /// Whether this is the top level (extrinsic reward) or one below it (intrinsic reward).
        top: bool,
    },
}

impl HighLearning {
    /// The range of returns a level learning this way can have with discount `gamma` per decision (a
    /// per-move discount is smaller): every reward term of a decision lies in it once summed over any
    /// number of decisions. H-DQN's options earn the summed extrinsic reward or the intrinsic one, in
    /// [−1, 1] and terminal when not 0.
    pub fn value_range(&self, gamma: f32) -> (f32, f32) {
        match self {
            HighLearning::Hindsight { reward, .. } => {
                let horizon = 1.0 / (1.0 - gamma.min(0.999_999));
                (-(reward.penalty.max(reward.miss) * horizon).max(1.0), 1.0 + reward.bonus * horizon)
            }
            HighLearning::Plain { .. } => (-1.0, 1.0),
        }
    }

    /// Whether `t` is replayed at all.
    pub fn keeps(&self, t: &OptionTransition) -> bool {
        match self {
            HighLearning::Hindsight { reward, .. } if t.missed => !t.collision && reward.miss > 0.0,
            HighLearning::Hindsight { .. } => !t.collision && t.reached_action.is_some() && t.reached != t.obs.agent,
            HighLearning::Plain { .. } => !t.missed,
        }
    }

    /// The (action, reward, terminated) that `t` teaches for goal `goal`; `None` when not replayed.
    pub fn relabel(&self, t: &OptionTransition, goal: Cell) -> Option<(u32, f32, bool)> {
        if !self.keeps(t) {
            return None;
        }
        let reached_goal = t.reached == goal;
        Some(match *self {
            HighLearning::Hindsight { reward, .. } if t.missed => {
                (t.action, reached_goal as u8 as f32 - reward.miss, reached_goal)
            }
            HighLearning::Hindsight { reward, .. } => {
                let progress = if t.revisit { -reward.penalty } else { reward.bonus };
                (t.reached_action?, reached_goal as u8 as f32 + progress, reached_goal)
            }
            HighLearning::Plain { top: true } => (t.action, t.reward, t.terminated || reached_goal),
            HighLearning::Plain { top: false } => {
                let r = if t.collision { -1.0 } else { reached_goal as u8 as f32 };
                (t.action, r, t.collision || reached_goal)
            }
        })
    }
}

/// One move of an episode's path, for [`sample_virtual_options`].
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PathStep {
    /// The agent's cell before the move.
    pub agent: Cell,
    /// The window seen there.
    pub view: View,
    /// Its cell after the move.
    pub next: Cell,
    /// The window seen after the move.
    pub next_view: View,
    /// The episode's goal.
    pub goal: Cell,
    /// The move ended in a collision.
    pub collision: bool,
    /// The field of a pool the move was made on (0 in a single world).
    pub field: u16,
}

/// The level that virtual options are drawn for.
#[derive(Clone, Copy, Debug)]
pub struct VirtualLevel<'a> {
    /// Its action space.
    pub space: &'a SubgoalSpace,
    /// Moves the level below covers per subgoal.
    pub reach: u64,
    /// Whether it is the top level (whose goal is the episode's).
    pub top: bool,
    /// Its reward terms.
    pub reward: &'a HighReward,
    /// Its hindsight settings.
    pub her: &'a HerConfig,
}

/// Draws up to `n` virtual options for `level` into `out` (cleared first): a stretch of 1 to `reach`
/// moves (to the longest budget of a far subgoal, [`SubgoalSpace::longest_budget`], with rings) from a
/// uniformly drawn step, no longer than its subgoal's budget, its last cell the hindsight action; the goal is the episode's (the
/// top level only, with probability 1 / (k + 1)) or a cell reached at the stretch's end or later.
/// Stretches that end in a collision, end where they began or that the level's space cannot name are
/// skipped.
pub fn sample_virtual_options(
    paths: &ReplayBuffer<PathStep>,
    level: &VirtualLevel,
    n: usize,
    rng: &mut impl rand::Rng,
    out: &mut Vec<Sample>,
) {
    let VirtualLevel { space, reach, top, reward, her } = *level;
    out.clear();
    let keep_goal = if top { 1.0 - her.relabel_probability() } else { 0.0 };
    for _ in 0..n {
        let Some(i) = paths.sample_index(rng) else { return };
        let stored = paths.get(i).expect("sampled index is held");
        let first = stored.episode_start.max(paths.oldest());
        let start = stored.transition;
        let longest = space.longest_budget(reach.min(u32::MAX as u64) as u32) as u64;
        let k = rng.random_range(1..=longest.min(stored.episode_end - i));
        let last = paths.get(i + k - 1).expect("within the episode").transition;
        let reached = last.next;
        // A stretch longer than the budget its subgoal would have had is not an option the level
        // below could have completed.
        let within = |a: u32| {
            let d = start.agent.manhattan(reached);
            k <= space.budget(a as usize, d, reach.min(u32::MAX as u64) as u32) as u64
        };
        let Some(action) =
            space.index(start.agent, reached).filter(|&a| !last.collision && reached != start.agent && within(a))
        else {
            continue;
        };
        let goal = if rng.random_bool(keep_goal) {
            start.goal
        } else {
            paths.get(rng.random_range(i + k - 1..stored.episode_end)).expect("within the episode").transition.next
        };
        let revisit = (first..=i).any(|j| paths.get(j).expect("held").transition.agent == reached);
        let reached_goal = reached == goal;
        let progress = if revisit { -reward.penalty } else { reward.bonus };
        out.push(Sample {
            obs: Observation { agent: start.agent, goal, view: start.view },
            action,
            next: Observation { agent: reached, goal, view: last.next_view },
            reward: reached_goal as u8 as f32 + progress,
            terminated: reached_goal,
            relabelled: goal != start.goal,
            moves: k as u32,
            field: start.field,
            expert: 0,
        });
    }
}

/// Draws `n` option transitions uniformly into `out` (cleared first), relabelled as `learning` says.
pub fn sample_options(
    buffer: &ReplayBuffer<OptionTransition>,
    learning: &HighLearning,
    n: usize,
    rng: &mut impl rand::Rng,
    out: &mut Vec<Sample>,
) {
    out.clear();
    let her = match learning {
        HighLearning::Hindsight { her, .. } => Some(her),
        HighLearning::Plain { .. } => None,
    };
    let p = her.map_or(0.0, HerConfig::relabel_probability);
    for _ in 0..n {
        let Some(i) = buffer.sample_index(rng) else { return };
        let t = buffer.get(i).expect("sampled index is held").transition;
        let mut goal = t.obs.goal;
        let mut relabelled = false;
        if let Some(h) = her.filter(|_| rng.random_bool(p)) {
            goal = buffer.get(goal_index(buffer, i, h.strategy, rng)).expect("held").transition.reached;
            relabelled = true;
        }
        let Some((action, reward, terminated)) = learning.relabel(&t, goal) else { continue };
        out.push(Sample {
            obs: t.obs.with_goal(goal),
            action,
            next: Observation { agent: t.reached, goal, view: t.reached_view },
            reward,
            terminated,
            relabelled,
            moves: t.moves.max(1),
            field: t.field,
            expert: 0,
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    const SPACE: SubgoalSpace = SubgoalSpace::Map { width: 10, height: 10 };
    const REWARD: HighReward = HighReward { bonus: 0.01, penalty: 0.05, miss: 0.1 };
    const GDH: HighLearning = HighLearning::Hindsight {
        reward: REWARD,
        her: HerConfig { strategy: crate::agent::replay::GoalStrategy::Future, k: 4 },
    };

    #[test]
    fn value_ranges_bound_every_return() {
        // GDH-DQN at γ = 0.9: at most +1 and 0.01 per decision ever after, at least −0.1 per decision.
        let (lo, hi) = GDH.value_range(0.9);
        assert!((lo + 1.0).abs() < 1e-5 && (hi - 1.1).abs() < 1e-5, "[{lo}, {hi}]");
        let (lo, hi) = HighLearning::Plain { top: true }.value_range(0.9);
        assert_eq!((lo, hi), (-1.0, 1.0));
        // γ = 1 has no finite horizon: the range stays finite.
        let (lo, hi) = GDH.value_range(1.0);
        assert!(lo.is_finite() && hi.is_finite());
    }

    fn step(agent: Cell, next: Cell, goal: Cell, collision: bool) -> PathStep {
        PathStep { agent, view: View::default(), next, next_view: View::default(), goal, collision, field: 0 }
    }

    /// An option from (0, 0) towards the level's goal (9, 9): subgoal (4, 0) chosen, (2, 0) reached.
    fn missed() -> OptionTransition {
        let (start, reached) = (Cell::new(0, 0), Cell::new(2, 0));
        OptionTransition {
            obs: Observation::at(start, Cell::new(9, 9)),
            subgoal: Cell::new(4, 0),
            action: SPACE.index(start, Cell::new(4, 0)).unwrap(),
            reached,
            reached_view: View::default(),
            reached_action: SPACE.index(start, reached),
            reward: 0.0,
            collision: false,
            terminated: false,
            revisit: false,
            moves: 8,
            missed: false,
            field: 0,
        }
    }

    #[test]
    fn hindsight_replaces_the_subgoal_by_the_reached_cell() {
        let t = missed();
        let (action, reward, terminated) = GDH.relabel(&t, t.obs.goal).unwrap();
        assert_eq!(action, 2, "the action naming (2, 0), not the chosen (4, 0)");
        assert_eq!(SPACE.cell(t.obs.agent, action as usize), Some(t.reached));
        assert_eq!((reward, terminated), (0.01, false), "achieved a new cell: the bonus, no task reward");
        // Relabelled to the reached cell as goal: the task reward on top, terminal.
        assert_eq!(GDH.relabel(&t, t.reached).unwrap(), (2, 1.01, true));
        // Back on a cell reached before: the penalty instead of the bonus.
        let back = OptionTransition { revisit: true, ..t };
        assert_eq!(GDH.relabel(&back, t.obs.goal).unwrap().1, -0.05);
        // The missed copy keeps the chosen action, with the miss penalty.
        let miss = t.missed(&SPACE).unwrap();
        assert_eq!(GDH.relabel(&miss, t.obs.goal).unwrap(), (t.action, -0.1, false));
        let hit = OptionTransition { subgoal: t.reached, ..t };
        assert_eq!(hit.missed(&SPACE), None, "an achieved subgoal has no missed copy");
    }

    #[test]
    fn collisions_and_standstills_are_not_replayed_by_gdh_but_are_by_h_dqn() {
        let crash = OptionTransition { collision: true, terminated: true, reward: -1.0, ..missed() };
        assert_eq!(GDH.relabel(&crash, crash.obs.goal), None);
        let still = OptionTransition { reached: Cell::new(0, 0), reached_action: Some(0), ..missed() };
        assert_eq!(GDH.relabel(&still, still.obs.goal), None);
        let window = SubgoalSpace::Window { radius: 1, width: 10, height: 10 };
        let outside = OptionTransition { reached_action: window.index(Cell::new(0, 0), Cell::new(2, 0)), ..missed() };
        assert_eq!(GDH.relabel(&outside, outside.obs.goal), None, "(2, 0) lies outside a radius-1 window");
        // H-DQN keeps the chosen action and the extrinsic reward, and the collision as a terminal.
        let top = HighLearning::Plain { top: true };
        assert_eq!(top.relabel(&crash, crash.obs.goal), Some((crash.action, -1.0, true)));
        assert_eq!(top.relabel(&missed(), missed().obs.goal), Some((missed().action, 0.0, false)));
        let below = HighLearning::Plain { top: false };
        assert_eq!(below.relabel(&crash, crash.obs.goal), Some((crash.action, -1.0, true)));
    }

    #[test]
    fn virtual_options_are_stretches_of_the_path_within_reach() {
        // East along row 0 from (0, 0) to (5, 0), then back west one cell, then a collision.
        let goal = Cell::new(9, 9);
        let mut path: Vec<PathStep> = (0..5).map(|x| step(Cell::new(x, 0), Cell::new(x + 1, 0), goal, false)).collect();
        path.push(step(Cell::new(5, 0), Cell::new(4, 0), goal, false));
        path.push(step(Cell::new(4, 0), Cell::new(4, 0), goal, true));
        let mut paths = ReplayBuffer::new(100);
        paths.push_episode(&path);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let mut out = Vec::new();
        let her = HerConfig::default();
        let level = VirtualLevel { space: &SPACE, reach: 3, top: true, reward: &REWARD, her: &her };
        sample_virtual_options(&paths, &level, 3000, &mut rng, &mut out);
        assert!(out.len() > 1000);
        for s in &out {
            let reached = SPACE.cell(s.obs.agent, s.action as usize).unwrap();
            assert_eq!(reached, s.next.agent);
            assert!(s.obs.agent.manhattan(reached) <= 3, "within the reach: {s:?}");
            assert_ne!(reached, s.obs.agent);
            if s.terminated {
                assert_eq!(s.obs.goal, reached);
            }
            // (4, 0) reached again from (5, 0): a revisit, penalised; new cells earn the bonus.
            let expected = if s.obs.agent == Cell::new(5, 0) { -0.05 } else { 0.01 };
            assert!((s.reward - s.terminated as u8 as f32 - expected).abs() < 1e-6, "{s:?}");
        }
        assert!(out.iter().any(|s| !s.relabelled) && out.iter().any(|s| s.relabelled && s.terminated));
        // The collision is never a stretch's end: no sample starts at (4, 0) going nowhere.
        assert!(out.iter().all(|s| s.obs.agent != Cell::new(4, 0) || s.next.agent != Cell::new(4, 0)));
    }

    #[test]
    fn samples_start_where_the_subgoal_was_chosen_and_relabel_goals_from_the_episode() {
        // An episode of two options: (0, 0) → (2, 0), then (2, 0) → (2, 3); then one that collided.
        let first = missed();
        let second = OptionTransition {
            obs: Observation::at(Cell::new(2, 0), Cell::new(9, 9)),
            reached: Cell::new(2, 3),
            reached_action: SPACE.index(Cell::new(2, 0), Cell::new(2, 3)),
            ..missed()
        };
        let mut buffer = ReplayBuffer::new(10);
        buffer.push_episode(&[first, second]);
        buffer.push_episode(&[OptionTransition { collision: true, ..missed() }]);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let mut out = Vec::new();
        sample_options(&buffer, &GDH, 2000, &mut rng, &mut out);
        assert!(out.len() < 1500, "the collision (a third of the draws) is skipped: {}", out.len());
        for s in &out {
            let t = if s.obs.agent == first.obs.agent { first } else { second };
            assert_eq!(s.obs.agent, t.obs.agent, "the state when the subgoal was chosen");
            assert_eq!(s.next.agent, t.reached);
            assert_eq!(SPACE.cell(s.obs.agent, s.action as usize), Some(t.reached));
            if s.relabelled {
                assert!([first.reached, second.reached].contains(&s.obs.goal));
                assert_eq!(s.terminated, s.obs.goal == t.reached);
            }
        }
        assert!(out.iter().any(|s| s.relabelled && s.terminated && s.reward > 1.0));
    }
}
