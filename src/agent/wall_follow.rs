//! Keeping to a wall: a mask of the moves that would leave a rock the rover is skirting before it has
//! come round it (`hier.follow_walls`; acting only).
//!
//! Heading for a cell beyond its window, a greedy low level acts as a descent on the distance to it:
//! stopped by a wall across the way, it sweeps the ground before the wall in the order of that distance
//! (under the step-back rule, cell by cell, every one new) and fills the whole pocket before it reaches
//! the wall's end. A rover that keeps to the wall instead reaches its end along it. So, after the
//! boundary-following planners of the Bug family, while the rover is beside a rock it sees (one of the
//! eight cells round it on the map and blocked in its window), a move onto a cell beside no seen rock
//! leaves the wall, and it may leave only by a move towards the goal from no farther from the goal than
//! where it met the wall. The map's edge is no rock: there is no coming round it, and a rover kept to it
//! would follow it away from the goal to the next corner. The networks still choose every move among
//! those the mask leaves: which way along the wall, and where to leave it. Nothing searches the belief
//! map: the mask reads the window's nine cells round each move and remembers one distance.

use crate::world::env::Observation;
use crate::world::sensing::Knowledge;
use crate::world::{Grid, Move};

/// The rover's distance to the goal where it met the wall it is beside, and the mask it gives.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct WallFollow {
    /// Manhattan distance to the goal where the rover came beside the wall; `None` off a wall.
    met_at: Option<u32>,
}

impl WallFollow {
    /// Which moves (in [`Move`] order) would leave the wall the rover of `obs` is beside on `grid`
    /// without bringing it closer to `obs.goal` from no farther than where it met the wall; none off a
    /// wall or without a window. Call it once per move: it notes where the rover meets a wall and
    /// forgets it once the rover is off one.
    pub fn leaving(&mut self, obs: &Observation, grid: &Grid) -> [bool; 4] {
        let view = &obs.view;
        let (ax, ay) = (obs.agent.x as i32, obs.agent.y as i32);
        let (w, h) = (grid.width() as i32, grid.height() as i32);
        // Off the map counts as blocked in the view; the edge is not a rock to come round.
        let rock = |x: i32, y: i32| {
            (0..w).contains(&(ax + x)) && (0..h).contains(&(ay + y)) && view.at(x, y) == Knowledge::Blocked
        };
        let beside_rock =
            |x: i32, y: i32| (-1..=1).any(|dy| (-1..=1).any(|dx| (dx, dy) != (0, 0) && rock(x + dx, y + dy)));
        if view.radius() == 0 || !beside_rock(0, 0) {
            self.met_at = None;
            return [false; 4];
        }
        let (gx, gy) = (obs.goal.x as i32 - obs.agent.x as i32, obs.goal.y as i32 - obs.agent.y as i32);
        let distance = |x: i32, y: i32| (gx - x).unsigned_abs() + (gy - y).unsigned_abs();
        let here = distance(0, 0);
        let met_at = *self.met_at.get_or_insert(here);
        Move::ALL.map(|m| {
            let (dx, dy) = m.delta();
            let towards = distance(dx, dy) < here && here <= met_at;
            !beside_rock(dx, dy) && !towards
        })
    }

