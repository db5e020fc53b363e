//! The hierarchy's settings: how many levels, their action spaces, discounting and exploration.

use serde::{Deserialize, Serialize};

use super::subgoal::{FarCell, FarReached};
use crate::agent::replay::HerConfig;
use crate::error::Error;

/// Largest number of actions of a high level (cells of the map or of the window).
pub const MAX_SUBGOAL_ACTIONS: usize = 1 << 16;
/// Largest number of levels.
pub const MAX_LEVELS: u32 = 8;

/// How many levels the hierarchy has: `"auto"` or a number in configuration files.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Levels {
    /// Chosen from the task, with the adaptive hand-down (see the module documentation).
    #[default]
    Auto,
    /// Exactly this many, always all used.
    Fixed(u32),
}

// Written `"auto"` or a number in text formats, and as a number (0 for auto) in binary ones, which
// cannot tell a string from a number by looking.
impl Serialize for Levels {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match (*self, s.is_human_readable()) {
            (Levels::Auto, true) => s.serialize_str("auto"),
            (Levels::Auto, false) => s.serialize_u32(0),
            (Levels::Fixed(n), _) => s.serialize_u32(n),
        }
    }
}

impl<'de> Deserialize<'de> for Levels {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Text {
            Number(u32),
            Word(String),
        }
        if !d.is_human_readable() {
            return u32::deserialize(d).map(|n| if n == 0 { Levels::Auto } else { Levels::Fixed(n) });
        }
        match Text::deserialize(d)? {
            Text::Number(n) => Ok(Levels::Fixed(n)),
            Text::Word(w) if w == "auto" => Ok(Levels::Auto),
            Text::Word(w) => {
                Err(serde::de::Error::custom(format!("expected \"auto\" or a number of levels, got \"{w}\"")))
            }
        }
    }
}

impl std::str::FromStr for Levels {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self, Error> {
        match s {
            "auto" => Ok(Levels::Auto),
            n => n
                .parse()
                .map(Levels::Fixed)
                .map_err(|_| Error::Config(format!("levels must be \"auto\" or a number of levels, got '{n}'"))),
        }
    }
}

/// Which cells a high level can name as subgoals (see [`SubgoalSpace`](super::SubgoalSpace)).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ActionSpace {
    /// Every cell of the map (the paper's).
    #[default]
    Map,
    /// A square window of cells around the agent (relative subgoals).
    Window,
    /// The window's cells and the blocks of the local observation's coarse rings (far subgoals).
    Rings,
}

/// Which moves form the low level's episode for goal relabelling (HER) under a hierarchy.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MoveHindsight {
    /// The moves under one subgoal: hindsight goals are cells reached before that subgoal ended.
    #[default]
    Option,
    /// Every move of the episode: hindsight goals are cells reached later in the whole episode, across
    /// subgoals, so the low level also learns the long ways round the episodes drove.
    Episode,
}

/// Which cells a greedy low level heading for a far subgoal keeps off while another move is open and
/// not repeated from its cell ([`HierConfig::no_backtrack`]; acting only).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum NoBacktrack {
    /// None: its values and the repeat rule choose (policies saved before the rule existed).
    #[default]
    Off,
    /// The cells it stood on under the far subgoal under way: at a wall longer than its window it
    /// follows the wall on instead of turning back along it, a turn that would end the option as a loop.
    Option,
    /// The cells it stood on in the episode: it also breaks new ground rather than retrace an earlier
    /// option's way, and goes back over its trace only where nothing else is open (a dead end).
    Episode,
}

impl NoBacktrack {
    /// Whether the rule is off.
    pub fn is_off(&self) -> bool {
        *self == NoBacktrack::Off
    }
}

/// How a high level discounts the value after an option.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Discount {
    /// `high.gamma` once per decision, however many moves the option took.
    #[default]
    PerDecision,
    /// `high.gamma` per move of the option (semi-Markov): values measure moves, which is what the
    /// episode's step limit counts, but far goals' values shrink towards γ^moves and learning slows
    /// (measured in docs/results.md; set `high.gamma` near 0.98 with it).
    PerMove,
}

