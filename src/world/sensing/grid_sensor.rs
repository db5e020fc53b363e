//! The grid world's sensor: the true state of every cell within range whose line of sight is clear.

use super::belief::{Belief, Knowledge};
use super::config::SensingConfig;
use crate::world::{Cell, Grid};

/// Marks in `belief` what the sensor sees from `at` on `grid`: every cell whose centre lies within
/// `cfg.range` cells of `at`'s, as it truly is, unless (with `cfg.line_of_sight`) an obstacle stands on
/// the segment between the two centres. The seen obstacle itself is seen; the cells behind it are not.
pub fn sense_grid(grid: &Grid, at: Cell, cfg: &SensingConfig, belief: &mut Belief) {
    let r = cfg.range.floor() as i32;
    let r2 = cfg.range * cfg.range;
    let (ax, ay) = (at.x as i32, at.y as i32);
    for y in (ay - r).max(0)..=(ay + r).min(grid.height() as i32 - 1) {
        for x in (ax - r).max(0)..=(ax + r).min(grid.width() as i32 - 1) {
            let (dx, dy) = ((x - ax) as f32, (y - ay) as f32);
            if dx * dx + dy * dy > r2 {
                continue;
            }
            let c = Cell::new(x as u16, y as u16);
            if !cfg.line_of_sight || clear_line(grid, at, c) {
                belief.mark(c, if grid.is_blocked(c) { Knowledge::Blocked } else { Knowledge::Free });
            }
        }
    }
}

/// Whether no obstacle lies strictly between the centres of `from` and `to`: the cells the segment
/// crosses, walked in order. Where it passes exactly through a corner it sees between the two cells
/// beside the corner unless both are blocked.
fn clear_line(grid: &Grid, from: Cell, to: Cell) -> bool {
    let (dx, dy) = (to.x as i32 - from.x as i32, to.y as i32 - from.y as i32);
    let (nx, ny) = (dx.abs(), dy.abs());
    let (sx, sy) = (dx.signum(), dy.signum());
    let (mut x, mut y) = (from.x as i32, from.y as i32);
    let (mut ix, mut iy) = (0, 0);
    let blocked = |x: i32, y: i32| grid.is_blocked(Cell::new(x as u16, y as u16));
    // Integer traversal: the next crossing is a vertical border when (1 + 2ix)·ny < (1 + 2iy)·nx.
    while ix < nx || iy < ny {
        let (tx, ty) = ((1 + 2 * ix) * ny, (1 + 2 * iy) * nx);
        if tx == ty {
            // Through a corner: blocked only when both cells beside it are.
            if blocked(x + sx, y) && blocked(x, y + sy) {
                return false;
            }
            (x, y, ix, iy) = (x + sx, y + sy, ix + 1, iy + 1);
        } else if tx < ty {
            (x, ix) = (x + sx, ix + 1);
        } else {
            (y, iy) = (y + sy, iy + 1);
        }
        if (x, y) == (to.x as i32, to.y as i32) {
            return true;
        }
        if blocked(x, y) {
            return false;
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(rows: &[&str]) -> Grid {
        let h = rows.len();
        let w = rows[0].len();
        // Rows given north first; row y counts from the south.
        let cells = (0..h).flat_map(|y| rows[h - 1 - y].chars().map(|c| c == '#').collect::<Vec<_>>()).collect();
        Grid::new(w as u16, h as u16, cells)
    }

    #[test]
    fn sees_within_range_and_not_behind_an_obstacle() {
        let g = grid(&["........", "........", "..#.....", "........"]);
        let cfg = SensingConfig { range: 3.0, ..SensingConfig::default() };
        let mut b = Belief::new(8, 4);
        sense_grid(&g, Cell::new(0, 1), &cfg, &mut b);
        // (2, 1) is the rock, seen; (3, 1) lies behind it on the same row.
        assert_eq!(b.get(Cell::new(2, 1)), Knowledge::Blocked);
        assert_eq!(b.get(Cell::new(3, 1)), Knowledge::Unknown, "hidden behind the rock");
        assert_eq!(b.get(Cell::new(2, 0)), Knowledge::Free, "a clear slanted line");
        assert_eq!(b.get(Cell::new(3, 0)), Knowledge::Unknown, "√10 > 3: out of range");
        assert_eq!(b.get(Cell::new(4, 1)), Knowledge::Unknown, "out of range");
        assert_eq!(b.get(Cell::new(2, 3)), Knowledge::Free, "√8 < 3");
        assert_eq!(b.get(Cell::new(3, 3)), Knowledge::Unknown, "√13 > 3");
        // Without the line-of-sight rule the hidden cell is seen.
        let mut all = Belief::new(8, 4);
        sense_grid(&g, Cell::new(0, 1), &SensingConfig { line_of_sight: false, ..cfg }, &mut all);
        assert_eq!(all.get(Cell::new(3, 1)), Knowledge::Free);
    }

    #[test]
    fn a_corner_hides_only_between_two_obstacles() {
        let g = grid(&["...", "...", "#.."]);
        let cfg = SensingConfig { range: 3.0, ..SensingConfig::default() };
        let mut b = Belief::new(3, 3);
        // From (1, 0) to (0, 1) the line passes the corner between the rock (0, 0) and the free (1, 1).
        sense_grid(&g, Cell::new(1, 0), &cfg, &mut b);
        assert_eq!(b.get(Cell::new(0, 1)), Knowledge::Free, "one rock beside the corner does not hide");
        let g2 = grid(&["...", "#..", ".#."]);
        let mut b2 = Belief::new(3, 3);
        sense_grid(&g2, Cell::new(0, 0), &cfg, &mut b2);
        assert_eq!(b2.get(Cell::new(1, 1)), Knowledge::Unknown, "both cells beside the corner are rocks");
        assert_eq!(b2.get(Cell::new(0, 1)), Knowledge::Blocked);
    }
}
