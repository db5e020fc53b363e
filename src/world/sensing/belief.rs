//! The belief map: what the rover knows of each cell in the episode so far.

use serde::{Deserialize, Serialize};

use crate::world::Cell;

/// What the rover knows of one cell.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[repr(u8)]
pub enum Knowledge {
    /// Not sensed yet.
    #[default]
    Unknown = 0,
    /// Sensed, traversable.
    Free = 1,
    /// Sensed, an obstacle (or off the map).
    Blocked = 2,
}

/// The belief map of one episode over a `width × height` map.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Belief {
    width: u16,
    height: u16,
    cells: Vec<Knowledge>,
    known: usize,
    /// The rover's visits per cell this episode (saturating): its trace.
    visits: Vec<u8>,
    /// Per row, running counts of the known, blocked and visited cells west of each column: a block's
    /// counts in one lookup per row (the local observation's coarse rings), kept as cells change.
    rows: RowCounts,
}

/// Running counts along each row of a `width × height` map: `counts[c][y·(width + 1) + x]` is the number
/// of cells of row `y` west of column `x` in channel `c` (known, blocked, visited). A change of one cell
/// costs one pass along its row east of it; a block of `s` rows then costs `2s` lookups, not `s²`.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
struct RowCounts {
    stride: usize,
    counts: [Vec<u32>; 3],
}

impl RowCounts {
    fn new(width: u16, height: u16) -> Self {
        let stride = width as usize + 1;
        let n = stride * height as usize;
        Self { stride, counts: [vec![0; n], vec![0; n], vec![0; n]] }
    }

    fn clear(&mut self) {
        self.counts.iter_mut().for_each(|c| c.fill(0));
    }

    /// One more cell of `channel` at `(x, y)`.
    fn add(&mut self, channel: usize, x: u16, y: u16) {
        let row = y as usize * self.stride;
        self.counts[channel][row + x as usize + 1..row + self.stride].iter_mut().for_each(|c| *c += 1);
    }

    /// Cells of each channel in row `y`, columns `x0..x1` (on the map).
    fn span(&self, y: usize, x0: usize, x1: usize) -> [u32; 3] {
        let row = y * self.stride;
        self.counts.each_ref().map(|c| c[row + x1] - c[row + x0])
    }
}

/// What a block of cells holds: blocked (off the map counts), unknown, visited.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct BlockCounts {
    /// Cells blocked, or off the map.
    pub blocked: u32,
    /// Cells on the map not sensed yet.
    pub unknown: u32,
    /// Cells the rover has visited this episode.
    pub visited: u32,
}

impl Belief {
    /// Cells of the map it covers.
    pub fn len(&self) -> usize {
        self.cells.len()
    }

    /// Whether it covers no cell (never: a map has at least one).
    pub fn is_empty(&self) -> bool {
        self.cells.is_empty()
    }

    /// Every cell of a `width × height` map unknown.
    pub fn new(width: u16, height: u16) -> Self {
        let n = width as usize * height as usize;
        let rows = RowCounts::new(width, height);
        Self { width, height, cells: vec![Knowledge::Unknown; n], known: 0, visits: vec![0; n], rows }
    }

    /// The counts of the cells with columns `x0..=x1` and rows `y0..=y1` (signed: the block may reach
    /// past the border, where every cell counts as blocked).
    pub fn block(&self, x0: i32, x1: i32, y0: i32, y1: i32) -> BlockCounts {
        let total = ((x1 - x0 + 1) * (y1 - y0 + 1)) as u32;
        let (cx0, cx1) = (x0.max(0), x1.min(self.width as i32 - 1));
        let (cy0, cy1) = (y0.max(0), y1.min(self.height as i32 - 1));
        if cx0 > cx1 || cy0 > cy1 {
            return BlockCounts { blocked: total, ..BlockCounts::default() };
        }
        let [mut known, mut blocked, mut visited] = [0u32; 3];
        for y in cy0..=cy1 {
            let [k, b, v] = self.rows.span(y as usize, cx0 as usize, cx1 as usize + 1);
            (known, blocked, visited) = (known + k, blocked + b, visited + v);
        }
        let on_map = ((cx1 - cx0 + 1) * (cy1 - cy0 + 1)) as u32;
        BlockCounts { blocked: blocked + total - on_map, unknown: on_map - known, visited }
    }

    /// Forgets everything, the trace with it (an episode starts).
    pub fn clear(&mut self) {
        self.cells.fill(Knowledge::Unknown);
        self.visits.fill(0);
        self.rows.clear();
        self.known = 0;
    }

    /// Counts a visit of the rover to `cell` (ignored off the map).
    pub fn visit(&mut self, cell: Cell) {
        if cell.x < self.width && cell.y < self.height {
            let v = &mut self.visits[cell.y as usize * self.width as usize + cell.x as usize];
            if *v == 0 {
                self.rows.add(2, cell.x, cell.y);
            }
            *v = v.saturating_add(1);
        }
    }

