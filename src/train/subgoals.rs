//! What a hierarchy's subgoals did in greedy episodes: how many level 1 chose, how many the rover
//! reached, how many lay beyond its window, and how many moves went to the ones it missed.
//!
//! Read from the policy's [`subgoal`](crate::agent::Policy::subgoal) of level 1 after every move, so any
//! policy is tallied the same way; a flat policy or a planner names none and tallies nothing. A subgoal starts
//! when level 1's cell changes and ends at the next change or at the episode's end; it was reached when
//! the rover stands on it then. One chosen again straight after it ended counts once. A subgoal given
//! up with the rover back on a cell it had stood on under it (its start included) was missed on a
//! return: the low level turned back, which a hierarchy ends as a loop. A policy that says how its
//! subgoals ended ([`Policy::subgoal_ended`](crate::agent::Policy::subgoal_ended)) is believed: a far
//! subgoal achieved in its block counts as reached, and one its level interrupted as neither reached nor
//! missed.

use serde::{Deserialize, Serialize};

use crate::agent::SubgoalEnd;
use crate::world::Cell;

/// One episode's subgoals of level 1.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct SubgoalCounts {
    /// Subgoals chosen.
    pub chosen: u32,
    /// Of those, the ones the rover reached.
    pub reached: u32,
    /// Subgoals beyond the window when chosen (more than the window's radius away along an axis).
    pub far: u32,
    /// Of those, the ones the rover reached.
    pub far_reached: u32,
    /// Subgoals their level left for another it valued more (acting with `hier.interrupt`; absent in
    /// reports written before: 0). Neither reached nor missed.
    #[serde(default)]
    pub interrupted: u32,
    /// Moves made towards subgoals the rover then missed.
    pub missed_moves: u32,
    /// Subgoals given up (a new one chosen) with the rover back on a cell it had stood on under them
    /// (absent in reports written before it was counted: 0).
    #[serde(default)]
    pub missed_on_return: u32,
}

impl SubgoalCounts {
    /// Whether no subgoal was chosen (a flat policy's or a planner's episode).
    pub fn is_empty(&self) -> bool {
        self.chosen == 0
    }

    fn add(&mut self, o: &SubgoalCounts) {
        self.chosen += o.chosen;
        self.reached += o.reached;
        self.far += o.far;
        self.far_reached += o.far_reached;
        self.interrupted += o.interrupted;
        self.missed_moves += o.missed_moves;
        self.missed_on_return += o.missed_on_return;
    }
}

/// Level 1's subgoals over many episodes, as shares (0–1).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SubgoalStats {
    /// Subgoals chosen per episode.
    pub per_episode: f64,
    /// Share of the subgoals the rover reached.
    pub reached: f64,
    /// Share of the subgoals beyond the window.
    pub far: f64,
    /// Share of the far subgoals the rover reached.
    pub far_reached: f64,
    /// Share of the subgoals their level interrupted (absent in reports written before: 0).
    #[serde(default)]
    pub interrupted: f64,
    /// Share of all moves made towards subgoals the rover then missed.
    pub missed_moves: f64,
    /// Share of the missed subgoals given up with the rover back on a cell it had stood on under them
    /// (absent in reports written before it was counted: 0).
    #[serde(default)]
    pub missed_on_return: f64,
}

impl SubgoalStats {
    /// The shares over `episodes` (their subgoal counts and moves); `None` when none chose a subgoal.
    pub fn of(episodes: impl IntoIterator<Item = (SubgoalCounts, u32)>) -> Option<Self> {
        let (mut sum, mut moves, mut n) = (SubgoalCounts::default(), 0u64, 0u64);
        for (c, m) in episodes {
            sum.add(&c);
            moves += m as u64;
            n += 1;
        }
        let share = |a: u32, b: u32| if b == 0 { 0.0 } else { a as f64 / b as f64 };
        (!sum.is_empty()).then(|| Self {
            per_episode: sum.chosen as f64 / n as f64,
            reached: share(sum.reached, sum.chosen),
            far: share(sum.far, sum.chosen),
            far_reached: share(sum.far_reached, sum.far),
            interrupted: share(sum.interrupted, sum.chosen),
            missed_moves: if moves == 0 { 0.0 } else { sum.missed_moves as f64 / moves as f64 },
            missed_on_return: share(sum.missed_on_return, sum.chosen - sum.reached - sum.interrupted),
        })
    }
}

