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
//! (see [`crate::replay::hindsight`]), evaluation ([`HierPolicy`]) just follows them.

use serde::{Deserialize, Serialize};

use super::subgoal::SubgoalSpace;
use crate::env::{Action, Env, Observation, Task};
use crate::error::Error;
use crate::grid::{Cell, Grid};
use crate::nn::{Mlp, SingleBuffer, argmax, argmax_masked};
use crate::replay::her::HerConfig;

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

/// Which cells a high level can name as subgoals (see [`SubgoalSpace`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ActionSpace {
    /// Every cell of the map (the paper's).
    #[default]
    Map,
    /// A square window of cells around the agent (relative subgoals).
    Window,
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
    /// (measured in the README; set `high.gamma` near 0.98 with it).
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
        ] {
            if !(v.is_finite() && (0.0..=1.0).contains(&v)) {
                return Err(Error::Config(format!("hier.{name} must lie in [0, 1], got {v}")));
            }
        }
        Ok(())
    }
}

/// The hierarchy resolved for one task: levels, budgets, action spaces.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HierSpec {
    /// Number of levels (1: the low level alone).
    pub levels: usize,
    /// Decisions per subgoal of the level above.
    pub subgoal_steps: u32,
    /// Whether levels hand nearby goals down unchanged.
    pub adaptive: bool,
    /// Action space of level `i` at index `i − 1`.
    pub spaces: Vec<SubgoalSpace>,
    /// Lowest greedy Q-value of the low level at which level 1 hands its goal down (adaptive mode).
    pub hand_down_value: f32,
    /// Whether a level's decisions already taken from a cell in the episode are masked out of its
    /// choices there ([`HierConfig::mask_repeats`]; absent in policies saved before it existed, which
    /// masked only missed subgoals).
    #[serde(default)]
    pub mask_repeats: bool,
    /// Whether exploratory subgoals are drawn among cells not reached yet ([`HierConfig::explore_new`];
    /// training only).
    #[serde(default)]
    pub explore_new: bool,
}

impl HierSpec {
    /// The low level alone.
    pub fn flat() -> Self {
        Self {
            levels: 1,
            subgoal_steps: u32::MAX,
            adaptive: false,
            spaces: Vec::new(),
            hand_down_value: 0.0,
            mask_repeats: false,
            explore_new: false,
        }
    }

    /// Resolves `cfg` on `task` for a low level of discount `low_gamma`; the error says what does not
    /// fit the terrain.
    pub fn resolve(cfg: &HierConfig, low_gamma: f32, task: &Task) -> Result<Self, Error> {
        cfg.validate()?;
        let g = &task.terrain.grid;
        let (w, h) = (g.width(), g.height());
        let farthest = task.goals.iter().filter_map(|&c| task.shortest_path(c)).max().unwrap_or(1) as u64;
        let (levels, adaptive) = match cfg.levels {
            Levels::Fixed(n) => (n as usize, false),
            Levels::Auto => {
                let mut n = 1;
                while reach(cfg.subgoal_steps, n - 1) < farthest && n < MAX_LEVELS as usize {
                    n += 1;
                }
                (n, true)
            }
        };
        let largest = w.max(h) - 1;
        if cfg.action_space == ActionSpace::Window && cfg.window_radius > largest {
            return Err(Error::Config(format!(
                "hier.window_radius {} is larger than the {w}×{h} map '{}' (a radius of {largest} already \
                 reaches every cell from anywhere): use a smaller radius or hier.action_space = \"map\"",
                cfg.window_radius, task.terrain.name
            )));
        }
        let spaces: Vec<SubgoalSpace> = (1..levels)
            .map(|i| match cfg.action_space {
                ActionSpace::Map => SubgoalSpace::Map { width: w, height: h },
                ActionSpace::Window => {
                    let scale = (cfg.subgoal_steps as u64).saturating_pow(i as u32 - 1);
                    let radius = (cfg.window_radius as u64).saturating_mul(scale).min(largest as u64) as u16;
                    SubgoalSpace::Window { radius, width: w, height: h }
                }
            })
            .collect();
        if let Some(s) = spaces.iter().find(|s| s.n_actions() > MAX_SUBGOAL_ACTIONS) {
            return Err(Error::Config(format!(
                "a high level over the {w}×{h} map '{}' would have {} actions, more than {MAX_SUBGOAL_ACTIONS}: \
                 use hier.action_space = \"window\"",
                task.terrain.name,
                s.n_actions()
            )));
        }
        let hand_down_value = low_gamma.powi(cfg.subgoal_steps as i32);
        Ok(Self {
            levels,
            subgoal_steps: cfg.subgoal_steps,
            adaptive,
            spaces,
            hand_down_value,
            mask_repeats: cfg.mask_repeats,
            explore_new: cfg.explore_new,
        })
    }

