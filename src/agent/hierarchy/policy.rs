//! Acting greedily with a hierarchy's networks.

use super::config::NoBacktrack;
use super::options::{Chooser, EndedOption, Frame, OptionStack};
use super::spec::HierSpec;
use super::subgoal::SubgoalSpace;
use crate::agent::nn::{Mlp, SingleBuffer, argmax, argmax_masked};
use crate::agent::symmetric::SymmetricValues;
use crate::agent::{Acting, Policy, QPolicy, RepeatMask, SubgoalEnd, WallFollow, open_moves};
use crate::world::Cell;
use crate::world::env::{Action, Env, Observation};

/// The greedy policy of a hierarchy: every level argmax over its valid actions.
#[derive(Clone, Debug)]
pub struct HierPolicy {
    nets: Vec<Mlp>,
    bufs: Vec<SingleBuffer>,
    input: Vec<f32>,
    symmetric: Vec<Option<SymmetricValues>>,
    stack: OptionStack,
    ended: Vec<EndedOption>,
    started: bool,
    repeats: Option<RepeatMask>,
    walls: WallFollow,
}

impl HierPolicy {
    /// The policy of `nets` (level 0 first) under `spec`; `cells` is the map's cell count.
    pub fn new(spec: HierSpec, nets: Vec<Mlp>, cells: usize) -> Self {
        assert_eq!(nets.len(), spec.levels, "one network per level");
        let bufs = nets.iter().map(Mlp::single_buffer).collect();
        let input = vec![0.0; nets[0].n_inputs()];
        let symmetric = vec![None; spec.levels];
        let stack = OptionStack::new(spec, cells);
        let walls = WallFollow::default();
        Self { nets, bufs, input, symmetric, stack, ended: Vec::new(), started: false, repeats: None, walls }
    }

    /// The same policy acting as `acting` says at every level it can ([`Acting::levels`]).
    pub fn acting(mut self, acting: Acting) -> Self {
        self.symmetric = acting.levels(self.stack.spec());
        self.repeats = (acting.mask_repeats && self.far()).then(RepeatMask::default);
        self
    }

    /// Whether a level names far subgoals (the rings' blocks).
    fn far(&self) -> bool {
        self.stack.spec().spaces.iter().any(|s| matches!(s, SubgoalSpace::Rings { .. }))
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
    symmetric: &'a mut [Option<SymmetricValues>],
    env: &'a dyn Env,
}

impl Greedy<'_> {
    /// The values level `level` acts on for `obs`.
    fn q_values(&mut self, level: usize, obs: &Observation) -> &[f32] {
        self.env.encode(obs, self.input);
        match &mut self.symmetric[level] {
            Some(s) => s.q_values(&self.nets[level], &mut self.bufs[level], self.input),
            None => self.nets[level].forward_one(self.input, &mut self.bufs[level]),
        }
    }
}

impl Chooser for Greedy<'_> {
    fn choose(&mut self, level: usize, obs: &Observation, valid: &[bool], _fresh: &[bool]) -> usize {
        argmax_masked(self.q_values(level, obs), valid)
    }

    fn low_value(&mut self, obs: &Observation) -> f32 {
        let q = self.q_values(0, obs);
        q[argmax(q)]
    }

    fn values(&mut self, level: usize, obs: &Observation) -> Option<&[f32]> {
        Some(self.q_values(level, obs))
    }
}

impl Policy for HierPolicy {
    fn subgoals(&self) -> Vec<(usize, Cell)> {
        self.frames().iter().map(|f| (f.level, f.subgoal)).collect()
    }

    fn subgoal(&self, level: usize) -> Option<Cell> {
        self.frames().iter().find(|f| f.level == level).map(|f| f.subgoal)
    }

    fn subgoal_ended(&self, level: usize) -> Option<SubgoalEnd> {
        let e = self.ended.iter().find(|e| e.frame.level == level)?;
        Some(if e.interrupted {
            SubgoalEnd::Interrupted
        } else if e.achieved(self.stack.spec()) {
            SubgoalEnd::Achieved
        } else {
            SubgoalEnd::Missed
        })
    }

    fn reset(&mut self) {
        self.stack.begin();
        self.started = false;
        self.walls.clear();
        if let Some(r) = self.repeats.as_mut() {
            r.clear();
        }
    }