    /// Forgets the wall: a new episode, or a stretch the mask does not act on.
    pub fn clear(&mut self) {
        self.met_at = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::Cell;
    use crate::world::sensing::{Belief, LocalLayout, View};

    fn obs(belief: &Belief, at: Cell, goal: Cell) -> Observation {
        Observation { agent: at, goal, view: View::capture(belief, at, LocalLayout::window(4)) }
    }

    fn open_grid(side: u16) -> Grid {
        let text = format!("{}\n", ".".repeat(side as usize)).repeat(side as usize);
        crate::world::terrain::parse_ascii(&("S".to_string() + &text[1..]), "open").unwrap().grid
    }

    /// A wall along y = 6 from x = 0 to 7 on a 12 × 12 field; the goal (1, 10) lies beyond it.
    fn walled() -> Belief {
        let mut belief = Belief::new(12, 12);
        for y in 0..12 {
            for x in 0..12 {
                let rock = y == 6 && x <= 7;
                belief.mark(Cell::new(x, y), if rock { Knowledge::Blocked } else { Knowledge::Free });
            }
        }
        belief
    }

    #[test]
    fn a_wall_is_left_only_towards_the_goal_from_no_farther_than_where_it_was_met() {
        let (belief, goal, grid) = (walled(), Cell::new(1, 10), open_grid(12));
        let mut wall = WallFollow::default();
        // Off the wall, nothing is masked, and nothing is remembered.
        assert_eq!(wall.leaving(&obs(&belief, Cell::new(3, 2), goal), &grid), [false; 4]);
        assert_eq!(wall.met_at, None);
        // Met under the wall at (3, 5), 7 from the goal: down leaves it away from the goal; along it
        // either way stays beside it; up is the rock (left to the rock rule).
        let leaving = wall.leaving(&obs(&belief, Cell::new(3, 5), goal), &grid);
        assert_eq!(Move::ALL.map(|m| m.delta()), [(0, 1), (0, -1), (-1, 0), (1, 0)]);
        assert_eq!(leaving, [false, true, false, false]);
        assert_eq!(wall.met_at, Some(7));
        // Along the wall to (7, 5), 11 from the goal: down still leaves it; right, to (8, 5), stays
        // beside the wall's end (7, 6).
        assert_eq!(wall.leaving(&obs(&belief, Cell::new(7, 5), goal), &grid), [false, true, false, false]);
        // Round the end, at (8, 7), 10 from the goal and beside (7, 6): down and left stay beside the
        // wall; up, to (8, 8), is towards the goal and off the wall, but the rover is farther from the
        // goal than where it met the wall (7): masked; right leaves it away from the goal.
        assert_eq!(wall.leaving(&obs(&belief, Cell::new(8, 7), goal), &grid), [true, false, false, true]);
        assert_eq!(wall.met_at, Some(7), "the wall met at (3, 5) is the one it is still beside");
        // At (3, 7), 5 from the goal, closer than where it met the wall: up, towards the goal and off
        // the wall, is open again (the other moves stay beside the wall).
        assert_eq!(wall.leaving(&obs(&belief, Cell::new(3, 7), goal), &grid), [false; 4]);
        // Off the wall the distance is forgotten; meeting a wall again notes it afresh.
        assert_eq!(wall.leaving(&obs(&belief, Cell::new(3, 9), goal), &grid), [false; 4]);
        assert_eq!(wall.met_at, None);
        wall.leaving(&obs(&belief, Cell::new(10, 7), goal), &grid);
        assert_eq!(wall.met_at, None, "(10, 7) is two cells from the wall's end: off it");
        wall.leaving(&obs(&belief, Cell::new(8, 5), goal), &grid);
        assert_eq!(wall.met_at, Some(12));
        wall.clear();
        assert_eq!(wall.met_at, None);
    }

    #[test]
    fn the_map_edge_is_no_rock_and_no_window_masks_nothing() {
        let (mut belief, grid) = (Belief::new(6, 6), open_grid(6));
        for y in 0..6 {
            for x in 0..6 {
                belief.mark(Cell::new(x, y), Knowledge::Free);
            }
        }
        let mut wall = WallFollow::default();
        // At (0, 3) by the west edge, with the goal (0, 5) up the edge: right, to (1, 3), is away from
        // the goal, yet the edge is no wall to keep to.
        let at = obs(&belief, Cell::new(0, 3), Cell::new(0, 5));
        assert_eq!(wall.leaving(&at, &grid), [false; 4]);
        assert_eq!(wall.met_at, None);
        // A rock at (1, 4) beside it (met 2 from the goal): up and right stay beside the rock; down
        // leaves it away from the goal (and left, off the map, is closed to every move anyway).
        belief.mark(Cell::new(1, 4), Knowledge::Blocked);
        let at = obs(&belief, Cell::new(0, 3), Cell::new(0, 5));
        assert_eq!(wall.leaving(&at, &grid), [false, true, true, false]);
        assert_eq!(wall.met_at, Some(2));
        let blind = Observation { view: View::default(), ..at };
        assert_eq!(wall.leaving(&blind, &grid), [false; 4]);
    }
}