    /// The action space of level `level ≥ 1`.
    pub fn space(&self, level: usize) -> &SubgoalSpace {
        &self.spaces[level - 1]
    }

    /// Moves level `level` covers per decision of its parent: `subgoal_steps^(level+1)`.
    pub fn reach(&self, level: usize) -> u64 {
        reach(self.subgoal_steps, level)
    }
}

fn reach(subgoal_steps: u32, level: usize) -> u64 {
    (subgoal_steps as u64).saturating_pow(level as u32 + 1)
}

/// One option under way: a subgoal that level `level` gave level `level − 1`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    /// The level that chose the subgoal (≥ 1).
    pub level: usize,
    /// The agent's cell when the subgoal was chosen.
    pub start: Cell,
    /// The choosing level's own goal at that moment.
    pub goal: Cell,
    /// The subgoal.
    pub subgoal: Cell,
    /// Its action index in the level's action space.
    pub action: u32,
    /// Whether the goal was handed down unchanged (adaptive mode) rather than chosen by the network.
    pub handed_down: bool,
    /// Decisions of the level below made for it so far.
    pub used: u32,
    /// Moves made under it so far.
    pub moves: u32,
    /// Extrinsic reward summed over its moves.
    pub reward: f32,
    /// Moves of the episode before it began.
    started_at: u32,
}

/// An option that ended: the frame, where the agent ended up, and why.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EndedOption {
    /// The option.
    pub frame: Frame,
    /// The agent's cell when it ended.
    pub reached: Cell,
    /// Whether the cell had been reached before the option began (earlier in the episode, or its start).
    pub revisit: bool,
    /// Whether the episode ended in a collision during it.
    pub collision: bool,
    /// Whether the episode reached a terminal state (goal or collision) during it.
    pub terminated: bool,
}

/// Picks a subgoal action for a high level.
pub trait Chooser {
    /// The action of level `level` for `obs` (agent, that level's goal) among the `valid` ones;
    /// `fresh` marks the valid ones that name a cell not reached yet in the episode (all valid ones
    /// without [`HierConfig::explore_new`]), for exploration to draw from.
    fn choose(&mut self, level: usize, obs: &Observation, valid: &[bool], fresh: &[bool]) -> usize;
    /// The low level's greedy Q-value for `obs` (agent, goal).
    fn low_value(&mut self, obs: &Observation) -> f32;
}

/// The options under way in one episode.
#[derive(Clone, Debug)]
pub struct OptionStack {
    spec: HierSpec,
    frames: Vec<Frame>,
    moves: u32,
    first_visit: Vec<u32>,
    /// Per cell: the move count at the agent's latest visit.
    last_visit: Vec<u32>,
    /// Per level above 0 (level 1 first): (start, subgoal) of the options of this level in this episode
    /// that are not to be repeated (all of them, or those the level below missed).
    tried: Vec<Vec<(Cell, Cell)>>,
    valid: Vec<bool>,
    fresh: Vec<bool>,
}

impl OptionStack {
    /// An empty stack for `spec` on a map of `cells` cells.
    pub fn new(spec: HierSpec, cells: usize) -> Self {
        let tried = vec![Vec::new(); spec.levels.saturating_sub(1)];
        let (first_visit, last_visit) = (vec![u32::MAX; cells], vec![u32::MAX; cells]);
        Self {
            spec,
            frames: Vec::new(),
            moves: 0,
            first_visit,
            last_visit,
            tried,
            valid: Vec::new(),
            fresh: Vec::new(),
        }
    }

    /// The hierarchy.
    pub fn spec(&self) -> &HierSpec {
        &self.spec
    }

    /// The options under way, outermost (top level's) first.
    pub fn frames(&self) -> &[Frame] {
        &self.frames
    }

