//! The options under way, one frame per level above the low one, and the options that end.

use super::spec::HierSpec;
use crate::agent::nn::argmax_masked;
use crate::world::env::{Observation, Outcome};
use crate::world::sensing::{Belief, Knowledge, View};
use crate::world::{Cell, Grid};

/// One option under way: a subgoal that level `level` gave level `level − 1`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    /// The level that chose the subgoal (≥ 1).
    pub level: usize,
    /// The agent's cell when the subgoal was chosen.
    pub start: Cell,
    /// The window the agent saw there (empty unless the observation is local).
    pub view: View,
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
    /// Decisions the level below gets for it: the hierarchy's `subgoal_steps`, more for a far subgoal
    /// ([`SubgoalSpace::budget`](super::SubgoalSpace::budget)).
    pub budget: u32,
    /// Whether the subgoal is a far one: a block of a coarse ring beyond the window.
    pub far: bool,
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
    /// The window the agent saw there.
    pub reached_view: View,
    /// Whether the cell had been reached before the option began (earlier in the episode, or its start).
    pub revisit: bool,
    /// Whether the episode ended in a collision during it.
    pub collision: bool,
    /// Whether the episode reached a terminal state (goal or collision) during it.
    pub terminated: bool,
    /// Whether a level interrupted it for another subgoal ([`HierSpec::interrupt`]).
    pub interrupted: bool,
}

impl EndedOption {
    /// Whether its subgoal was achieved, as the level's space judges ([`SubgoalSpace::achieved`](super::SubgoalSpace::achieved)).
    pub fn achieved(&self, spec: &HierSpec) -> bool {
        let f = &self.frame;
        spec.space(f.level).achieved(f.start, f.action, f.subgoal, self.reached)
    }
}

/// Why options end.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Ending {
    /// The option is over (its subgoal reached, out of decisions, a loop); the episode goes on.
    OptionOver,
    /// A level chose to switch to another subgoal; the episode goes on.
    Interrupted,
    /// The episode ended, so every option with it.
    EpisodeOver(Outcome),
}

/// Picks a subgoal action for a high level.
pub trait Chooser {
    /// The action of level `level` for `obs` (agent, that level's goal) among the `valid` ones;
    /// `fresh` marks the valid ones that name a cell not reached yet in the episode (all valid ones
    /// without [`HierConfig::explore_new`](super::HierConfig::explore_new)), for exploration to draw from.
    fn choose(&mut self, level: usize, obs: &Observation, valid: &[bool], fresh: &[bool]) -> usize;
    /// The low level's greedy Q-value for `obs` (agent, goal).
    fn low_value(&mut self, obs: &Observation) -> f32;
    /// Level `level`'s greedy values of its actions for `obs` (agent, that level's goal), for
    /// interrupting an option ([`HierSpec::interrupt`]); `None` for a chooser that does not act
    /// greedily (training's, which never interrupts).
    fn values(&mut self, _level: usize, _obs: &Observation) -> Option<&[f32]> {
        None
    }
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
    /// Per level above 0 (level 1 first): (start, subgoal, action) of the options of this level in this
    /// episode that are not to be repeated (all of them, or those the level below missed).
    tried: Vec<Vec<(Cell, Cell, u32)>>,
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

