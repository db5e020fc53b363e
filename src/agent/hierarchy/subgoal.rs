//! The action space of a high level: which cell each action index names as the next subgoal.
//!
//! - [`SubgoalSpace::Map`]: one action per cell of the map, row-major from the south-west corner (the
//!   paper's); the action count grows with the map.
//! - [`SubgoalSpace::Window`]: one action per offset in a square of `2r + 1` cells a side centred on the
//!   agent (relative subgoals): the action count depends on the radius alone, and a learned "three cells
//!   east" means the same thing everywhere.
//!
//! Cells outside the map, on a known obstacle, the agent's own cell, and cells farther (Manhattan
//! distance) than the level below can go in its budget are never executed as subgoals:
//! [`SubgoalSpace::valid`] masks them out of both acting and the bootstrap target, so the level never
//! learns values for them (no transition can carry them as its action: hindsight actions are cells the
//! level below actually reached, and missed subgoals were valid when chosen). Without the reach mask a
//! high level over the map would mostly pick cells its low level cannot get to, whose values no
//! transition ever trains.

use serde::{Deserialize, Serialize};

use crate::world::{Cell, CellFrame};

/// Subgoal actions, resolved for one map.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SubgoalSpace {
    /// Every cell of a `width × height` map.
    Map {
        /// Columns of the map.
        width: u16,
        /// Rows of the map.
        height: u16,
    },
    /// Every cell within `radius` columns and rows of the agent, on a `width × height` map.
    Window {
        /// Largest offset along either axis.
        radius: u16,
        /// Columns of the map.
        width: u16,
        /// Rows of the map.
        height: u16,
    },
}

impl SubgoalSpace {
    /// Number of actions.
    pub fn n_actions(&self) -> usize {
        match *self {
            SubgoalSpace::Map { width, height } => width as usize * height as usize,
            SubgoalSpace::Window { radius, .. } => (2 * radius as usize + 1).pow(2),
        }
    }

    /// The map size this space was resolved for.
    pub fn map_size(&self) -> (u16, u16) {
        match *self {
            SubgoalSpace::Map { width, height } | SubgoalSpace::Window { width, height, .. } => (width, height),
        }
    }

    /// The same space on a `width × height` map: a window keeps its radius (and so its actions); a
    /// map space becomes that map's.
    pub fn on_map(self, width: u16, height: u16) -> Self {
        match self {
            SubgoalSpace::Map { .. } => SubgoalSpace::Map { width, height },
            SubgoalSpace::Window { radius, .. } => SubgoalSpace::Window { radius, width, height },
        }
    }

    /// The cell that action `a` names for an agent at `agent`; `None` when it lies outside the map.
    pub fn cell(&self, agent: Cell, a: usize) -> Option<Cell> {
        let (w, h) = self.map_size();
        let (x, y) = match *self {
            SubgoalSpace::Map { width, .. } => ((a % width as usize) as i64, (a / width as usize) as i64),
            SubgoalSpace::Window { radius, .. } => {
                let side = 2 * radius as usize + 1;
                let (dx, dy) = ((a % side) as i64 - radius as i64, (a / side) as i64 - radius as i64);
                (agent.x as i64 + dx, agent.y as i64 + dy)
            }
        };
        (a < self.n_actions() && (0..w as i64).contains(&x) && (0..h as i64).contains(&y))
            .then(|| Cell::new(x as u16, y as u16))
    }

    /// The action that names `cell` for an agent at `agent`; `None` when the space cannot name it (off
    /// the map, or outside the window).
    pub fn index(&self, agent: Cell, cell: Cell) -> Option<u32> {
        let (w, h) = self.map_size();
        if cell.x >= w || cell.y >= h {
            return None;
        }
        match *self {
            SubgoalSpace::Map { width, .. } => Some(cell.y as u32 * width as u32 + cell.x as u32),
            SubgoalSpace::Window { radius, .. } => {
                let r = radius as i64;
                let (dx, dy) = (cell.x as i64 - agent.x as i64, cell.y as i64 - agent.y as i64);
                (dx.abs() <= r && dy.abs() <= r).then(|| ((dy + r) * (2 * r + 1) + dx + r) as u32)
            }
        }
    }

    /// Writes into `out` (resized to [`n_actions`](Self::n_actions)) the exploration weight of each
    /// action for an agent at `agent`: `(1 + n)^−exponent` for the actions marked in `pool`, `n` the
    /// visits of the cell it names (`visits`, per slot of `frame`), 0 for the others.
    pub fn novelty_weights(
        &self,
        frame: &CellFrame,
        agent: Cell,
        pool: &[bool],
        visits: &[u32],
        exponent: f64,
        out: &mut Vec<f64>,
    ) {
        out.clear();
        out.extend(pool.iter().enumerate().map(|(a, &on)| match self.cell(agent, a).filter(|_| on) {
            Some(c) => (1.0 + visits[frame.index(c)] as f64).powf(-exponent),
            None => 0.0,
        }));
    }