/// Counts one episode's subgoals of level 1, move by move.
#[derive(Clone, Debug)]
pub(crate) struct SubgoalTally {
    window: Option<u16>,
    current: Option<Under>,
    /// The cells the rover stood on under the current subgoal, its start first.
    stood: Vec<Cell>,
    counts: SubgoalCounts,
}

/// The subgoal under way: its cell, whether it lay beyond the window, and the moves made towards it.
#[derive(Clone, Copy, Debug)]
struct Under {
    cell: Cell,
    far: bool,
    moves: u32,
}

impl SubgoalTally {
    /// A tally for a rover whose window has radius `window` (`None`: no window, nothing is far).
    pub(crate) fn new(window: Option<u16>) -> Self {
        Self { window, current: None, stood: Vec::new(), counts: SubgoalCounts::default() }
    }

    /// A move chosen at `agent` under level 1's subgoal `subgoal` (`None`: no hierarchy); `ended`: how
    /// the subgoal before it ended there (`None`: none ended, or the policy does not say, and a
    /// subgoal counts as reached on its cell).
    pub(crate) fn moved(&mut self, agent: Cell, subgoal: Option<Cell>, ended: Option<SubgoalEnd>) {
        let Some(cell) = subgoal else {
            self.close(agent, false, None);
            return;
        };
        if ended.is_some() || self.current.is_none_or(|u| u.cell != cell) {
            self.close(agent, true, ended);
            let far = self.window.is_some_and(|w| cell.chebyshev(agent) > w);
            self.current = Some(Under { cell, far, moves: 0 });
            self.counts.chosen += 1;
            self.counts.far += far as u32;
        }
        if let Some(u) = self.current.as_mut() {
            u.moves += 1;
            self.stood.push(agent);
        }
    }

    /// The episode ended with the rover at `agent`: its counts, the tally cleared for the next.
    pub(crate) fn finish(&mut self, agent: Cell) -> SubgoalCounts {
        self.close(agent, false, None);
        std::mem::take(&mut self.counts)
    }