    /// Names the subgoal spaces on a `width × height` map (a pool's field of another size than the one
    /// the hierarchy was resolved on): a window keeps its radius and so its actions
    /// ([`SubgoalSpace::on_map`](super::SubgoalSpace::on_map)). The map must fit the cells the stack was made for.
    pub fn fit_map(&mut self, width: u16, height: u16) {
        assert!(width as usize * height as usize <= self.first_visit.len(), "a map larger than the stack's");
        self.spec.spaces.iter_mut().for_each(|s| *s = s.on_map(width, height));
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

    /// The goal of level 0 for the agent of `obs` heading for `obs.goal`: ends the options that are over
    /// (`end_finished`: subgoal reached, out of decisions, a loop, or a far subgoal since seen
    /// blocked), appending them to `ended` innermost first, then chooses new subgoals from the top down
    /// as needed. `belief` is what the agent has sensed (far subgoals are placed and judged on it;
    /// without one, on the map).
    pub fn target(
        &mut self,
        grid: &Grid,
        belief: Option<&Belief>,
        obs: &Observation,
        chooser: &mut dyn Chooser,
        ended: &mut Vec<EndedOption>,
    ) -> Cell {
        self.end_finished(grid, belief, obs, ended);
        self.interrupt(grid, obs, chooser, ended);
        while self.frames.len() + 1 < self.spec.levels {
            let level = self.spec.levels - 1 - self.frames.len();
            let frame = self.choose(level, grid, belief, obs, chooser);
            self.frames.push(frame);
        }
        self.frames.last().map_or(obs.goal, |f| f.subgoal)
    }

    /// Ends the options that are over for the agent of `obs`: subgoal reached, the level below out of
    /// decisions, or level 0 back on a cell it already stood on under the innermost option (a loop,
    /// certain under a greedy low level), or a far subgoal the agent has since seen blocked (an unknown
    /// cell when it was chosen). The outermost finished option ends with every option below it; its
    /// parent then counts one decision more, and may be finished in turn.
    fn end_finished(&mut self, grid: &Grid, belief: Option<&Belief>, obs: &Observation, ended: &mut Vec<EndedOption>) {
        let agent = obs.agent;
        let cell = grid.index(agent);
        self.first_visit[cell] = self.first_visit[cell].min(self.moves);
        let last = std::mem::replace(&mut self.last_visit[cell], self.moves);
        let innermost = self.frames.len().wrapping_sub(1);
        let looped = |i: usize, f: &Frame| i == innermost && f.moves > 0 && last != u32::MAX && last >= f.started_at;
        let seen_blocked = |f: &Frame| {
            f.far && belief.is_some_and(|b| b.at(f.subgoal.x as i32, f.subgoal.y as i32) == Knowledge::Blocked)
        };
        while let Some(k) = self.frames.iter().enumerate().position(|(i, f)| {
            self.spec.space(f.level).achieved(f.start, f.action, f.subgoal, agent)
                || f.used >= f.budget
                || looped(i, f)
                || seen_blocked(f)
        }) {
            self.end_from(k, grid, obs, Ending::OptionOver, ended);
            if let Some(parent) = k.checked_sub(1) {
                self.frames[parent].used += 1;
            }
        }
    }

    /// Interrupts the outermost option under way whose level, asked afresh at the agent's cell, values
    /// another valid subgoal more than this one (named from here) by more than [`HierSpec::interrupt`]'s
    /// margin: it and every option below it end, to be chosen anew. An option just begun, or whose
    /// subgoal its space cannot name from here or would not offer, goes on.
    fn interrupt(&mut self, grid: &Grid, obs: &Observation, chooser: &mut dyn Chooser, ended: &mut Vec<EndedOption>) {
        let Some(margin) = self.spec.interrupt else { return };
        let agent = obs.agent;
        for k in 0..self.frames.len() {
            let f = self.frames[k];
            let space = *self.spec.space(f.level);
            let Some(current) = space.index(agent, f.subgoal).map(|a| a as usize).filter(|_| f.moves > 0) else {
                continue;
            };
            space.valid(
                &blocked_for(&self.spec, grid, obs),
                &obs.view,
                agent,
                self.spec.reach(f.level - 1),
                &mut self.valid,
            );
            for &(_, _, a) in self.tried[f.level - 1].iter().filter(|(from, _, _)| *from == agent) {
                self.valid[a as usize] = false;
            }
            if !self.valid[current] {
                continue;
            }
            let Some(q) = chooser.values(f.level, &obs.with_goal(f.goal)) else { return };
            if q[argmax_masked(q, &self.valid)] > q[current] + margin {
                self.end_from(k, grid, obs, Ending::Interrupted, ended);
                if let Some(parent) = k.checked_sub(1) {
                    self.frames[parent].used += 1;
                }
                return;
            }
        }
    }

    /// The option level `level` starts for the agent of `obs`: its goal handed down when the adaptive
    /// rule says the level below reaches it, else the chooser's subgoal among the valid cells (those
    /// not tried from this very cell already in the episode).
    fn choose(
        &mut self,
        level: usize,
        grid: &Grid,
        belief: Option<&Belief>,
        obs: &Observation,
        chooser: &mut dyn Chooser,
    ) -> Frame {
        let agent = obs.agent;
        let level_goal = self.frames.last().map_or(obs.goal, |f| f.subgoal);
        let space = *self.spec.space(level);
        let reach = self.spec.reach(level - 1);
        let handed = self.spec.adaptive
            && (agent.manhattan(level_goal) as u64) <= reach
            && (level > 1 || chooser.low_value(&obs.with_goal(level_goal)) >= self.spec.hand_down_value);
        space.valid(&blocked_for(&self.spec, grid, obs), &obs.view, agent, reach, &mut self.valid);
        // A subgoal already tried from this very cell is not tried again from it in the episode (a
        // greedy choice would otherwise repeat it until the time runs out).
        for &(_, _, a) in self.tried[level - 1].iter().filter(|(from, _, _)| *from == agent) {
            self.valid[a as usize] = false;
        }
        let handed = handed && !self.tried[level - 1].iter().any(|&(from, to, _)| (from, to) == (agent, level_goal));
        let named = space.index(agent, level_goal);
        let (subgoal, action) = match named.filter(|_| handed || !self.valid.contains(&true)) {
            Some(a) => (level_goal, a),
            None => loop {
                self.fresh.clone_from(&self.valid);
                if self.spec.explore_new {
                    for (a, f) in self.fresh.iter_mut().enumerate().filter(|(_, f)| **f) {
                        let c = space.cell(agent, a).expect("a valid action names a cell");
                        *f = self.first_visit[grid.index(c)] == u32::MAX;
                    }
                }
                let a = chooser.choose(level, &obs.with_goal(level_goal), &self.valid, &self.fresh);
                let target = match (space.block_of_action(a), belief) {
                    (Some(_), Some(b)) => space.target(agent, a, level_goal, b),
                    _ => space.cell(agent, a),
                };
                // The view's blocks and the belief agree, so a valid block holds a cell not seen
                // blocked; should one not, it is left out and the level chooses again.
                match target {
                    Some(c) => break (c, a as u32),
                    None if self.valid.iter().filter(|&&v| v).count() > 1 => self.valid[a] = false,
                    None => break (level_goal, named.unwrap_or(a as u32)),
                }
            },
        };
        let budget = space.budget(action as usize, agent.manhattan(subgoal), self.spec.subgoal_steps);
        Frame {
            level,
            start: agent,
            view: obs.view,
            goal: level_goal,
            subgoal,
            action,
            handed_down: handed,
            used: 0,
            budget,
            far: space.block_of_action(action as usize).is_some(),
            moves: 0,
            reward: 0.0,
            started_at: self.moves,
        }
    }

    /// Whether the agent has stood on `cell` under the innermost option under way (since it began, its
    /// first cell included: stepping onto it would end the option as a loop), or, with `in_episode`, at
    /// any time in the episode. False off the map, and with no option under way.
    pub fn stood_on(&self, grid: &Grid, cell: Cell, in_episode: bool) -> bool {
        let visited = |f: &Frame| {
            let last = self.last_visit[grid.index(cell)];
            last != u32::MAX && (in_episode || last >= f.started_at)
        };
        grid.contains(cell) && self.frames.last().is_some_and(visited)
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

    /// Ends every option: the episode is over, as `outcome` says, with the agent where `obs` says.
    pub fn finish(&mut self, grid: &Grid, obs: &Observation, outcome: Outcome, ended: &mut Vec<EndedOption>) {
        if !self.frames.is_empty() {
            self.end_from(0, grid, obs, Ending::EpisodeOver(outcome), ended);
        }
    }

    /// Ends the options from the `k`-th (outermost first) inwards, as `ending` says.
    fn end_from(&mut self, k: usize, grid: &Grid, obs: &Observation, ending: Ending, ended: &mut Vec<EndedOption>) {
        let (collision, terminated) = match ending {
            Ending::OptionOver | Ending::Interrupted | Ending::EpisodeOver(Outcome::Timeout) => (false, false),
            Ending::EpisodeOver(Outcome::Collision) => (true, true),
            Ending::EpisodeOver(Outcome::Success) => (false, true),
        };
        let agent = obs.agent;
        let first = self.first_visit[grid.index(agent)];
        while self.frames.len() > k {
            let frame = self.frames.pop().expect("frames above k");
            if frame.subgoal != agent || self.spec.mask_repeats {
                self.tried[frame.level - 1].push((frame.start, frame.subgoal, frame.action));
            }
            let revisit = first <= frame.started_at;
            let interrupted = ending == Ending::Interrupted;
            let reached_view = obs.view;
            ended.push(EndedOption {
                frame,
                reached: agent,
                reached_view,
                revisit,
                collision,
                terminated,
                interrupted,
            });
        }
    }
}

/// Which cells count as obstacles for a level's subgoals from `obs`: under
/// [`HierSpec::on_view`] what the agent's window showed (nothing beyond it is named), else the map.
pub fn blocked_for<'a>(spec: &HierSpec, grid: &'a Grid, obs: &Observation) -> impl Fn(Cell) -> bool + 'a {
    let (on_view, view, agent) = (spec.on_view, obs.view, obs.agent);
    move |c: Cell| {
        if on_view {
            view.at(c.x as i32 - agent.x as i32, c.y as i32 - agent.y as i32) == Knowledge::Blocked
        } else {
            grid.is_blocked(c)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::config::{ActionSpace, HierConfig, Levels};
    use super::super::subgoal::SubgoalSpace;
    use super::*;
    use crate::world::env::Task;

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
        Task::new(crate::world::terrain::parse_ascii(&text, "open").unwrap()).unwrap()
    }

    #[test]
    fn options_end_on_their_subgoal_or_budget_and_cascade() {
        let task = open_task();
        let grid = &task.terrain.grid;
        let cfg = HierConfig { levels: Levels::Fixed(3), subgoal_steps: 2, ..HierConfig::default() };
        let spec = HierSpec::resolve(&cfg, 0.95, 0, &task).unwrap();
        assert_eq!(spec.levels, 3);
        let mut stack = OptionStack::new(spec, grid.len());
        let mut ended = Vec::new();
        let start = task.terrain.start;
        let goal = Cell::new(9, 0);
        stack.begin();
        // Level 2 picks 2 east, level 1 picks 2 east of the agent (within level 0's reach of 2 moves):
        // level 0 heads there.
        let t = stack.target(grid, None, &Observation::at(start, goal), &mut East(2), &mut ended);
        assert_eq!(t, Cell::new(start.x + 2, start.y));
        assert_eq!(stack.frames().len(), 2);
        // Two moves that make no progress exhaust level 0's budget: level 1's option ends, the agent
        // revisits its start, level 1 counts one decision and picks again.
        stack.moved(0.0);
        stack.moved(0.0);
        let t = stack.target(grid, None, &Observation::at(start, goal), &mut East(1), &mut ended);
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
        stack.target(grid, None, &Observation::at(at, goal), &mut East(3), &mut ended);
        assert_eq!(ended.iter().map(|e| e.frame.level).collect::<Vec<_>>(), vec![1, 2]);
        assert!(ended.iter().all(|e| e.reached == at && !e.revisit));
        assert_eq!(ended[1].frame.reward, 1.0);
        assert_eq!(ended[1].frame.moves, 3);
        assert_eq!(stack.frames().len(), 2, "new options were chosen");
        ended.clear();
        stack.finish(grid, &Observation::at(at, Cell::new(0, 0)), Outcome::Collision, &mut ended);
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
            let mut stack = OptionStack::new(HierSpec::resolve(&cfg, 0.95, 0, &task).unwrap(), grid.len());
            let mut ended = Vec::new();
            stack.begin();
            assert_eq!(
                stack.target(grid, None, &Observation::at(start, goal), &mut Prefer(next, Vec::new()), &mut ended),
                next
            );
            stack.moved(0.0);
            // At `next` the high level sends the agent back to the start: allowed, it is a new decision;
            // exploration is offered every valid cell but the two reached ones.
            let mut back = Prefer(start, Vec::new());
            assert_eq!(stack.target(grid, None, &Observation::at(next, goal), &mut back, &mut ended), start);
            assert_eq!(ended.len(), 1, "the first subgoal was reached");
            assert!(!back.1.is_empty() && !back.1.contains(&start) && !back.1.contains(&next));
            stack.moved(0.0);
            // Back at the start, `next` again would repeat the first decision: a loop.
            let again =
                stack.target(grid, None, &Observation::at(start, goal), &mut Prefer(next, Vec::new()), &mut ended);
            assert_eq!(again == next, !mask_repeats, "mask_repeats {mask_repeats}: chose {again}");
        }
        // Without explore_new, exploration is offered every valid cell.
        let cfg =
            HierConfig { levels: Levels::Fixed(2), subgoal_steps: 4, explore_new: false, ..HierConfig::default() };
        let mut stack = OptionStack::new(HierSpec::resolve(&cfg, 0.95, 0, &task).unwrap(), grid.len());
        let mut ended = Vec::new();
        stack.begin();
        stack.target(grid, None, &Observation::at(start, goal), &mut Prefer(next, Vec::new()), &mut ended);
        stack.moved(0.0);
        let mut back = Prefer(start, Vec::new());
        stack.target(grid, None, &Observation::at(next, goal), &mut back, &mut ended);
        assert!(back.1.contains(&start));
    }

