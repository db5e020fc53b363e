//! The action space of a high level: which cell each action index names as the next subgoal.
//!
//! - [`SubgoalSpace::Map`]: one action per cell of the map, row-major from the south-west corner (the
//!   paper's); the action count grows with the map.
//! - [`SubgoalSpace::Window`]: one action per offset in a square of `2r + 1` cells a side centred on the
//!   agent (relative subgoals): the action count depends on the radius alone, and a learned "three cells
//!   east" means the same thing everywhere.
//!
//! - [`SubgoalSpace::Rings`]: the window's cells, then per coarse scale of the local observation the
//!   blocks of its ring ([`LocalLayout`](crate::world::sensing::LocalLayout)): far subgoals, reaching
//!   tens of cells past the window, named in the same egocentric frame. A block action is executed as
//!   the cell of its block nearest the choosing level's goal (or, as [`FarCell`] says, the block's
//!   centre) that the belief map does not show blocked
//!   ([`SubgoalSpace::target`]); the block holding the rover and the blocks wholly inside the window
//!   are never valid (the window's cells name those), nor is a block the view shows wholly blocked.
//!   The level below gets a budget of moves that grows with the subgoal's distance
//!   ([`SubgoalSpace::budget`]).
//!
//! Cells outside the map, on a known obstacle, the agent's own cell, and cells farther (Manhattan
//! distance) than the level below can go in its budget are never executed as subgoals:
//! [`SubgoalSpace::valid`] masks them out of both acting and the bootstrap target, so the level never
//! learns values for them (no transition can carry them as its action: hindsight actions are cells the
//! level below actually reached, and missed subgoals were valid when chosen). Without the reach mask a
//! high level over the map would mostly pick cells its low level cannot get to, whose values no
//! transition ever trains.

use serde::{Deserialize, Serialize};

use crate::world::sensing::{Belief, COARSE_SCALES, Knowledge, RING_BLOCKS, View, block_holding, block_offset};
use crate::world::{Cell, CellFrame};

/// Which cell of its block a far subgoal (a block action of [`SubgoalSpace::Rings`]) is executed as,
/// among those the belief map does not show blocked.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FarCell {
    /// The cell nearest the block's centre (policies saved before the choice existed).
    #[default]
    Centre,
    /// The cell nearest the choosing level's goal: the block says how far and which way, and the
    /// rover does not drive to the far side of a block that the goal lies short of, or beside.
    Goal,
}

/// When a far subgoal (a block action of [`SubgoalSpace::Rings`]) counts as achieved.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FarReached {
    /// On its cell (policies saved before the choice existed).
    #[default]
    Cell,
    /// Anywhere in the part of its block that its action names from where it was chosen (an inner
    /// ring names the rest): the level above chooses again as soon as the rover is that far, instead
    /// of the low level closing in on one cell of a block up to 9 cells wide.
    Block,
}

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
    /// The window's cells, then the blocks of the first `scales` coarse rings ([`COARSE_SCALES`]).
    Rings {
        /// Largest offset of the window's cells along either axis.
        radius: u16,
        /// Coarse rings (1–3).
        scales: u8,
        /// Columns of the map.
        width: u16,
        /// Rows of the map.
        height: u16,
        /// The cell of its block a block action is executed as.
        #[serde(default)]
        far_cell: FarCell,
        /// When a block action counts as achieved.
        #[serde(default)]
        far_reached: FarReached,
    },
}

/// Moves the level below gets for a far subgoal, per cell of Manhattan distance.
pub const FAR_BUDGET_PER_CELL: u32 = 2;

impl SubgoalSpace {
    /// Number of actions.
    pub fn n_actions(&self) -> usize {
        match *self {
            SubgoalSpace::Map { width, height } => width as usize * height as usize,
            SubgoalSpace::Window { radius, .. } => (2 * radius as usize + 1).pow(2),
            SubgoalSpace::Rings { radius, scales, .. } => {
                (2 * radius as usize + 1).pow(2) + scales as usize * RING_BLOCKS
            }
        }
    }

