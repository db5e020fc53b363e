//! Greedy policies: what evaluation runs and what a checkpoint holds.

use std::collections::HashSet;

use super::hierarchy::HierSpec;
use super::nn::{Mlp, SingleBuffer, argmax, argmax_masked};
use super::symmetric::{ActionFrame, SymmetricValues};
use crate::world::env::{Action, Env, Observation};
use crate::world::sensing::Knowledge;
use crate::world::{Cell, Move};

/// How a greedy policy turns its networks' values into choices (a map-bound policy: plainly); a policy's
/// `policy.json` records it ([`LocalConfig::acting`](super::LocalConfig::acting) makes it).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Acting {
    /// The layout of local inputs whose values are averaged over the grid's eight symmetries
    /// ([`SymmetricValues`]); `None`: the network's own values.
    pub symmetric: Option<crate::world::sensing::LocalLayout>,
    /// Whether a flat policy leaves out the moves already taken from the rover's cell in the episode
    /// ([`RepeatMask`]; a hierarchy's high levels mask their subgoals by `hier.mask_repeats`, and its low
    /// level, which heads for subgoals, does not mask).
    pub mask_repeats: bool,
}

impl Acting {
    /// The network's values, argmax, every move open.
    pub const PLAIN: Acting = Acting { symmetric: None, mask_repeats: false };

    /// The symmetrised values of each level of `spec` (level 0 first); `None` for a level acting on its
    /// network's own values (every level without [`Acting::symmetric`], and a high level whose subgoals
    /// are map cells, which have no frame to turn).
    pub fn levels(self, spec: &HierSpec) -> Vec<Option<SymmetricValues>> {
        let Some(window) = self.symmetric else { return vec![None; spec.levels] };
        let high = spec.spaces.iter().map(|s| ActionFrame::of_space(s).map(|f| SymmetricValues::new(window, f)));
        std::iter::once(Some(SymmetricValues::new(window, ActionFrame::Moves))).chain(high).collect()
    }
}

/// How a subgoal ended, as the policy that chose it judges.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SubgoalEnd {
    /// Achieved ([`SubgoalSpace::achieved`](crate::agent::hierarchy::SubgoalSpace::achieved)).
    Achieved,
    /// Given up: out of moves, a loop, seen blocked.
    Missed,
    /// Left for another subgoal its level valued more ([`HierSpec::interrupt`]).
    Interrupted,
}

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
    /// The subgoal level `level` chose and the agent is under after the last action; `None` for a
    /// flat policy. (Read at every move of an evaluation, so without building [`Policy::subgoals`].)
    fn subgoal(&self, level: usize) -> Option<crate::world::Cell> {
        self.subgoals().into_iter().find(|&(l, _)| l == level).map(|(_, c)| c)
    }
    /// How the subgoal of level `level` that ended at the last action ended; `None` when none of its
    /// ended then (or for a flat policy).
    fn subgoal_ended(&self, _level: usize) -> Option<SubgoalEnd> {
        None
    }
    /// A planner's current plan from the agent's cell to the goal, after the last action; empty for a
    /// learned policy.
    fn plan(&self) -> Vec<crate::world::Cell> {
        Vec::new()
    }
}

/// The moves a policy took from each cell in the episode, and the choice that leaves them out
/// ([`Acting::mask_repeats`]).
#[derive(Clone, Debug, Default)]
pub struct RepeatMask {
    taken: HashSet<(Cell, Action)>,
    valid: Vec<bool>,
}

impl RepeatMask {
    /// The move for `obs` by the values `q`: the best neither taken from the rover's cell in the
    /// episode nor into a cell its window shows blocked, else the best not into a seen rock, else the
    /// best. A greedy policy whose window barely changes between two cells would otherwise send the
    /// rover back and forth between them; a move taken again from a cell leads where it has been.
    pub fn choose(&mut self, obs: &Observation, q: &[f32]) -> Action {
        self.choose_avoiding(obs, q, &[])
    }

    /// [`RepeatMask::choose`], preferring above all the moves the first of `avoid` does not mark (in
    /// [`Move`] order), then those the second does not, and so on: the best of those neither taken
    /// from the rover's cell nor into a seen rock, from the first tier that holds one.
    pub fn choose_avoiding(&mut self, obs: &Observation, q: &[f32], avoid: &[[bool; 4]]) -> Action {
        let at = obs.agent;
        let open = open_moves(obs);
        let fresh = |a: usize| open[a] && !self.taken.contains(&(at, a));
        let tier = avoid.iter().find(|tier| (0..q.len()).any(|a| fresh(a) && !tier[a]));
        self.valid.clear();
        self.valid.extend((0..q.len()).map(|a| fresh(a) && !tier.is_some_and(|t| t[a])));
        if !self.valid.contains(&true) {
            self.valid.iter_mut().enumerate().for_each(|(a, v)| *v = open[a]);
        }
        let a = if self.valid.contains(&true) { argmax_masked(q, &self.valid) } else { argmax(q) };
        self.taken.insert((at, a));
        a
    }