    #[test]
    fn adaptive_mode_hands_nearby_goals_down() {
        let task = open_task();
        let grid = &task.terrain.grid;
        let four =
            HierSpec::resolve(&HierConfig { subgoal_steps: 4, ..HierConfig::default() }, 0.95, 0, &task).unwrap();
        assert_eq!(four.levels, 3, "the farthest goal lies 18 moves away: 4² = 16 does not cover it, 4³ does");
        let spec =
            HierSpec::resolve(&HierConfig { subgoal_steps: 5, ..HierConfig::default() }, 0.95, 0, &task).unwrap();
        assert!(spec.adaptive);
        assert_eq!(spec.levels, 2);
        let mut stack = OptionStack::new(spec, grid.len());
        stack.begin();
        let mut ended = Vec::new();
        // (1, 7) lies 3 moves from the start (0, 9), within level 0's reach of 5: handed down.
        let near = Cell::new(1, 7);
        assert_eq!(
            stack.target(grid, None, &Observation::at(task.terrain.start, near), &mut East(1), &mut ended),
            near
        );
        assert!(stack.frames()[0].handed_down);
        // (9, 0) lies 18 moves away: level 1 chooses.
        stack.begin();
        assert_eq!(
            stack.target(grid, None, &Observation::at(task.terrain.start, Cell::new(9, 0)), &mut East(1), &mut ended),
            Cell::new(1, 9)
        );
        assert!(!stack.frames()[0].handed_down);
    }

