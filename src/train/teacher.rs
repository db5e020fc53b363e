//! The belief planner as the moves' teacher, in training alone (`dqn.teacher`): which moves start a
//! shortest way from the rover's cell to the low level's goal over the belief of that moment, unknown
//! cells free as D* Lite reads them. The labels go with the stored move into the margin loss of
//! [`Dqn::learn`](crate::agent::Dqn::learn); acting reads the Q-network alone, and nothing searches the
//! belief once training is over.

use std::collections::VecDeque;

use crate::world::sensing::{Belief, Knowledge};
use crate::world::{Cell, Grid, Move};

/// Breadth-first search over the belief from the goal, its buffers kept from one call to the next. It
/// runs at every move of training, so it neither allocates (the world's `Grid::distances_from` builds a
/// fresh field over the whole map, and the belief is no `Grid`) nor searches past the rover's cell.
#[derive(Clone, Debug, Default)]
pub(super) struct Teacher {
    /// Cells from the goal, valid where `seen` holds this call's stamp.
    dist: Vec<u32>,
    seen: Vec<u32>,
    stamp: u32,
    queue: VecDeque<usize>,
}

impl Teacher {
    /// The moves (bit `a` for [`Move`] `a`) from `agent` onto a cell one step nearer `goal` over
    /// `belief`'s cells not seen blocked; 0 when the goal is the rover's own cell, seen blocked, or not
    /// joined to the rover over such cells.
    pub(super) fn labels(&mut self, belief: &Belief, agent: Cell, goal: Cell) -> u8 {
        let (w, h) = (belief.width(), belief.height());
        self.labels_by(w, h, |x, y| belief.at(x, y) == Knowledge::Blocked, agent, goal)
    }

    /// [`labels`](Self::labels) over what a window of `radius` cells round the rover shows of the
    /// belief: beyond it every cell unknown (so free) but off the map. Where these equal the labels over
    /// the whole belief, the window alone settles which moves start a shortest way.
    pub(super) fn labels_in_window(&mut self, belief: &Belief, agent: Cell, goal: Cell, radius: u16) -> u8 {
        let (w, h) = (belief.width(), belief.height());
        let (ax, ay, r) = (agent.x as i32, agent.y as i32, radius as i32);
        let blocked = |x: i32, y: i32| match (x - ax).abs().max((y - ay).abs()) <= r {
            true => belief.at(x, y) == Knowledge::Blocked,
            false => x < 0 || y < 0 || x >= w as i32 || y >= h as i32,
        };
        self.labels_by(w, h, blocked, agent, goal)
    }

    /// [`labels`](Self::labels) over the field's true map: the moves of a shortest way the rover could
    /// not know, taught as what the ground it has seen tends to hide.
    pub(super) fn labels_on_map(&mut self, grid: &Grid, agent: Cell, goal: Cell) -> u8 {
        let blocked = |x: i32, y: i32| x < 0 || y < 0 || grid.is_blocked(Cell::new(x as u16, y as u16));
        self.labels_by(grid.width(), grid.height(), blocked, agent, goal)
    }

    /// The labels over a `w × h` map whose cell `(x, y)` is impassable where `blocked` says so (off
    /// the map included).
    fn labels_by(&mut self, w: u16, h: u16, blocked: impl Fn(i32, i32) -> bool, agent: Cell, goal: Cell) -> u8 {
        let (w, h) = (w as usize, h as usize);
        let cell_blocked = |c: Cell| blocked(c.x as i32, c.y as i32);
        if agent == goal || cell_blocked(goal) || cell_blocked(agent) {
            return 0;
        }
        if self.seen.len() != w * h {
            self.seen = vec![0; w * h];
            self.dist = vec![0; w * h];
            self.stamp = 0;
        }
        self.stamp = self.stamp.wrapping_add(1);
        if self.stamp == 0 {
            self.seen.fill(0);
            self.stamp = 1;
        }
        let index = |c: Cell| c.y as usize * w + c.x as usize;
        let (start, target) = (index(goal), index(agent));
        self.queue.clear();
        self.queue.push_back(start);
        self.seen[start] = self.stamp;
        self.dist[start] = 0;
        // Every cell one step nearer the goal than the rover is settled before the rover's cell comes off
        // the queue, so the search stops there.
        while let Some(i) = self.queue.pop_front() {
            if i == target {
                break;
            }
            let (x, y) = ((i % w) as i32, (i / w) as i32);
            for m in Move::ALL {
                let (dx, dy) = m.delta();
                let (nx, ny) = (x + dx, y + dy);
                if blocked(nx, ny) {
                    continue;
                }
                let j = ny as usize * w + nx as usize;
                if self.seen[j] != self.stamp {
                    self.seen[j] = self.stamp;
                    self.dist[j] = self.dist[i] + 1;
                    self.queue.push_back(j);
                }
            }
        }
        if self.seen[target] != self.stamp {
            return 0;
        }
        let d = self.dist[target];
        let mut labels = 0u8;
        for (a, m) in Move::ALL.iter().enumerate() {
            let (dx, dy) = m.delta();
            let (nx, ny) = (agent.x as i32 + dx, agent.y as i32 + dy);
            if blocked(nx, ny) {
                continue;
            }
            let j = ny as usize * w + nx as usize;
            if self.seen[j] == self.stamp && self.dist[j] + 1 == d {
                labels |= 1 << a;
            }
        }
        labels
    }
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;

