//! The local view: the belief's window around the rover, and how it and the goal become network input.

use serde::{Deserialize, Serialize};

use super::belief::{Belief, Knowledge};
use super::config::{DISTANCE_CAP, GoalDistance};
use crate::world::Cell;

/// Goal inputs of the local observation: the offset to the goal clipped to just outside the window
/// (x, y), its direction (a unit vector) and its distance, clipped there too, capped further out or
/// growing without bound
/// ([`GoalDistance`]).
pub const GOAL_FEATURES: usize = 5;

/// The `(2r + 1)²` cells of a belief around the rover (r ≤ 7), as two bit masks: known, and blocked.
/// Off the map is known and blocked. Small and `Copy`, so that a stored transition keeps the window as
/// the rover saw it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct View {
    radius: u8,
    known: [u64; 4],
    blocked: [u64; 4],
}

impl View {
    /// The window of radius `radius` (at most [`MAX_WINDOW`](super::MAX_WINDOW)) of `belief` around
    /// `at`.
    pub fn capture(belief: &Belief, at: Cell, radius: u16) -> Self {
        let r = radius.min(super::MAX_WINDOW) as i32;
        let mut v = Self { radius: r as u8, ..Self::default() };
        let (ax, ay) = (at.x as i32, at.y as i32);
        let mut i = 0;
        for dy in -r..=r {
            for dx in -r..=r {
                // The rover's own cell is where it stands: free, even when the belief blocks it (a
                // physics move can end on a cell a rock comes within the rasteriser's margin of).
                let k = if (dx, dy) == (0, 0) { Knowledge::Free } else { belief.at(ax + dx, ay + dy) };
                match k {
                    Knowledge::Unknown => {}
                    Knowledge::Free => v.known[i / 64] |= 1 << (i % 64),
                    Knowledge::Blocked => {
                        v.known[i / 64] |= 1 << (i % 64);
                        v.blocked[i / 64] |= 1 << (i % 64);
                    }
                }
                i += 1;
            }
        }
        v
    }

    /// The window of radius `radius` that [`write_local`] wrote as `inputs` (its first `2·(2r + 1)²`
    /// values: blocked, then unknown, per cell); `None` when `inputs` is shorter or `radius` too large.
    pub fn from_inputs(radius: u16, inputs: &[f32]) -> Option<Self> {
        if radius > super::MAX_WINDOW {
            return None;
        }
        let n = (2 * radius as usize + 1).pow(2);
        let (blocked, unknown) = (inputs.get(..n)?, inputs.get(n..2 * n)?);
        let mut v = Self { radius: radius as u8, ..Self::default() };
        for i in 0..n {
            if unknown[i] < 0.5 {
                v.known[i / 64] |= 1 << (i % 64);
                if blocked[i] >= 0.5 {
                    v.blocked[i / 64] |= 1 << (i % 64);
                }
            }
        }
        Some(v)
    }

    /// The radius (0: no window, an observation of a map-bound encoding).
    pub fn radius(&self) -> u16 {
        self.radius as u16
    }

    /// What the window says of the cell `(dx, dy)` from its centre; blocked outside the window.
    pub fn at(&self, dx: i32, dy: i32) -> Knowledge {
        let r = self.radius as i32;
        if dx.abs() > r || dy.abs() > r {
            return Knowledge::Blocked;
        }
        let i = ((dy + r) * (2 * r + 1) + dx + r) as usize;
        let bit = |m: &[u64; 4]| m[i / 64] >> (i % 64) & 1 == 1;
        match (bit(&self.known), bit(&self.blocked)) {
            (false, _) => Knowledge::Unknown,
            (true, false) => Knowledge::Free,
            (true, true) => Knowledge::Blocked,
        }
    }
}

/// Inputs of the local observation of window radius `radius`: blocked and unknown per window cell, then
/// the goal features.
pub fn local_dim(radius: u16) -> usize {
    2 * (2 * radius as usize + 1).pow(2) + GOAL_FEATURES
}