    /// The map size this space was resolved for.
    pub fn map_size(&self) -> (u16, u16) {
        match *self {
            SubgoalSpace::Map { width, height }
            | SubgoalSpace::Window { width, height, .. }
            | SubgoalSpace::Rings { width, height, .. } => (width, height),
        }
    }

    /// For a block action of a [`Rings`](SubgoalSpace::Rings) space: its ring (0: the innermost) and
    /// its block in the ring; `None` for a cell action.
    pub fn block_of_action(&self, a: usize) -> Option<(usize, usize)> {
        match *self {
            SubgoalSpace::Rings { radius, scales, .. } => {
                let far = a.checked_sub((2 * radius as usize + 1).pow(2))?;
                (far < scales as usize * RING_BLOCKS).then_some((far / RING_BLOCKS, far % RING_BLOCKS))
            }
            _ => None,
        }
    }

    /// Whether block `b` of ring `ring` can ever be a subgoal: not the block holding the rover, and not
    /// wholly inside the window of radius `radius`.
    fn block_beyond_window(radius: u16, ring: usize, b: usize) -> bool {
        let side = COARSE_SCALES[ring];
        let (ox, oy) = block_offset(side, b);
        let edge = ox.abs().max(oy.abs()) + side as i32 / 2;
        (ox, oy) != (0, 0) && edge > radius as i32
    }

    /// The same space on a `width × height` map: a window (with its rings) keeps its radius (and so its
    /// actions); a map space becomes that map's.
    pub fn on_map(self, width: u16, height: u16) -> Self {
        match self {
            SubgoalSpace::Map { .. } => SubgoalSpace::Map { width, height },
            SubgoalSpace::Window { radius, .. } => SubgoalSpace::Window { radius, width, height },
            SubgoalSpace::Rings { radius, scales, far_cell, far_reached, .. } => {
                SubgoalSpace::Rings { radius, scales, width, height, far_cell, far_reached }
            }
        }
    }

    /// The cell that action `a` names for an agent at `agent`; `None` when it lies outside the map. A
    /// block action names its block's centre, moved onto the map when it lies off it (what exploration
    /// weighs it by; the cell it is executed as is [`target`](Self::target)'s).
    pub fn cell(&self, agent: Cell, a: usize) -> Option<Cell> {
        let (w, h) = self.map_size();
        if a >= self.n_actions() {
            return None;
        }
        let (x, y) = match *self {
            SubgoalSpace::Map { width, .. } => ((a % width as usize) as i64, (a / width as usize) as i64),
            SubgoalSpace::Window { radius, .. } | SubgoalSpace::Rings { radius, .. } => match self.block_of_action(a) {
                Some((ring, b)) => {
                    let (ox, oy) = block_offset(COARSE_SCALES[ring], b);
                    let x = (agent.x as i64 + ox as i64).clamp(0, w as i64 - 1);
                    (x, (agent.y as i64 + oy as i64).clamp(0, h as i64 - 1))
                }
                None => {
                    let side = 2 * radius as usize + 1;
                    let (dx, dy) = ((a % side) as i64 - radius as i64, (a / side) as i64 - radius as i64);
                    (agent.x as i64 + dx, agent.y as i64 + dy)
                }
            },
        };
        ((0..w as i64).contains(&x) && (0..h as i64).contains(&y)).then(|| Cell::new(x as u16, y as u16))
    }