    /// Starts an episode.
    pub fn begin(&mut self) {
        self.frames.clear();
        self.moves = 0;
        self.first_visit.fill(u32::MAX);
        self.last_visit.fill(u32::MAX);
        for m in &mut self.tried {
            m.clear();
        }
    }

    /// The goal of level 0 for an agent at `agent` heading for `goal`: ends the options that are over
    /// (subgoal reached, the level below out of decisions, or level 0 back on a cell it already stood on
    /// under the innermost option: a loop, certain under a greedy low level), appending them to `ended`
    /// innermost first, then chooses new subgoals from the top down as needed.
    pub fn target(
        &mut self,
        grid: &Grid,
        agent: Cell,
        goal: Cell,
        chooser: &mut dyn Chooser,
        ended: &mut Vec<EndedOption>,
    ) -> Cell {
        let cell = grid.index(agent);
        self.first_visit[cell] = self.first_visit[cell].min(self.moves);
        let last = std::mem::replace(&mut self.last_visit[cell], self.moves);
        let innermost = self.frames.len().wrapping_sub(1);
        let looped = |i: usize, f: &Frame| i == innermost && f.moves > 0 && last != u32::MAX && last >= f.started_at;
        // The outermost finished option ends with every option below it; its parent then counts one
        // decision more, and may be finished in turn.
        let h = self.spec.subgoal_steps;
        while let Some(k) =
            self.frames.iter().enumerate().position(|(i, f)| f.subgoal == agent || f.used >= h || looped(i, f))
        {
            self.end_from(k, grid, agent, false, false, ended);
            if let Some(parent) = k.checked_sub(1) {
                self.frames[parent].used += 1;
            }
        }
        while self.frames.len() + 1 < self.spec.levels {
            let level = self.spec.levels - 1 - self.frames.len();
            let level_goal = self.frames.last().map_or(goal, |f| f.subgoal);
            let space = *self.spec.space(level);
            let handed = self.spec.adaptive
                && (agent.manhattan(level_goal) as u64) <= self.spec.reach(level - 1)
                && (level > 1
                    || chooser.low_value(&Observation { agent, goal: level_goal }) >= self.spec.hand_down_value);
            space.valid(grid, agent, self.spec.reach(level - 1), &mut self.valid);
            // A subgoal already tried from this very cell is not tried again from it in the episode (a
            // greedy choice would otherwise repeat it until the time runs out).
            for &(_, subgoal) in self.tried[level - 1].iter().filter(|(from, _)| *from == agent) {
                if let Some(a) = space.index(agent, subgoal) {
                    self.valid[a as usize] = false;
                }
            }
            let handed = handed && !self.tried[level - 1].contains(&(agent, level_goal));
            let named = space.index(agent, level_goal);
            let (subgoal, action) = match named.filter(|_| handed || !self.valid.contains(&true)) {
                Some(a) => (level_goal, a),
                None => {
                    self.fresh.clone_from(&self.valid);
                    if self.spec.explore_new {
                        for (a, f) in self.fresh.iter_mut().enumerate().filter(|(_, f)| **f) {
                            let c = space.cell(agent, a).expect("a valid action names a cell");
                            *f = self.first_visit[grid.index(c)] == u32::MAX;
                        }
                    }
                    let obs = Observation { agent, goal: level_goal };
                    let a = chooser.choose(level, &obs, &self.valid, &self.fresh);
                    (space.cell(agent, a).expect("a valid action names a cell"), a as u32)
                }
            };
            self.frames.push(Frame {
                level,
                start: agent,
                goal: level_goal,
                subgoal,
                action,
                handed_down: handed,
                used: 0,
                moves: 0,
                reward: 0.0,
                started_at: self.moves,
            });
        }
        self.frames.last().map_or(goal, |f| f.subgoal)
    }

    /// Records a move of level 0 towards the current target, with its extrinsic reward.
    pub fn moved(&mut self, reward: f32) {
        self.moves += 1;
        if let Some(f) = self.frames.last_mut() {
            f.used += 1;
        }
        for f in &mut self.frames {
            f.moves += 1;
            f.reward += reward;
        }
    }

    /// Ends every option: the episode is over with the agent at `agent`.
    pub fn finish(
        &mut self,
        grid: &Grid,
        agent: Cell,
        collision: bool,
        terminated: bool,
        ended: &mut Vec<EndedOption>,
    ) {
        if !self.frames.is_empty() {
            self.end_from(0, grid, agent, collision, terminated, ended);
        }
    }