/// Writes the local observation (`local_dim(view.radius())` values) of `view` around `agent` with goal
/// `goal` into `out`, the distance encoded as `distance` says (`Auto` taken as `Clipped`). Nothing in it
/// grows with the map.
pub fn write_local(view: &View, agent: Cell, goal: Cell, distance: GoalDistance, out: &mut [f32]) {
    let r = view.radius as i32;
    let side = 2 * r + 1;
    let n = (side * side) as usize;
    let mut i = 0;
    for dy in -r..=r {
        for dx in -r..=r {
            let k = view.at(dx, dy);
            out[i] = (k == Knowledge::Blocked) as u8 as f32;
            out[n + i] = (k == Knowledge::Unknown) as u8 as f32;
            i += 1;
        }
    }
    let g = &mut out[2 * n..2 * n + GOAL_FEATURES];
    let (dx, dy) = (goal.x as f32 - agent.x as f32, goal.y as f32 - agent.y as f32);
    let reach = (r + 1) as f32;
    let d = dx.hypot(dy);
    g[0] = dx.clamp(-reach, reach) / reach;
    g[1] = dy.clamp(-reach, reach) / reach;
    (g[2], g[3]) = if d > 0.0 { (dx / d, dy / d) } else { (0.0, 0.0) };
    g[4] = match distance {
        GoalDistance::Growing => d / (d + reach),
        GoalDistance::Capped => d.min(DISTANCE_CAP) / DISTANCE_CAP,
        GoalDistance::Clipped | GoalDistance::Auto => d.min(reach) / reach,
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_window_reads_back_from_its_inputs() {
        let mut belief = Belief::new(12, 12);
        belief.mark(Cell::new(4, 5), Knowledge::Blocked);
        belief.mark(Cell::new(6, 5), Knowledge::Free);
        let v = View::capture(&belief, Cell::new(5, 5), 3);
        let mut out = vec![0.0; local_dim(3)];
        write_local(&v, Cell::new(5, 5), Cell::new(9, 9), GoalDistance::Clipped, &mut out);
        assert_eq!(View::from_inputs(3, &out), Some(v));
        assert_eq!(View::from_inputs(3, &out[..10]), None);
        assert_eq!(View::from_inputs(8, &out), None);
    }

    #[test]
    fn a_window_keeps_what_the_belief_said_and_off_map_is_blocked() {
        let mut b = Belief::new(10, 10);
        b.mark(Cell::new(1, 0), Knowledge::Free);
        b.mark(Cell::new(0, 1), Knowledge::Blocked);
        let v = View::capture(&b, Cell::new(0, 0), 7);
        assert_eq!((v.at(1, 0), v.at(0, 1), v.at(2, 2)), (Knowledge::Free, Knowledge::Blocked, Knowledge::Unknown));
        assert_eq!((v.at(-1, 0), v.at(0, -7)), (Knowledge::Blocked, Knowledge::Blocked), "off the map");
        b.clear();
        assert_eq!(v.at(1, 0), Knowledge::Free, "a captured view does not change with the belief");
        let mut x = vec![9.0; local_dim(7)];
        write_local(&v, Cell::new(0, 0), Cell::new(30, 0), GoalDistance::Clipped, &mut x);
        let (n, centre) = (225, 112);
        assert_eq!((x[centre + 1], x[n + centre + 1]), (0.0, 0.0), "free: neither blocked nor unknown");
        assert_eq!((x[centre + 15], x[n + centre + 15]), (1.0, 0.0), "north is the rock");
        assert_eq!(x[n + centre + 2 * 15 + 2], 1.0, "unknown");
        // The goal 30 cells east: offset and distance clipped to the window's edge + 1, direction east.
        assert_eq!(&x[2 * n..], &[1.0, 0.0, 1.0, 0.0, 1.0]);
        write_local(&v, Cell::new(0, 0), Cell::new(30, 0), GoalDistance::Growing, &mut x);
        assert_eq!(x[2 * n + 4], 30.0 / 38.0, "a growing distance keeps far goals apart");
        write_local(&v, Cell::new(0, 0), Cell::new(30, 0), GoalDistance::Capped, &mut x);
        assert_eq!(x[2 * n + 4], 30.0 / DISTANCE_CAP, "a capped one too, as far as the cap");
        write_local(&v, Cell::new(0, 0), Cell::new(60, 0), GoalDistance::Capped, &mut x);
        assert_eq!(x[2 * n + 4], 1.0, "and no farther");
    }
}
