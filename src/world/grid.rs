//! The grid world: 3 m cells, free or blocked, the four moves, and shortest paths by breadth-first search.
//!
//! Coordinates: `x` is the column (west → east), `y` the row counted from the *bottom* of the map
//! (south → north), so that a cell's centre in metres is `((x + ½)·s, (y + ½)·s)` for cell size `s`
//! in a y-up world frame. "Up" is north, +y.

use std::collections::VecDeque;

use serde::{Deserialize, Serialize};

/// One cell of the grid.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct Cell {
    /// Column, from the west edge.
    pub x: u16,
    /// Row, from the south edge.
    pub y: u16,
}

impl Cell {
    /// The cell at column `x`, row `y`.
    pub const fn new(x: u16, y: u16) -> Self {
        Self { x, y }
    }

    /// Manhattan distance in cells.
    pub fn manhattan(self, other: Cell) -> u32 {
        self.x.abs_diff(other.x) as u32 + self.y.abs_diff(other.y) as u32
    }

    /// Chebyshev distance in cells: the larger of the two axes' (a cell lies in a window of radius r
    /// around another when it is at most r).
    pub fn chebyshev(self, other: Cell) -> u16 {
        self.x.abs_diff(other.x).max(self.y.abs_diff(other.y))
    }

    /// Euclidean distance in cells.
    pub fn euclidean(self, other: Cell) -> f32 {
        let dx = self.x as f32 - other.x as f32;
        let dy = self.y as f32 - other.y as f32;
        (dx * dx + dy * dy).sqrt()
    }
}

/// A cell written `X,Y` (column, row), as the command line takes one.
impl std::str::FromStr for Cell {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let bad =
            || format!("'{s}' is not a cell: write it X,Y, its column from the west edge and its row from the south");
        let (x, y) = s.trim().trim_start_matches('(').trim_end_matches(')').split_once(',').ok_or_else(bad)?;
        let (x, y) = (x.trim().parse().map_err(|_| bad())?, y.trim().parse().map_err(|_| bad())?);
        Ok(Self { x, y })
    }
}

impl std::fmt::Display for Cell {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "({}, {})", self.x, self.y)
    }
}

/// The paper's four discrete moves: 0 up, 1 down, 2 left, 3 right.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[repr(u8)]
pub enum Move {
    /// North, +y.
    Up = 0,
    /// South, −y.
    Down = 1,
    /// West, −x.
    Left = 2,
    /// East, +x.
    Right = 3,
}

impl Move {
    /// All moves in action-index order.
    pub const ALL: [Move; 4] = [Move::Up, Move::Down, Move::Left, Move::Right];

    /// The move of action index `a` (0–3).
    pub fn from_index(a: usize) -> Option<Move> {
        Self::ALL.get(a).copied()
    }

    /// The cell offset of this move.
    pub fn delta(self) -> (i32, i32) {
        match self {
            Move::Up => (0, 1),
            Move::Down => (0, -1),
            Move::Left => (-1, 0),
            Move::Right => (1, 0),
        }
    }
}

/// A rectangular grid of free and blocked cells.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Grid {
    width: u16,
    height: u16,
    blocked: Vec<bool>,
}

/// A numbering of the cells of every map up to `width × height`, row-major by position: per-cell
/// figures kept across the fields of a pool of several sizes share one numbering, so that a cell's slot
/// means the same position on every field. On one map it is that map's own [`Grid::index`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CellFrame {
    width: u16,
    height: u16,
}

impl CellFrame {
    /// The frame of `grid`'s size.
    pub fn of(grid: &Grid) -> Self {
        Self { width: grid.width, height: grid.height }
    }

    /// The smallest frame holding each of `grids` (placed at the south-west corner).
    pub fn covering<'a>(grids: impl IntoIterator<Item = &'a Grid>) -> Self {
        grids.into_iter().fold(Self { width: 0, height: 0 }, |f, g| Self {
            width: f.width.max(g.width),
            height: f.height.max(g.height),
        })
    }

    /// Slots: `width × height`.
    pub fn len(&self) -> usize {
        self.width as usize * self.height as usize
    }

    /// Whether the frame holds no cell.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Columns and rows.
    pub fn size(&self) -> (u16, u16) {
        (self.width, self.height)
    }

    /// The slot of `c`.
    ///
    /// # Panics
    /// If `c` lies outside the frame.
    pub fn index(&self, c: Cell) -> usize {
        assert!(c.x < self.width && c.y < self.height, "cell {c} outside a {}×{} frame", self.width, self.height);
        c.y as usize * self.width as usize + c.x as usize
    }
}

/// Distances in moves from one source cell to every cell (`None`: unreachable or blocked).
#[derive(Clone, Debug)]
pub struct DistanceField {
    width: u16,
    dist: Vec<Option<u32>>,
}

impl Grid {
    /// A grid of `width × height` cells; `blocked[y · width + x]` says whether cell (x, y) is an obstacle.
    ///
    /// # Panics
    /// If `blocked` does not hold `width · height` entries.
    pub fn new(width: u16, height: u16, blocked: Vec<bool>) -> Self {
        assert_eq!(blocked.len(), width as usize * height as usize, "blocked must hold width·height cells");
        Self { width, height, blocked }
    }

    /// Columns.
    pub fn width(&self) -> u16 {
        self.width
    }