    /// Ends the current subgoal with the rover at `agent`; `given_up`: a new subgoal follows (not the
    /// episode's end, which no return explains); `end`: as the policy judged it, if it said.
    fn close(&mut self, agent: Cell, given_up: bool, end: Option<SubgoalEnd>) {
        if let Some(u) = self.current.take() {
            if end == Some(SubgoalEnd::Interrupted) {
                self.counts.interrupted += 1;
                self.stood.clear();
                return;
            }
            let reached = end.map_or(u.cell == agent, |e| e == SubgoalEnd::Achieved);
            self.counts.reached += reached as u32;
            self.counts.far_reached += (reached && u.far) as u32;
            if !reached {
                self.counts.missed_moves += u.moves;
                self.counts.missed_on_return += (given_up && self.stood.contains(&agent)) as u32;
            }
        }
        self.stood.clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_tally_counts_reached_missed_and_far_subgoals() {
        let c = Cell::new;
        let mut t = SubgoalTally::new(Some(4));
        // Towards (2, 0), reached after two moves.
        t.moved(c(0, 0), Some(c(2, 0)), None);
        t.moved(c(1, 0), Some(c(2, 0)), None);
        // Towards (9, 0), beyond the window, missed after three moves (the subgoal changes at (4, 1)).
        t.moved(c(2, 0), Some(c(9, 0)), None);
        t.moved(c(3, 0), Some(c(9, 0)), None);
        t.moved(c(3, 1), Some(c(9, 0)), None);
        // Towards (4, 3): the episode ends at (4, 2), short of it.
        t.moved(c(4, 1), Some(c(4, 3)), None);
        let counts = t.finish(c(4, 2));
        let expected = SubgoalCounts {
            chosen: 3,
            reached: 1,
            far: 1,
            far_reached: 0,
            interrupted: 0,
            missed_moves: 4,
            missed_on_return: 0,
        };
        assert_eq!(counts, expected);
        assert_eq!(t.finish(c(0, 0)), SubgoalCounts::default(), "finish clears the tally");
        // A far subgoal reached.
        t.moved(c(0, 0), Some(c(5, 0)), None);
        let far = t.finish(c(5, 0));
        assert_eq!((far.chosen, far.reached, far.far, far.far_reached), (1, 1, 1, 1));
        // Towards (9, 9): out and back to (1, 0), where another is chosen: missed on a return. Then
        // towards (0, 9), given up at a cell not stood on under it, and last towards (5, 5), whose
        // episode ends back on a cell stood on under it: the end, not a return.
        for at in [c(0, 0), c(1, 0), c(2, 0)] {
            t.moved(at, Some(c(9, 9)), None);
        }
        t.moved(c(1, 0), Some(c(0, 9)), None);
        t.moved(c(1, 1), Some(c(5, 5)), None);
        t.moved(c(2, 1), Some(c(5, 5)), None);
        let back = t.finish(c(1, 1));
        assert_eq!((back.chosen, back.reached, back.missed_on_return, back.missed_moves), (3, 0, 1, 6));
        // Towards (9, 0), achieved in its block at (8, 0) as the policy says, though not on its cell;
        // then one it says was missed, though chosen again on the same cell.
        t.moved(c(4, 0), Some(c(9, 0)), None);
        t.moved(c(8, 0), Some(c(9, 9)), Some(SubgoalEnd::Achieved));
        t.moved(c(8, 1), Some(c(9, 9)), None);
        t.moved(c(8, 2), Some(c(9, 9)), Some(SubgoalEnd::Missed));
        let block = t.finish(c(8, 3));
        assert_eq!((block.chosen, block.reached, block.far, block.far_reached), (3, 1, 3, 1));
        // One left for another: neither reached nor missed, its moves not counted as missed ones.
        t.moved(c(0, 0), Some(c(3, 0)), None);
        t.moved(c(1, 0), Some(c(1, 3)), Some(SubgoalEnd::Interrupted));
        let left = t.finish(c(1, 3));
        assert_eq!((left.chosen, left.reached, left.interrupted, left.missed_moves), (2, 1, 1, 0));
    }

    #[test]
    fn no_window_means_nothing_is_far_and_no_subgoals_tally_nothing() {
        let c = Cell::new;
        let mut t = SubgoalTally::new(None);
        t.moved(c(0, 0), Some(c(20, 0)), None);
        assert_eq!(t.finish(c(20, 0)).far, 0);
        t.moved(c(0, 0), None, None);
        assert!(t.finish(c(1, 0)).is_empty());
        assert_eq!(SubgoalStats::of([(SubgoalCounts::default(), 10)]), None);
    }

    #[test]
    fn stats_pool_the_episodes_counts() {
        let a = SubgoalCounts {
            chosen: 4,
            reached: 1,
            far: 2,
            far_reached: 1,
            interrupted: 1,
            missed_moves: 5,
            missed_on_return: 1,
        };
        let b = SubgoalCounts {
            chosen: 1,
            reached: 1,
            far: 0,
            far_reached: 0,
            interrupted: 0,
            missed_moves: 0,
            missed_on_return: 0,
        };
        let s = SubgoalStats::of([(a, 10), (b, 10)]).expect("subgoals were chosen");
        let expected = SubgoalStats {
            per_episode: 2.5,
            reached: 0.4,
            far: 0.4,
            far_reached: 0.5,
            interrupted: 0.2,
            missed_moves: 0.25,
            missed_on_return: 0.5,
        };
        assert_eq!(s, expected);
        // A report written before the returns were counted still reads.
        let old: SubgoalStats =
            serde_json::from_str(r#"{"per_episode":1,"reached":1,"far":0,"far_reached":0,"missed_moves":0}"#).unwrap();
        assert_eq!((old.missed_on_return, old.interrupted), (0.0, 0.0));
    }
}