    /// Forgets the episode.
    pub fn clear(&mut self) {
        self.taken.clear();
    }
}

/// Which of the four moves (in [`Move`] order) lead into a cell the observation's window does not show
/// blocked; all of them without a window.
pub fn open_moves(obs: &Observation) -> [bool; 4] {
    Move::ALL.map(|m| {
        let (dx, dy) = m.delta();
        obs.view.radius() == 0 || obs.view.at(dx, dy) != Knowledge::Blocked
    })
}

/// The greedy policy of a Q-network: argmax over its outputs.
#[derive(Clone, Debug)]
pub struct QPolicy {
    net: Mlp,
    buf: SingleBuffer,
    input: Vec<f32>,
    symmetric: Option<SymmetricValues>,
    repeats: Option<RepeatMask>,
}

impl QPolicy {
    /// The greedy policy of `net`.
    pub fn new(net: Mlp) -> Self {
        let buf = net.single_buffer();
        let input = vec![0.0; net.n_inputs()];
        Self { net, buf, input, symmetric: None, repeats: None }
    }

    /// The same policy acting as `acting` says.
    pub fn acting(mut self, acting: Acting) -> Self {
        self.symmetric = acting.symmetric.map(|w| SymmetricValues::new(w, ActionFrame::Moves));
        self.repeats = acting.mask_repeats.then(RepeatMask::default);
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
        let Some(mut repeats) = self.repeats.take() else { return argmax(self.q_values(env, obs)) };
        let a = repeats.choose(obs, self.q_values(env, obs));
        self.repeats = Some(repeats);
        a
    }

    fn reset(&mut self) {
        if let Some(r) = &mut self.repeats {
            r.clear();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn map_subgoals_are_not_turned() {
        let local = Acting { symmetric: Some(crate::world::sensing::LocalLayout::window(4)), mask_repeats: true };
        let map = HierSpec {
            levels: 2,
            spaces: vec![crate::agent::hierarchy::SubgoalSpace::Map { width: 5, height: 5 }],
            ..HierSpec::flat()
        };
        let levels = local.levels(&map);
        assert!(levels[0].is_some() && levels[1].is_none(), "map subgoals have no frame to turn");
    }

    /// The repeat rule's tiers: first the moves neither avoided, taken from the cell nor into a seen
    /// rock, then those neither taken nor into a rock, then those not into a rock.
    #[test]
    fn the_repeat_rule_prefers_moves_not_avoided_then_not_taken_then_open() {
        use crate::world::sensing::{Belief, LocalLayout, View};
        let mut belief = Belief::new(5, 5);
        let at = Cell::new(2, 2);
        belief.mark(Cell::new(2, 3), Knowledge::Blocked); // up
        let obs =
            Observation { agent: at, goal: Cell::new(4, 4), view: View::capture(&belief, at, LocalLayout::window(2)) };
        let q = [0.9, 0.5, 0.3, 0.1]; // up, down, left, right (`Move` order), up the best
        assert_eq!(Move::ALL.map(|m| m.delta()), [(0, 1), (0, -1), (-1, 0), (1, 0)]);
        let mut r = RepeatMask::default();
        assert_eq!(r.choose(&obs, &q), 1, "up is a seen rock: down, the best open move");
        // Down and left avoided: right, though lower valued and open.
        assert_eq!(r.choose_avoiding(&obs, &q, &[[false, true, true, false]]), 3);
        // Right and down now taken from this cell, left avoided: none is fresh and not avoided, so
        // the fresh one, left.
        assert_eq!(r.choose_avoiding(&obs, &q, &[[false, false, true, false]]), 2);
        // Every open move taken: the best open one, down, whatever is avoided.
        assert_eq!(r.choose_avoiding(&obs, &q, &[[true, true, true, true]]), 1);
        // Tiers, from a fresh start: the first tier (down and right avoided) leaves left; one that
        // avoids every open move leaves nothing, so the second (down and left avoided) leaves right.
        let mut r = RepeatMask::default();
        let second = [false, true, true, false];
        assert_eq!(r.choose_avoiding(&obs, &q, &[[false, true, false, true], second]), 2);
        let mut r = RepeatMask::default();
        assert_eq!(r.choose_avoiding(&obs, &q, &[[false, true, true, true], second]), 3);
    }
}