    /// The cell action `a` is executed as for an agent at `agent` whose level heads for `goal`, on
    /// what `belief` shows: a cell action's cell; for a block action the cell of its block that the
    /// belief does not show blocked nearest the goal or the block's centre (as the space's [`FarCell`]
    /// says; Euclidean, a known free cell before an unknown one at the same distance, then row-major
    /// from the south-west), so that a far subgoal is never a cell seen blocked. `None` when there is
    /// none (a block seen wholly blocked, or off the map).
    pub fn target(&self, agent: Cell, a: usize, goal: Cell, belief: &Belief) -> Option<Cell> {
        let (Some((ring, b)), SubgoalSpace::Rings { far_cell, .. }) = (self.block_of_action(a), self) else {
            return self.cell(agent, a);
        };
        let side = COARSE_SCALES[ring];
        let (ox, oy) = block_offset(side, b);
        let (cx, cy) = (agent.x as i32 + ox, agent.y as i32 + oy);
        let half = side as i32 / 2;
        let (tx, ty) = match far_cell {
            FarCell::Centre => (cx, cy),
            FarCell::Goal => (goal.x as i32, goal.y as i32),
        };
        let mut best: Option<((i32, bool), Cell)> = None;
        for y in cy - half..=cy + half {
            for x in cx - half..=cx + half {
                let k = belief.at(x, y);
                if k == Knowledge::Blocked {
                    continue; // off the map too
                }
                let key = ((x - tx).pow(2) + (y - ty).pow(2), k == Knowledge::Unknown);
                if best.is_none_or(|(b, _)| key < b) {
                    best = Some((key, Cell::new(x as u16, y as u16)));
                }
            }
        }
        best.map(|(_, c)| c)
    }

    /// Whether the option of action `a`, chosen at `start` and executed as `subgoal`, is achieved with
    /// the agent at `at`: on its cell, or for a block action under [`FarReached::Block`] anywhere in
    /// the block that `a` names from `start`.
    pub fn achieved(&self, start: Cell, a: u32, subgoal: Cell, at: Cell) -> bool {
        at == subgoal
            || matches!(self, SubgoalSpace::Rings { far_reached: FarReached::Block, .. })
                && self.block_of_action(a as usize).is_some()
                && self.index(start, at) == Some(a)
    }

    /// Moves the level below gets for a subgoal of this space `d` cells (Manhattan) away when a
    /// subgoal's budget is `steps` decisions: `steps` for a cell of the window, and
    /// [`FAR_BUDGET_PER_CELL`] moves per cell for a far one, at least `steps`.
    pub fn budget(&self, a: usize, d: u32, steps: u32) -> u32 {
        match self.block_of_action(a) {
            Some(_) => steps.max(FAR_BUDGET_PER_CELL.saturating_mul(d)),
            None => steps,
        }
    }

    /// The most moves [`budget`](Self::budget) gives: `steps` without rings, else a far subgoal's at the
    /// outermost ring's corner.
    pub fn longest_budget(&self, steps: u32) -> u32 {
        match *self {
            SubgoalSpace::Rings { scales, .. } if scales > 0 => {
                let s = COARSE_SCALES[scales as usize - 1] as u32;
                steps.max(FAR_BUDGET_PER_CELL * 2 * (2 * s + s / 2))
            }
            _ => steps,
        }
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
            SubgoalSpace::Window { radius, .. } => window_index(radius, agent, cell),
            SubgoalSpace::Rings { radius, scales, .. } => window_index(radius, agent, cell).or_else(|| {
                // The innermost ring whose block holds the cell names it.
                let (dx, dy) = (cell.x as i32 - agent.x as i32, cell.y as i32 - agent.y as i32);
                let window = (2 * radius as u32 + 1).pow(2);
                (0..scales as usize).find_map(|ring| {
                    let b = block_holding(COARSE_SCALES[ring], dx, dy)?;
                    Self::block_beyond_window(radius, ring, b).then(|| window + (ring * RING_BLOCKS + b) as u32)
                })
            }),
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
    /// an agent at `agent` that sees `view`: cells on the map, not a known obstacle (`blocked`: the map,
    /// or what the agent's window showed), not the agent's cell, at most `reach` moves away (Manhattan
    /// distance); blocks of the rings beyond the window that `view` does not show wholly blocked.
    pub fn valid(&self, blocked: &dyn Fn(Cell) -> bool, view: &View, agent: Cell, reach: u64, out: &mut Vec<bool>) {
        out.clear();
        out.resize(self.n_actions(), false);
        if let SubgoalSpace::Rings { radius, scales, .. } = *self {
            let window = (2 * radius as usize + 1).pow(2);
            for ring in 0..(scales as usize).min(view.layout().scales as usize) {
                for b in 0..RING_BLOCKS {
                    out[window + ring * RING_BLOCKS + b] =
                        Self::block_beyond_window(radius, ring, b) && view.block(ring, b)[0] < u8::MAX;
                }
            }
        }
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
                    && self.block_of_action(a as usize).is_none()
                {
                    out[a as usize] = true;
                }
            }
        }
    }
}