    fn end_from(
        &mut self,
        k: usize,
        grid: &Grid,
        agent: Cell,
        collision: bool,
        terminated: bool,
        ended: &mut Vec<EndedOption>,
    ) {
        let first = self.first_visit[grid.index(agent)];
        while self.frames.len() > k {
            let frame = self.frames.pop().expect("frames above k");
            if frame.subgoal != agent || self.spec.mask_repeats {
                self.tried[frame.level - 1].push((frame.start, frame.subgoal));
            }
            let revisit = first <= frame.started_at;
            ended.push(EndedOption { frame, reached: agent, revisit, collision, terminated });
        }
    }
}

/// The greedy policy of a hierarchy: every level argmax over its valid actions.
#[derive(Clone, Debug)]
pub struct HierPolicy {
    nets: Vec<Mlp>,
    bufs: Vec<SingleBuffer>,
    input: Vec<f32>,
    stack: OptionStack,
    ended: Vec<EndedOption>,
    started: bool,
}

impl HierPolicy {
    /// The policy of `nets` (level 0 first) under `spec`; `cells` is the map's cell count.
    pub fn new(spec: HierSpec, nets: Vec<Mlp>, cells: usize) -> Self {
        assert_eq!(nets.len(), spec.levels, "one network per level");
        let bufs = nets.iter().map(Mlp::single_buffer).collect();
        let input = vec![0.0; nets[0].n_inputs()];
        Self { nets, bufs, input, stack: OptionStack::new(spec, cells), ended: Vec::new(), started: false }
    }

    /// The networks, level 0 first.
    pub fn networks(&self) -> &[Mlp] {
        &self.nets
    }

    /// The options under way.
    pub fn frames(&self) -> &[Frame] {
        self.stack.frames()
    }
}

/// Greedy choices of the high levels' networks.
struct Greedy<'a> {
    nets: &'a [Mlp],
    bufs: &'a mut [SingleBuffer],
    input: &'a mut [f32],
    env: &'a dyn Env,
}

impl Chooser for Greedy<'_> {
    fn choose(&mut self, level: usize, obs: &Observation, valid: &[bool], _fresh: &[bool]) -> usize {
        self.env.encode(obs, self.input);
        argmax_masked(self.nets[level].forward_one(self.input, &mut self.bufs[level]), valid)
    }

    fn low_value(&mut self, obs: &Observation) -> f32 {
        self.env.encode(obs, self.input);
        let q = self.nets[0].forward_one(self.input, &mut self.bufs[0]);
        q[argmax(q)]
    }
}

impl super::Policy for HierPolicy {
    fn subgoals(&self) -> Vec<(usize, Cell)> {
        self.frames().iter().map(|f| (f.level, f.subgoal)).collect()
    }

    fn reset(&mut self) {
        self.stack.begin();
        self.started = false;
    }