    /// Writes into `out` (resized to [`n_actions`](Self::n_actions)) which actions may be executed for
    /// an agent at `agent`: on the map, not a known obstacle (`blocked`: the map, or what the agent's
    /// window showed), not the agent's cell, at most `reach` moves away (Manhattan distance).
    pub fn valid(&self, blocked: &dyn Fn(Cell) -> bool, agent: Cell, reach: u64, out: &mut Vec<bool>) {
        out.clear();
        out.resize(self.n_actions(), false);
        // Only the cells within reach can be valid: visit those, not every action (this runs for every
        // sample of every high-level batch).
        let (w, h) = self.map_size();
        let r = reach.min(w as u64 + h as u64) as i64;
        let (ax, ay) = (agent.x as i64, agent.y as i64);
        for y in (ay - r).max(0)..=(ay + r).min(h as i64 - 1) {
            let span = r - (y - ay).abs();
            for x in (ax - span).max(0)..=(ax + span).min(w as i64 - 1) {
                let c = Cell::new(x as u16, y as u16);
                if c != agent
                    && !blocked(c)
                    && let Some(a) = self.index(agent, c)
                {
                    out[a as usize] = true;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::Grid;

    fn grid() -> Grid {
        // 4 × 3, one obstacle at (1, 1).
        let mut cells = vec![false; 12];
        cells[4 + 1] = true;
        Grid::new(4, 3, cells)
    }

    #[test]
    fn map_space_names_every_cell_once() {
        let s = SubgoalSpace::Map { width: 4, height: 3 };
        assert_eq!(s.n_actions(), 12);
        let agent = Cell::new(0, 0);
        for a in 0..12 {
            let c = s.cell(agent, a).unwrap();
            assert_eq!(s.index(Cell::new(3, 2), c), Some(a as u32), "the map space ignores the agent");
        }
        assert_eq!(s.cell(agent, 12), None);
        assert_eq!(s.index(agent, Cell::new(4, 0)), None);
    }

    #[test]
    fn window_space_is_relative_and_clipped_by_the_map() {
        let s = SubgoalSpace::Window { radius: 1, width: 4, height: 3 };
        assert_eq!(s.n_actions(), 9);
        let agent = Cell::new(0, 1);
        // Offsets row-major from (−1, −1): action 4 is the agent itself, 5 one east, 7 one north.
        assert_eq!(s.cell(agent, 4), Some(agent));
        assert_eq!(s.cell(agent, 5), Some(Cell::new(1, 1)));
        assert_eq!(s.cell(agent, 7), Some(Cell::new(0, 2)));
        assert_eq!(s.cell(agent, 3), None, "west of the map");
        for a in 0..9 {
            if let Some(c) = s.cell(agent, a) {
                assert_eq!(s.index(agent, c), Some(a as u32));
            }
        }
        assert_eq!(s.index(agent, Cell::new(2, 1)), None, "two columns away lies outside a radius of 1");
        let mut valid = Vec::new();
        let named =
            |valid: &[bool]| -> Vec<Cell> { (0..9).filter(|&a| valid[a]).map(|a| s.cell(agent, a).unwrap()).collect() };
        s.valid(&|c| grid().is_blocked(c), agent, 2, &mut valid);
        // Off-map cells, the obstacle (1, 1) and the agent's own cell are masked.
        assert_eq!(named(&valid), vec![Cell::new(0, 0), Cell::new(1, 0), Cell::new(0, 2), Cell::new(1, 2)]);
        // A reach of one move leaves the direct neighbours.
        s.valid(&|c| grid().is_blocked(c), agent, 1, &mut valid);
        assert_eq!(named(&valid), vec![Cell::new(0, 0), Cell::new(0, 2)]);
    }

    #[test]
    fn novelty_weights_favour_the_least_visited_cells_of_the_pool() {
        let s = SubgoalSpace::Window { radius: 1, width: 4, height: 3 };
        let (g, agent) = (grid(), Cell::new(0, 1));
        let mut pool = Vec::new();
        s.valid(&|c| g.is_blocked(c), agent, 2, &mut pool);
        pool[s.index(agent, Cell::new(1, 2)).unwrap() as usize] = false;
        let mut visits = vec![99; 12];
        visits[g.index(Cell::new(0, 2))] = 0;
        visits[g.index(Cell::new(1, 0))] = 3;
        let mut w = Vec::new();
        s.novelty_weights(&CellFrame::of(&g), agent, &pool, &visits, 1.0, &mut w);
        let at = |c: Cell| w[s.index(agent, c).unwrap() as usize];
        assert_eq!(w.len(), 9);
        assert_eq!((at(Cell::new(0, 2)), at(Cell::new(1, 0)), at(Cell::new(0, 0))), (1.0, 0.25, 0.01));
        assert_eq!(at(Cell::new(1, 2)), 0.0, "not in the pool");
        assert_eq!(at(Cell::new(1, 1)), 0.0, "the obstacle is never in the pool");
        assert_eq!(w.iter().filter(|&&x| x > 0.0).count(), 3);
        // Exponent 0: the pool, uniformly.
        s.novelty_weights(&CellFrame::of(&g), agent, &pool, &visits, 0.0, &mut w);
        assert!(w.iter().zip(&pool).all(|(&x, &on)| x == on as u8 as f64));
    }
}
