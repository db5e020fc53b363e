//! The hierarchy of GDH-DQN and H-DQN: levels that choose subgoal cells for the level below, and the
//! bookkeeping of the options (subgoal attempts) under way.
//!
//! Level 0 moves (four actions); level `i ≥ 1` picks a subgoal cell for level `i − 1`, which then gets
//! [`HierConfig::subgoal_steps`] of its own decisions to reach it (moves for level 0, subgoals for the
//! levels above). The top level's goal is the episode's goal and its decisions are bounded only by the
//! task's step limit (length + width of the map, over primitive moves, as for every algorithm).
//!
//! **Reach.** Level `i` covers up to `subgoal_steps^(i+1)` moves per decision of its parent: `H` moves for
//! level 0, `H²` for level 1, and so on.
//!
//! **Adaptive mode** (`levels = "auto"`, the default). The number of levels is the smallest `N ≥ 1` whose
//! reach covers the farthest goal: `H^N ≥` the longest shortest path from the start (N = 2 on the three
//! reference maps at the default `H = 8`). And at every decision, a level whose goal lies within the
//! reach of the level below hands its goal down unchanged instead of choosing a subgoal: the low level
//! alone drives to a nearby goal, the hierarchy plans only for far ones. "Within reach" is a Manhattan
//! distance of at most the level below's reach and, for level 1, the low level's own estimate: its
//! greedy Q-value for the goal at least `γ^H` (γ the low level's discount), the value of a goal `H`
//! moves away under the sparse reward. A goal close by but behind a wall is so planned for, not left
//! to the low level. A fixed `levels = N` always uses all N levels (`N = 1` is DQN-HER, `N = 2` the paper's
//! GDH-DQN).
//!
//! A subgoal that a level already chose from a cell in the episode, reached or missed by the level below,
//! is not chosen again by it from that cell ([`HierConfig::mask_repeats`]; without it, only the missed
//! ones): under a greedy level a repeated decision is a loop that lasts until the time runs out.
//! In training, a level's random subgoals are cells not reached yet in the episode
//! ([`HierConfig::explore_new`]), drawn towards the cells the run has visited least
//! ([`HierConfig::explore_novelty`]).
//!
//! [`OptionStack`] keeps the options under way, one [`Frame`] per level above 0, and reports every
//! option that ends ([`EndedOption`]); training turns those into the levels' transitions
//! (see [`OptionTransition`]), evaluation ([`HierPolicy`]) just follows them.

mod config;
mod hindsight;
mod options;
mod policy;
mod spec;
mod subgoal;

pub use config::{
    ActionSpace, Discount, HierConfig, Levels, MAX_LEVELS, MAX_SUBGOAL_ACTIONS, MoveHindsight, NoBacktrack,
};
pub use hindsight::{
    HighLearning, HighReward, OptionTransition, PathStep, VirtualLevel, sample_options, sample_virtual_options,
};
pub use options::{Chooser, EndedOption, Frame, OptionStack, blocked_for};
pub use policy::{HierPolicy, greedy_policy};
pub use spec::HierSpec;
pub use subgoal::{FAR_BUDGET_PER_CELL, FarCell, FarReached, SubgoalSpace};