    fn act(&mut self, env: &dyn Env, obs: &Observation) -> Action {
        if self.started {
            self.stack.moved(0.0);
        }
        self.started = true;
        self.ended.clear();
        let grid = &env.task().terrain.grid;
        let mut greedy = Greedy { nets: &self.nets, bufs: &mut self.bufs, input: &mut self.input, env };
        let target = self.stack.target(grid, obs.agent, obs.goal, &mut greedy, &mut self.ended);
        env.encode(&Observation { agent: obs.agent, goal: target }, &mut self.input);
        argmax(self.nets[0].forward_one(&self.input, &mut self.bufs[0]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Always picks the valid action naming the cell `step` columns east (or the first valid one).
    struct East(u16);
    impl Chooser for East {
        fn choose(&mut self, _level: usize, obs: &Observation, valid: &[bool], _fresh: &[bool]) -> usize {
            let space = SubgoalSpace::Map { width: 10, height: 10 };
            let c = Cell::new((obs.agent.x + self.0).min(9), obs.agent.y);
            space
                .index(obs.agent, c)
                .map(|a| a as usize)
                .filter(|&a| valid[a])
                .unwrap_or_else(|| valid.iter().position(|&v| v).expect("some valid action"))
        }

        fn low_value(&mut self, _obs: &Observation) -> f32 {
            1.0
        }
    }

    /// Picks the valid action naming its cell, or the first valid one; keeps the cells offered for
    /// exploration.
    struct Prefer(Cell, Vec<Cell>);
    impl Chooser for Prefer {
        fn choose(&mut self, _level: usize, obs: &Observation, valid: &[bool], fresh: &[bool]) -> usize {
            let space = SubgoalSpace::Map { width: 10, height: 10 };
            self.1 = (0..fresh.len()).filter(|&a| fresh[a]).filter_map(|a| space.cell(obs.agent, a)).collect();
            (space.index(obs.agent, self.0).map(|a| a as usize))
                .filter(|&a| valid[a])
                .unwrap_or_else(|| valid.iter().position(|&v| v).expect("some valid action"))
        }

        fn low_value(&mut self, _obs: &Observation) -> f32 {
            0.0
        }
    }

    fn open_task() -> Task {
        let text = format!("S{}\n", ".".repeat(9)) + &format!("{}\n", ".".repeat(10)).repeat(9);
        Task::new(crate::terrain::ascii::parse(&text, "open").unwrap()).unwrap()
    }

    #[test]
    fn options_end_on_their_subgoal_or_budget_and_cascade() {
        let task = open_task();
        let grid = &task.terrain.grid;
        let cfg = HierConfig { levels: Levels::Fixed(3), subgoal_steps: 2, ..HierConfig::default() };
        let spec = HierSpec::resolve(&cfg, 0.95, &task).unwrap();
        assert_eq!(spec.levels, 3);
        let mut stack = OptionStack::new(spec, grid.len());
        let mut ended = Vec::new();
        let start = task.terrain.start;
        let goal = Cell::new(9, 0);
        stack.begin();
        // Level 2 picks 2 east, level 1 picks 2 east of the agent (within level 0's reach of 2 moves):
        // level 0 heads there.
        let t = stack.target(grid, start, goal, &mut East(2), &mut ended);
        assert_eq!(t, Cell::new(start.x + 2, start.y));
        assert_eq!(stack.frames().len(), 2);
        // Two moves that make no progress exhaust level 0's budget: level 1's option ends, the agent
        // revisits its start, level 1 counts one decision and picks again.
        stack.moved(0.0);
        stack.moved(0.0);
        let t = stack.target(grid, start, goal, &mut East(1), &mut ended);
        assert_eq!(ended.len(), 1);
        let e = ended[0];
        assert_eq!((e.frame.level, e.frame.start, e.reached, e.revisit, e.frame.moves), (1, start, start, true, 2));
        assert_eq!(stack.frames()[0].used, 1);
        assert_eq!(t, Cell::new(start.x + 1, start.y));
        // Reaching the level-1 subgoal ends that option; a second decision of level 1 exhausts the
        // level-2 option's budget too: both end, innermost first.
        ended.clear();
        stack.moved(1.0);
        let at = Cell::new(start.x + 1, start.y);
        stack.target(grid, at, goal, &mut East(3), &mut ended);
        assert_eq!(ended.iter().map(|e| e.frame.level).collect::<Vec<_>>(), vec![1, 2]);
        assert!(ended.iter().all(|e| e.reached == at && !e.revisit));
        assert_eq!(ended[1].frame.reward, 1.0);
        assert_eq!(ended[1].frame.moves, 3);
        assert_eq!(stack.frames().len(), 2, "new options were chosen");
        ended.clear();
        stack.finish(grid, at, true, true, &mut ended);
        assert_eq!(ended.len(), 2);
        assert!(ended.iter().all(|e| e.collision && e.terminated));
    }

    #[test]
    fn repeated_decisions_are_masked_and_exploration_offers_new_cells() {
        let task = open_task();
        let grid = &task.terrain.grid;
        let start = task.terrain.start;
        let (next, goal) = (Cell::new(start.x + 1, start.y), Cell::new(9, 0));
        for mask_repeats in [true, false] {
            let cfg = HierConfig { levels: Levels::Fixed(2), subgoal_steps: 4, mask_repeats, ..HierConfig::default() };
            let mut stack = OptionStack::new(HierSpec::resolve(&cfg, 0.95, &task).unwrap(), grid.len());
            let mut ended = Vec::new();
            stack.begin();
            assert_eq!(stack.target(grid, start, goal, &mut Prefer(next, Vec::new()), &mut ended), next);
            stack.moved(0.0);
            // At `next` the high level sends the agent back to the start: allowed, it is a new decision;
            // exploration is offered every valid cell but the two reached ones.
            let mut back = Prefer(start, Vec::new());
            assert_eq!(stack.target(grid, next, goal, &mut back, &mut ended), start);
            assert_eq!(ended.len(), 1, "the first subgoal was reached");
            assert!(!back.1.is_empty() && !back.1.contains(&start) && !back.1.contains(&next));
            stack.moved(0.0);
            // Back at the start, `next` again would repeat the first decision: a loop.
            let again = stack.target(grid, start, goal, &mut Prefer(next, Vec::new()), &mut ended);
            assert_eq!(again == next, !mask_repeats, "mask_repeats {mask_repeats}: chose {again}");
        }
        // Without explore_new, exploration is offered every valid cell.
        let cfg =
            HierConfig { levels: Levels::Fixed(2), subgoal_steps: 4, explore_new: false, ..HierConfig::default() };
        let mut stack = OptionStack::new(HierSpec::resolve(&cfg, 0.95, &task).unwrap(), grid.len());
        let mut ended = Vec::new();
        stack.begin();
        stack.target(grid, start, goal, &mut Prefer(next, Vec::new()), &mut ended);
        stack.moved(0.0);
        let mut back = Prefer(start, Vec::new());
        stack.target(grid, next, goal, &mut back, &mut ended);
        assert!(back.1.contains(&start));
    }

    #[test]
    fn adaptive_mode_hands_nearby_goals_down() {
        let task = open_task();
        let grid = &task.terrain.grid;
        let four = HierSpec::resolve(&HierConfig { subgoal_steps: 4, ..HierConfig::default() }, 0.95, &task).unwrap();
        assert_eq!(four.levels, 3, "the farthest goal lies 18 moves away: 4² = 16 does not cover it, 4³ does");
        let spec = HierSpec::resolve(&HierConfig { subgoal_steps: 5, ..HierConfig::default() }, 0.95, &task).unwrap();
        assert!(spec.adaptive);
        assert_eq!(spec.levels, 2);
        let mut stack = OptionStack::new(spec, grid.len());
        stack.begin();
        let mut ended = Vec::new();
        // (1, 7) lies 3 moves from the start (0, 9), within level 0's reach of 5: handed down.
        let near = Cell::new(1, 7);
        assert_eq!(stack.target(grid, task.terrain.start, near, &mut East(1), &mut ended), near);
        assert!(stack.frames()[0].handed_down);
        // (9, 0) lies 18 moves away: level 1 chooses.
        stack.begin();
        assert_eq!(stack.target(grid, task.terrain.start, Cell::new(9, 0), &mut East(1), &mut ended), Cell::new(1, 9));
        assert!(!stack.frames()[0].handed_down);
    }

    #[test]
    fn bad_hierarchies_are_refused() {
        let task = open_task();
        let err = HierSpec::resolve(&HierConfig { levels: Levels::Fixed(0), ..HierConfig::default() }, 0.95, &task);
        assert!(err.unwrap_err().to_string().contains("hier.levels"));
        let cfg = HierConfig { action_space: ActionSpace::Window, window_radius: 10, ..HierConfig::default() };
        let err = HierSpec::resolve(&cfg, 0.95, &task).unwrap_err().to_string();
        assert!(err.contains("larger than the 10×10 map"), "{err}");
        // A map of 300 × 300 cells is too large for a high level over every cell, not for a window.
        let row = ".".repeat(300) + "\n";
        let big =
            Task::new(crate::terrain::ascii::parse(&("S".to_string() + &row[1..] + &row.repeat(299)), "big").unwrap())
                .unwrap();
        let err = HierSpec::resolve(&HierConfig::default(), 0.95, &big).unwrap_err().to_string();
        assert!(err.contains("90000 actions") && err.contains("window"), "{err}");
        let window =
            HierConfig { action_space: ActionSpace::Window, levels: Levels::Fixed(2), ..HierConfig::default() };
        assert_eq!(HierSpec::resolve(&window, 0.95, &big).unwrap().space(1).n_actions(), 289);
        assert!("two".parse::<Levels>().is_err());
        assert_eq!("3".parse::<Levels>().unwrap(), Levels::Fixed(3));
    }
}