    fn act(&mut self, env: &dyn Env, obs: &Observation) -> Action {
        if self.started {
            self.stack.moved(0.0);
        }
        self.started = true;
        self.ended.clear();
        let grid = &env.task().terrain.grid;
        let size = (grid.width(), grid.height());
        if self.stack.spec().on_view && self.stack.spec().spaces.first().is_some_and(|s| s.map_size() != size) {
            // A policy of window subgoals on a map of another size than it trained on: the same actions,
            // named on this map.
            let mut spec = self.stack.spec().clone();
            spec.spaces.iter_mut().for_each(|s| *s = s.on_map(size.0, size.1));
            self.stack = OptionStack::new(spec, grid.len());
            self.stack.begin();
        }
        let far = self.far();
        let mut greedy = Greedy {
            nets: &self.nets,
            bufs: &mut self.bufs,
            input: &mut self.input,
            symmetric: &mut self.symmetric,
            env,
        };
        let target = self.stack.target(grid, env.belief(), obs, &mut greedy, &mut self.ended);
        let q = greedy.q_values(0, &obs.with_goal(target));
        if far && obs.view.radius() > 0 {
            // Heading for a subgoal beyond its window, the low level's values can point into a rock
            // it sees, or back and forth between two cells whose views barely differ (as a belief
            // built by rays can leave them): it takes the flat policies' move (`Acting::mask_repeats`),
            // the best neither taken from this cell in the episode nor into a seen rock, else the best
            // into a cell its window does not show blocked. Under a far subgoal with
            // `hier.no_backtrack`, a move back onto a cell stood on under it (or in the episode) comes
            // after every other open move not taken from this cell: at a wall longer than the window
            // the values turn the rover back along it, which ends the option as a loop, where going on
            // finds the wall's end. With `hier.follow_walls` a move that leaves the rock the rover is
            // beside before it has come round comes later still (`WallFollow`): descending on the
            // distance, the values would sweep the ground before a long wall instead of following it.
            let under_far = self.stack.frames().last().is_some_and(|f| f.far);
            let backtracks = if under_far { backtracks(&self.stack, grid, obs) } else { [false; 4] };
            let leaving = if under_far && self.stack.spec().follow_walls {
                self.walls.leaving(obs, grid)
            } else {
                self.walls.clear();
                [false; 4]
            };
            let first = std::array::from_fn(|a| backtracks[a] || leaving[a]);
            if let Some(r) = self.repeats.as_mut() {
                return r.choose_avoiding(obs, q, &[first, backtracks]);
            }
            let open = open_moves(obs);
            for tier in [first, backtracks] {
                let ahead = std::array::from_fn::<bool, 4, _>(|a| open[a] && !tier[a]);
                if ahead.contains(&true) {
                    return argmax_masked(q, &ahead);
                }
            }
            if open.contains(&true) {
                return argmax_masked(q, &open);
            }
        }
        argmax(q)
    }
}

/// Which moves (in [`Move`](crate::world::Move) order) would step back onto a cell the rule keeps the
/// low level off under the far subgoal under way ([`HierSpec::no_backtrack`]); none without the rule.
fn backtracks(stack: &OptionStack, grid: &crate::world::Grid, obs: &Observation) -> [bool; 4] {
    let rule = stack.spec().no_backtrack;
    let in_episode = rule == NoBacktrack::Episode;
    crate::world::Move::ALL
        .map(|m| !rule.is_off() && grid.neighbour(obs.agent, m).is_some_and(|c| stack.stood_on(grid, c, in_episode)))
}

/// The greedy policy of the networks of every level (`high`: level 1 first) under `spec`, acting as
/// `acting` says: a [`QPolicy`] for one level, a [`HierPolicy`] for more.
pub fn greedy_policy(spec: &HierSpec, low: &Mlp, high: &[Mlp], cells: usize, acting: Acting) -> Box<dyn Policy> {
    if spec.levels == 1 {
        return Box::new(QPolicy::new(low.clone()).acting(acting));
    }
    let nets = std::iter::once(low).chain(high).cloned().collect();
    Box::new(HierPolicy::new(spec.clone(), nets, cells).acting(acting))
}