/// The hierarchy's settings; each level's learner has its own [`crate::agent::DqnConfig`]
/// (`dqn` for level 0, `high` for the levels above).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct HierConfig {
    /// Number of levels, or `"auto"` (adaptive).
    pub levels: Levels,
    /// Decisions a level gets per subgoal of the level above (moves, for level 0).
    pub subgoal_steps: u32,
    /// The high levels' action space.
    pub action_space: ActionSpace,
    /// Half the side of level 1's window, in cells (`action_space = "window"`); level `i`'s window is
    /// `subgoal_steps^(i−1)` times larger, clipped to the map. Below `subgoal_steps` some reached cells
    /// fall outside the window and cannot serve as hindsight actions.
    pub window_radius: u16,
    /// High-level reward for a subgoal achieved on a cell not reached before in the episode (GDH-DQN).
    pub subgoal_bonus: f32,
    /// High-level penalty for a subgoal on a cell already reached in the episode (GDH-DQN).
    pub revisit_penalty: f32,
    /// High-level penalty for a subgoal the level below missed, replayed with the chosen action beside
    /// its hindsight transition (GDH-DQN; 0: no such transitions). It ranks subgoals the level below
    /// cannot reach under the cell it did reach.
    pub miss_penalty: f32,
    /// Goal relabelling of the high levels (GDH-DQN), on top of hindsight actions.
    pub her: HerConfig,
    /// How the high levels discount.
    pub discount: Discount,
    /// Fraction of a high level's batch drawn as virtual options, stretches of the episodes' paths
    /// (GDH-DQN; 0: only the options actually taken, the paper's recipe).
    pub virtual_fraction: f64,
    /// A subgoal a level already chose from the agent's cell in the episode is not chosen again from it,
    /// reached or not (false: only the ones the level below missed). A greedy level would otherwise send
    /// the agent back and forth between two cells until the time runs out.
    pub mask_repeats: bool,
    /// Which cell of its block a far subgoal (`action_space = "rings"`) is executed as: the open cell
    /// nearest the level's goal (`"goal"`) or nearest the block's centre (`"centre"`).
    pub far_cell: FarCell,
    /// When a far subgoal counts as achieved: on its cell (`"cell"`) or anywhere in its block
    /// (`"block"`), where the level above then chooses again.
    pub far_reached: FarReached,
    /// Whether a greedy level (acting: evaluation and a saved policy, not training's exploration) asks
    /// afresh at every move whether its option under way is still its best subgoal, and ends it for
    /// one it values more by over `interrupt_margin`: the level need not wait out a subgoal that the
    /// ground seen since has made the worse way.
    pub interrupt: bool,
    /// How much more a level must value another valid subgoal than the one under way, named from the
    /// rover's cell, to interrupt it (`interrupt`).
    pub interrupt_margin: f32,
    /// Which cells a greedy low level heading for a far subgoal keeps off (acting only, as
    /// `interrupt`): none, those it stood on under that subgoal, or those it stood on in the episode.
    pub no_backtrack: NoBacktrack,
    /// Whether a greedy low level heading for a far subgoal keeps to a rock it is beside (acting only,
    /// as `interrupt`): it leaves the rock only by a move towards the goal from no farther from the goal
    /// than where it met the rock, while another move is open and not masked by the step-back rule
    /// ([`WallFollow`](crate::agent::WallFollow)).
    pub follow_walls: bool,
    /// Which moves the low level relabels its goals within (with the `[her]` settings).
    pub move_hindsight: MoveHindsight,
    /// Exploratory (random) subgoals are drawn among the valid cells not reached yet in the episode,
    /// while there are any: exploration then breaks new ground instead of retracing the path.
    pub explore_new: bool,
    /// Exploratory subgoals are drawn with weight `(1 + n)^−explore_novelty`, `n` the training moves
    /// that ended on the cell so far (0: uniformly). Random subgoals then lean towards the least
    /// visited ground, far from a fixed start, which the episodes otherwise seldom cover.
    pub explore_novelty: f64,
}

impl Default for HierConfig {
    fn default() -> Self {
        Self {
            levels: Levels::Auto,
            subgoal_steps: 8,
            action_space: ActionSpace::Map,
            window_radius: 8,
            subgoal_bonus: 0.01,
            revisit_penalty: 0.05,
            miss_penalty: 0.1,
            her: HerConfig::default(),
            discount: Discount::PerDecision,
            virtual_fraction: 0.75,
            mask_repeats: true,
            far_cell: FarCell::Goal,
            far_reached: FarReached::Cell,
            interrupt: false,
            interrupt_margin: 0.05,
            no_backtrack: NoBacktrack::Off,
            follow_walls: false,
            move_hindsight: MoveHindsight::Option,
            explore_new: true,
            explore_novelty: 0.5,
        }
    }
}

impl HierConfig {
    /// Checks ranges that do not depend on the terrain.
    pub fn validate(&self) -> Result<(), Error> {
        if let Levels::Fixed(n) = self.levels
            && !(1..=MAX_LEVELS).contains(&n)
        {
            return Err(Error::Config(format!(
                "hier.levels must be \"auto\" or 1 to {MAX_LEVELS} (1 = the low level alone), got {n}"
            )));
        }
        if self.subgoal_steps < 2 {
            return Err(Error::Config(format!("hier.subgoal_steps must be at least 2, got {}", self.subgoal_steps)));
        }
        if !(0.0..=1.0).contains(&self.virtual_fraction) {
            return Err(Error::Config(format!(
                "hier.virtual_fraction must lie in [0, 1], got {}",
                self.virtual_fraction
            )));
        }
        if !(0.0..=4.0).contains(&self.explore_novelty) {
            return Err(Error::Config(format!(
                "hier.explore_novelty must lie in [0, 4] (0: uniform exploration), got {}",
                self.explore_novelty
            )));
        }
        if self.window_radius == 0 {
            return Err(Error::Config("hier.window_radius must be at least 1".into()));
        }
        for (name, v) in [
            ("subgoal_bonus", self.subgoal_bonus),
            ("revisit_penalty", self.revisit_penalty),
            ("miss_penalty", self.miss_penalty),
            ("interrupt_margin", self.interrupt_margin),
        ] {
            if !(v.is_finite() && (0.0..=1.0).contains(&v)) {
                return Err(Error::Config(format!("hier.{name} must lie in [0, 1], got {v}")));
            }
        }
        Ok(())
    }
}