/// The action of a window of radius `radius` naming `cell` for an agent at `agent`, if inside it.
fn window_index(radius: u16, agent: Cell, cell: Cell) -> Option<u32> {
    let r = radius as i64;
    let (dx, dy) = (cell.x as i64 - agent.x as i64, cell.y as i64 - agent.y as i64);
    (dx.abs() <= r && dy.abs() <= r).then(|| ((dy + r) * (2 * r + 1) + dx + r) as u32)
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
        s.valid(&|c| grid().is_blocked(c), &View::default(), agent, 2, &mut valid);
        // Off-map cells, the obstacle (1, 1) and the agent's own cell are masked.
        assert_eq!(named(&valid), vec![Cell::new(0, 0), Cell::new(1, 0), Cell::new(0, 2), Cell::new(1, 2)]);
        // A reach of one move leaves the direct neighbours.
        s.valid(&|c| grid().is_blocked(c), &View::default(), agent, 1, &mut valid);
        assert_eq!(named(&valid), vec![Cell::new(0, 0), Cell::new(0, 2)]);
    }

    #[test]
    fn novelty_weights_favour_the_least_visited_cells_of_the_pool() {
        let s = SubgoalSpace::Window { radius: 1, width: 4, height: 3 };
        let (g, agent) = (grid(), Cell::new(0, 1));
        let mut pool = Vec::new();
        s.valid(&|c| g.is_blocked(c), &View::default(), agent, 2, &mut pool);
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

    /// A 41 × 41 belief, the rover in the middle: known free but for rocks drawn at random, a corner
    /// unknown, and the 9-cell block east of the rover at 9 cells wholly blocked.
    fn rocky_belief(seed: u64) -> Belief {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let mut b = Belief::new(41, 41);
        for y in 0..41u16 {
            for x in 0..41u16 {
                let k = if x >= 32 && y >= 32 {
                    continue;
                } else if (25..=33).contains(&x) && (16..=24).contains(&y) || rng.random_bool(0.3) {
                    Knowledge::Blocked
                } else {
                    Knowledge::Free
                };
                b.mark(Cell::new(x, y), k);
            }
        }
        b
    }

    const RINGS: SubgoalSpace = SubgoalSpace::Rings {
        radius: 4,
        scales: 3,
        width: 41,
        height: 41,
        far_cell: FarCell::Centre,
        far_reached: FarReached::Cell,
    };
    /// The same rings, far subgoals executed as their blocks' open cells nearest the goal.
    const TOWARD_GOAL: SubgoalSpace = SubgoalSpace::Rings {
        radius: 4,
        scales: 3,
        width: 41,
        height: 41,
        far_cell: FarCell::Goal,
        far_reached: FarReached::Cell,
    };

    /// A goal for the targets of [`RINGS`], whose far cells do not depend on it.
    const GOAL: Cell = Cell::new(0, 0);

    #[test]
    fn a_rings_space_names_the_window_then_the_blocks_of_each_ring() {
        let agent = Cell::new(20, 20);
        assert_eq!(RINGS.n_actions(), 81 + 75);
        // The window's cells as a window space names them.
        let window = SubgoalSpace::Window { radius: 4, width: 41, height: 41 };
        for a in 0..81 {
            assert_eq!((RINGS.cell(agent, a), RINGS.block_of_action(a)), (window.cell(agent, a), None));
        }
        // Block 13 of the first ring (one east of the middle block) is centred 3 cells east: wholly
        // inside the window, so the cell (23, 20) is named by the window; (26, 20) by block 14 (6 east).
        assert_eq!(RINGS.block_of_action(81 + 13), Some((0, 13)));
        assert_eq!(RINGS.index(agent, Cell::new(23, 20)), window.index(agent, Cell::new(23, 20)));
        assert_eq!(RINGS.index(agent, Cell::new(26, 20)), Some(81 + 14));
        assert_eq!(RINGS.cell(agent, 81 + 14), Some(Cell::new(26, 20)));
        // 10 cells east lies beyond the first ring (7 cells): the second ring's block one east (9 cells).
        assert_eq!(RINGS.index(agent, Cell::new(30, 21)), Some(81 + 25 + 13));
        // 40 cells north-east: the third ring's block one north-east of the middle (27 cells each way);
        // its north-east corner block is centred 54 cells each way, off the map, and named moved onto it.
        assert_eq!(RINGS.index(Cell::new(0, 0), Cell::new(40, 40)), Some(81 + 50 + 18));
        assert_eq!(RINGS.index(Cell::new(0, 0), Cell::new(40, 0)), Some(81 + 50 + 13));
        assert_eq!(RINGS.cell(Cell::new(0, 0), 81 + 50 + 24), Some(Cell::new(40, 40)), "moved onto the map");
        // Every cell a ring holds beyond the window is named by a block that holds it.
        let belief = Belief::new(41, 41);
        for y in 0..41 {
            for x in 0..41 {
                let c = Cell::new(x, y);
                let Some(a) = RINGS.index(agent, c) else { panic!("{c} lies within 67 cells") };
                if let Some((ring, b)) = RINGS.block_of_action(a as usize) {
                    let (ox, oy) = block_offset(COARSE_SCALES[ring], b);
                    let half = COARSE_SCALES[ring] as i32 / 2;
                    assert!((x as i32 - 20 - ox).abs() <= half && (y as i32 - 20 - oy).abs() <= half);
                    assert!(RINGS.target(agent, a as usize, GOAL, &belief).is_some());
                }
            }
        }
        // Budgets grow with a far subgoal's distance; a window cell keeps the hierarchy's.
        assert_eq!((RINGS.budget(3, 8, 8), RINGS.budget(81 + 14, 6, 8), RINGS.budget(81 + 60, 36, 8)), (8, 12, 72));
        assert_eq!(RINGS.longest_budget(8), 2 * 2 * (54 + 13));
        assert_eq!(window.longest_budget(8), 8);
    }

    #[test]
    fn far_subgoals_are_never_cells_seen_blocked() {
        let layout = crate::world::sensing::LocalLayout { window: 4, scales: 3, trace: false, crop: 0 };
        let toward_goal = TOWARD_GOAL;
        let mut valid = Vec::new();
        let mut far = 0;
        for (seed, space) in (0..20).flat_map(|seed| [(seed, RINGS), (seed, toward_goal)]) {
            let belief = rocky_belief(seed);
            let goal = Cell::new((seed * 7 % 41) as u16, (seed * 13 % 41) as u16);
            for agent in [Cell::new(20, 20), Cell::new(3, 5), Cell::new(38, 12)] {
                let view = View::capture(&belief, agent, layout);
                let blocked =
                    |c: Cell| view.at(c.x as i32 - agent.x as i32, c.y as i32 - agent.y as i32) == Knowledge::Blocked;
                space.valid(&blocked, &view, agent, 8, &mut valid);
                for a in (0..space.n_actions()).filter(|&a| valid[a]) {
                    let t = space.target(agent, a, goal, &belief).expect("a valid action has a target");
                    assert_ne!(belief.at(t.x as i32, t.y as i32), Knowledge::Blocked, "seed {seed}, action {a}: {t}");
                    assert_ne!(t, agent);
                    if let Some((ring, b)) = space.block_of_action(a) {
                        // The target lies in the action's block, whichever cell of it is chosen.
                        let (ox, oy) = block_offset(COARSE_SCALES[ring], b);
                        let half = COARSE_SCALES[ring] as i32 / 2;
                        let (dx, dy) = (t.x as i32 - agent.x as i32 - ox, t.y as i32 - agent.y as i32 - oy);
                        assert!(dx.abs() <= half && dy.abs() <= half, "seed {seed}, action {a}: {t} outside its block");
                        far += 1;
                    }
                }
                for a in (0..space.n_actions()).filter(|&a| !valid[a]) {
                    if let Some((ring, b)) = space.block_of_action(a) {
                        // An invalid block is the middle one, one inside the window, or seen wholly blocked.
                        let open = space.target(agent, a, goal, &belief).is_some();
                        let named = SubgoalSpace::block_beyond_window(4, ring, b);
                        assert!(!named || !open, "seed {seed}: block {b} of ring {ring} is open and beyond");
                    }
                }
            }
            // The wholly blocked block 9 cells east of the middle is never offered.
            let view = View::capture(&belief, Cell::new(20, 20), layout);
            space.valid(&|_| false, &view, Cell::new(20, 20), 8, &mut valid);
            assert!(!valid[81 + 25 + 13]);
            assert_eq!(space.target(Cell::new(20, 20), 81 + 25 + 13, goal, &belief), None);
        }
        assert!(far > 2000, "far subgoals were offered: {far}");
    }

    #[test]
    fn a_far_subgoal_is_the_open_cell_nearest_its_blocks_centre() {
        let mut b = Belief::new(41, 41);
        let agent = Cell::new(20, 20);
        // Block 14 of the first ring is centred at (26, 20) and covers x 25–27, y 19–21.
        b.mark(Cell::new(26, 20), Knowledge::Blocked);
        b.mark(Cell::new(26, 21), Knowledge::Free);
        assert_eq!(RINGS.target(agent, 81 + 14, GOAL, &b), Some(Cell::new(26, 21)), "known free before unknown");
        b.mark(Cell::new(26, 21), Knowledge::Blocked);
        assert_eq!(
            RINGS.target(agent, 81 + 14, GOAL, &b),
            Some(Cell::new(26, 19)),
            "then the nearest unknown, south first"
        );
    }

    #[test]
    fn a_far_subgoal_toward_the_goal_is_the_open_cell_of_its_block_nearest_the_goal() {
        let space = TOWARD_GOAL;
        let mut b = Belief::new(41, 41);
        let agent = Cell::new(20, 20);
        // Block 14 of the first ring covers x 25–27, y 19–21; the goal lies north-east, beyond it.
        let goal = Cell::new(35, 30);
        assert_eq!(space.target(agent, 81 + 14, goal, &b), Some(Cell::new(27, 21)), "its corner nearest the goal");
        b.mark(Cell::new(27, 21), Knowledge::Blocked);
        b.mark(Cell::new(26, 21), Knowledge::Free);
        b.mark(Cell::new(27, 20), Knowledge::Free);
        // (26, 21) lies 9 and 9 cells short of the goal, (27, 20) 8 and 10: the former is nearer.
        assert_eq!(space.target(agent, 81 + 14, goal, &b), Some(Cell::new(26, 21)), "then the next nearest");
        // A goal inside the block is its own target; one west of the rover pulls to the block's west side.
        assert_eq!(space.target(agent, 81 + 14, Cell::new(25, 19), &b), Some(Cell::new(25, 19)));
        assert_eq!(space.target(agent, 81 + 14, Cell::new(2, 20), &b), Some(Cell::new(25, 20)));
        // A cell action is its cell, whatever the goal.
        assert_eq!(space.target(agent, 40, goal, &b), space.cell(agent, 40));
    }
}