    /// Rows.
    pub fn height(&self) -> u16 {
        self.height
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.blocked.len()
    }

    /// Whether the grid has no cells.
    pub fn is_empty(&self) -> bool {
        self.blocked.is_empty()
    }

    /// Whether `c` lies on the grid.
    pub fn contains(&self, c: Cell) -> bool {
        c.x < self.width && c.y < self.height
    }

    /// Row-major index of `c` (row 0 is the south row).
    pub fn index(&self, c: Cell) -> usize {
        c.y as usize * self.width as usize + c.x as usize
    }

    /// The cell of row-major index `i`.
    pub fn cell(&self, i: usize) -> Cell {
        Cell::new((i % self.width as usize) as u16, (i / self.width as usize) as u16)
    }

    /// Whether `c` is an obstacle (cells off the grid count as blocked).
    pub fn is_blocked(&self, c: Cell) -> bool {
        !self.contains(c) || self.blocked[self.index(c)]
    }

    /// Fraction of cells that are obstacles.
    pub fn obstacle_fraction(&self) -> f64 {
        self.blocked.iter().filter(|&&b| b).count() as f64 / self.len().max(1) as f64
    }

    /// The neighbour of `c` in direction `m`, or `None` when it would leave the grid.
    pub fn neighbour(&self, c: Cell, m: Move) -> Option<Cell> {
        let (dx, dy) = m.delta();
        let x = c.x as i32 + dx;
        let y = c.y as i32 + dy;
        (x >= 0 && y >= 0 && x < self.width as i32 && y < self.height as i32).then(|| Cell::new(x as u16, y as u16))
    }

    /// Breadth-first distances (4-connected, through free cells) from `source` to every cell.
    pub fn distances_from(&self, source: Cell) -> DistanceField {
        let mut dist = vec![None; self.len()];
        if self.is_blocked(source) {
            return DistanceField { width: self.width, dist };
        }
        let mut queue = VecDeque::from([source]);
        dist[self.index(source)] = Some(0);
        while let Some(c) = queue.pop_front() {
            let d = dist[self.index(c)].expect("queued cells have a distance");
            for m in Move::ALL {
                if let Some(n) = self.neighbour(c, m) {
                    let i = self.index(n);
                    if !self.blocked[i] && dist[i].is_none() {
                        dist[i] = Some(d + 1);
                        queue.push_back(n);
                    }
                }
            }
        }
        DistanceField { width: self.width, dist }
    }
}

impl DistanceField {
    /// Moves from the source to `c` along a shortest path, or `None` when `c` cannot be reached.
    pub fn get(&self, c: Cell) -> Option<u32> {
        if c.x >= self.width {
            return None; // a row-major index would wrap into the next row
        }
        self.dist.get(c.y as usize * self.width as usize + c.x as usize).copied().flatten()
    }

    /// Every reachable cell, in row-major order.
    pub fn reachable(&self) -> impl Iterator<Item = Cell> + '_ {
        let w = self.width as usize;
        self.dist
            .iter()
            .enumerate()
            .filter(|(_, d)| d.is_some())
            .map(move |(i, _)| Cell::new((i % w) as u16, (i / w) as u16))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 3 × 2, blocked (1, 0): south row `.#.`, north row `...`.
    fn small() -> Grid {
        Grid::new(3, 2, vec![false, true, false, false, false, false])
    }

    #[test]
    fn a_cell_reads_as_written() {
        for text in ["29,19", " 29, 19 ", "(29, 19)"] {
            assert_eq!(text.parse::<Cell>(), Ok(Cell::new(29, 19)), "{text:?}");
        }
        assert_eq!(Cell::new(29, 19).to_string().parse::<Cell>(), Ok(Cell::new(29, 19)), "Display reads back");
        for bad in ["29", "29,", "-1,3", "a,b", "3,4,5", "70000,1"] {
            let e = bad.parse::<Cell>().unwrap_err();
            assert!(e.contains(bad) && e.contains("X,Y"), "{bad:?}: {e}");
        }
    }

    #[test]
    fn distances_between_cells() {
        let (a, b) = (Cell::new(2, 7), Cell::new(5, 3));
        assert_eq!((a.manhattan(b), a.chebyshev(b), b.chebyshev(a)), (7, 4, 4));
        assert!((a.euclidean(b) - 5.0).abs() < 1e-6);
    }

    #[test]
    fn moves_follow_the_documented_axes() {
        let g = small();
        let c = Cell::new(1, 1);
        assert_eq!(g.neighbour(c, Move::Up), None);
        assert_eq!(g.neighbour(c, Move::Down), Some(Cell::new(1, 0)));
        assert_eq!(g.neighbour(c, Move::Left), Some(Cell::new(0, 1)));
        assert_eq!(g.neighbour(c, Move::Right), Some(Cell::new(2, 1)));
        assert!(g.is_blocked(Cell::new(1, 0)) && g.is_blocked(Cell::new(3, 0)));
    }

    #[test]
    fn bfs_goes_around_obstacles() {
        let d = small().distances_from(Cell::new(0, 0));
        assert_eq!(d.get(Cell::new(2, 0)), Some(4));
        assert_eq!(d.get(Cell::new(1, 0)), None);
        assert_eq!(d.reachable().count(), 5);
    }
}