    #[test]
    fn bad_hierarchies_are_refused() {
        let task = open_task();
        let err = HierSpec::resolve(&HierConfig { levels: Levels::Fixed(0), ..HierConfig::default() }, 0.95, 0, &task);
        assert!(err.unwrap_err().to_string().contains("hier.levels"));
        let cfg = HierConfig { action_space: ActionSpace::Window, window_radius: 10, ..HierConfig::default() };
        let err = HierSpec::resolve(&cfg, 0.95, 0, &task).unwrap_err().to_string();
        assert!(err.contains("larger than the 10×10 map"), "{err}");
        // A map of 300 × 300 cells is too large for a high level over every cell, not for a window.
        let row = ".".repeat(300) + "\n";
        let big = Task::new(
            crate::world::terrain::parse_ascii(&("S".to_string() + &row[1..] + &row.repeat(299)), "big").unwrap(),
        )
        .unwrap();
        let err = HierSpec::resolve(&HierConfig::default(), 0.95, 0, &big).unwrap_err().to_string();
        assert!(err.contains("90000 actions") && err.contains("window"), "{err}");
        let window =
            HierConfig { action_space: ActionSpace::Window, levels: Levels::Fixed(2), ..HierConfig::default() };
        assert_eq!(HierSpec::resolve(&window, 0.95, 0, &big).unwrap().space(1).n_actions(), 289);
        assert!("two".parse::<Levels>().is_err());
        assert_eq!("3".parse::<Levels>().unwrap(), Levels::Fixed(3));
    }
}
