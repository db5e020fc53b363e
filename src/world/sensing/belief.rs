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
        Self { width, height, cells: vec![Knowledge::Unknown; width as usize * height as usize], known: 0 }
    }

    /// Forgets everything (an episode starts).
    pub fn clear(&mut self) {
        self.cells.fill(Knowledge::Unknown);
        self.known = 0;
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
        if *slot == Knowledge::Unknown {
            self.known += 1;
        }
        if *slot != Knowledge::Blocked {
            *slot = k;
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
        b.clear();
        assert_eq!((b.get(Cell::new(1, 1)), b.known()), (Knowledge::Unknown, 0));
    }
}