    /// The rover's visits to column `x`, row `y` this episode (0 off the map).
    pub fn visits_at(&self, x: i32, y: i32) -> u8 {
        if x < 0 || y < 0 || x >= self.width as i32 || y >= self.height as i32 {
            return 0;
        }
        self.visits[y as usize * self.width as usize + x as usize]
    }

    /// Columns of the map.
    pub fn width(&self) -> u16 {
        self.width
    }

    /// Rows of the map.
    pub fn height(&self) -> u16 {
        self.height
    }

    /// What is known of column `x`, row `y` (signed, so that a window may reach past the border): off
    /// the map is blocked.
    pub fn at(&self, x: i32, y: i32) -> Knowledge {
        if x < 0 || y < 0 || x >= self.width as i32 || y >= self.height as i32 {
            return Knowledge::Blocked;
        }
        self.cells[y as usize * self.width as usize + x as usize]
    }

    /// What is known of `cell` (blocked when off the map).
    pub fn get(&self, cell: Cell) -> Knowledge {
        self.at(cell.x as i32, cell.y as i32)
    }

    /// Records what was sensed of `cell` (ignored off the map). A cell once seen blocked stays blocked:
    /// a ray may pass through the free part of a cell whose rock another ray hits.
    pub fn mark(&mut self, cell: Cell, k: Knowledge) {
        if cell.x >= self.width || cell.y >= self.height || k == Knowledge::Unknown {
            return;
        }
        let slot = &mut self.cells[cell.y as usize * self.width as usize + cell.x as usize];
        let before = *slot;
        if before == Knowledge::Unknown {
            self.known += 1;
            self.rows.add(0, cell.x, cell.y);
        }
        if before != Knowledge::Blocked {
            *slot = k;
            if k == Knowledge::Blocked {
                self.rows.add(1, cell.x, cell.y);
            }
        }
    }

    /// Cells sensed so far.
    pub fn known(&self) -> usize {
        self.known
    }

    /// Every cell's knowledge, row-major from the south-west corner.
    pub fn cells(&self) -> &[Knowledge] {
        &self.cells
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blocked_wins_and_clear_forgets() {
        let mut b = Belief::new(3, 2);
        assert_eq!(b.at(-1, 0), Knowledge::Blocked);
        assert_eq!(b.at(0, 2), Knowledge::Blocked);
        assert_eq!(b.get(Cell::new(1, 1)), Knowledge::Unknown);
        b.mark(Cell::new(1, 1), Knowledge::Blocked);
        b.mark(Cell::new(1, 1), Knowledge::Free);
        b.mark(Cell::new(0, 0), Knowledge::Free);
        b.mark(Cell::new(7, 0), Knowledge::Free);
        assert_eq!(
            (b.get(Cell::new(1, 1)), b.get(Cell::new(0, 0)), b.known()),
            (Knowledge::Blocked, Knowledge::Free, 2)
        );
        b.visit(Cell::new(0, 0));
        b.visit(Cell::new(0, 0));
        b.visit(Cell::new(9, 9));
        assert_eq!((b.visits_at(0, 0), b.visits_at(-1, 0)), (2, 0));
        b.clear();
        assert_eq!((b.get(Cell::new(1, 1)), b.known()), (Knowledge::Unknown, 0));
        assert_eq!(b.visits_at(0, 0), 0, "the trace is cleared with the belief");
    }

    /// A block's counts from the running row counts are the cells' counts, on and off the map.
    #[test]
    fn block_counts_are_the_cells_counts() {
        let mut b = Belief::new(7, 5);
        let mut rng = 12345u64;
        for _ in 0..40 {
            rng = rng.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            let (x, y, k) = ((rng >> 33) % 7, (rng >> 40) % 5, (rng >> 50) % 4);
            let cell = Cell::new(x as u16, y as u16);
            match k {
                0 => b.mark(cell, Knowledge::Free),
                1 => b.mark(cell, Knowledge::Blocked),
                _ => b.visit(cell),
            }
        }
        for (x0, x1, y0, y1) in [(0, 6, 0, 4), (-2, 2, -1, 1), (3, 9, 2, 6), (-5, -1, 0, 2), (2, 2, 3, 3)] {
            let mut want = BlockCounts::default();
            for y in y0..=y1 {
                for x in x0..=x1 {
                    match b.at(x, y) {
                        Knowledge::Blocked => want.blocked += 1,
                        Knowledge::Unknown => want.unknown += 1,
                        Knowledge::Free => {}
                    }
                    want.visited += (b.visits_at(x, y) > 0) as u32;
                }
            }
            assert_eq!(b.block(x0, x1, y0, y1), want, "block x {x0}..={x1}, y {y0}..={y1}");
        }
        b.clear();
        assert_eq!(b.block(0, 6, 0, 4), BlockCounts { unknown: 35, ..BlockCounts::default() });
    }
}