    /// A belief drawn as rows, top (highest y) first: '#' seen blocked, '.' seen free, '?' unknown.
    pub(crate) fn belief(rows: &[&str]) -> Belief {
        let (w, h) = (rows[0].len() as u16, rows.len() as u16);
        let mut b = Belief::new(w, h);
        for (r, row) in rows.iter().enumerate() {
            for (x, ch) in row.chars().enumerate() {
                let c = Cell::new(x as u16, h - 1 - r as u16);
                match ch {
                    '#' => b.mark(c, Knowledge::Blocked),
                    '.' => b.mark(c, Knowledge::Free),
                    _ => {}
                }
            }
        }
        b
    }

    const UP: u8 = 1 << 0;
    const DOWN: u8 = 1 << 1;
    const LEFT: u8 = 1 << 2;
    const RIGHT: u8 = 1 << 3;

    #[test]
    fn labels_every_move_that_starts_a_shortest_way() {
        let open = belief(&[".....", ".....", ".....", ".....", "....."]);
        let mut t = Teacher::default();
        assert_eq!(t.labels(&open, Cell::new(0, 0), Cell::new(4, 4)), UP | RIGHT);
        assert_eq!(t.labels(&open, Cell::new(2, 2), Cell::new(2, 0)), DOWN);
        assert_eq!(t.labels(&open, Cell::new(4, 2), Cell::new(0, 2)), LEFT);
        assert_eq!(t.labels(&open, Cell::new(2, 2), Cell::new(2, 2)), 0, "at the goal");
    }

    #[test]
    fn goes_round_what_was_seen_blocked_and_through_the_unknown() {
        // A wall seen between the rover (bottom left) and the goal (top left), open at the right end.
        let wall = belief(&["....", "###.", "...."]);
        let mut t = Teacher::default();
        assert_eq!(t.labels(&wall, Cell::new(0, 0), Cell::new(0, 2)), RIGHT);
        // The same wall unseen: straight up through the unknown, as D* Lite reads it.
        let unseen = belief(&["....", "???.", "...."]);
        assert_eq!(t.labels(&unseen, Cell::new(0, 0), Cell::new(0, 2)), UP);
    }

    #[test]
    fn no_labels_where_the_belief_gives_no_way() {
        let mut t = Teacher::default();
        let closed = belief(&["....", "####", "...."]);
        assert_eq!(t.labels(&closed, Cell::new(0, 0), Cell::new(0, 2)), 0, "walled off");
        let on_rock = belief(&["#...", "....", "...."]);
        assert_eq!(t.labels(&on_rock, Cell::new(0, 0), Cell::new(0, 2)), 0, "goal seen blocked");
        // The buffers carry over: a later call on an open belief labels again.
        let open = belief(&["....", "....", "...."]);
        assert_eq!(t.labels(&open, Cell::new(0, 0), Cell::new(0, 2)), UP);
    }

    #[test]
    fn the_true_map_labels_the_way_the_belief_does_not_know() {
        // The wall of the test above, in the true map; the rover has sensed none of it.
        let blocked = [false, false, false, false, true, true, true, false, false, false, false, false];
        let grid = Grid::new(4, 3, blocked.to_vec());
        let mut t = Teacher::default();
        assert_eq!(t.labels_on_map(&grid, Cell::new(0, 0), Cell::new(0, 2)), RIGHT);
        assert_eq!(t.labels(&Belief::new(4, 3), Cell::new(0, 0), Cell::new(0, 2)), UP);
        assert_eq!(t.labels_on_map(&grid, Cell::new(0, 0), Cell::new(1, 1)), 0, "goal on rock");
    }
}
