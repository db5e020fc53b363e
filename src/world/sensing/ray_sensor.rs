//! The physics world's sensor: a fan of ray casts becomes belief. A ray's hit marks blocked every cell
//! that the rock it hit blocks on the grid — the cells whose square grown by the rasteriser's margin
//! holds the hit point — and the cells it passed through free; what no ray reached stays unknown.

use super::belief::{Belief, Knowledge};
use crate::world::Cell;

/// Marks in `belief` what the rays seen from `origin` (metres, world frame) say: each `(angle, distance)`
/// is one ray, `distance < max_range` a hit. `cell_size` is the terrain's, in metres; `margin` the
/// rasteriser's ([`RasterConfig::margin`](crate::world::terrain::RasterConfig::margin)), so that a rock
/// blocks in the belief the cells it blocks on the grid (a rock just past a cell's edge blocks it too:
/// turning on that cell's centre would touch it).
pub fn sense_rays(
    belief: &mut Belief,
    origin: [f32; 2],
    rays: impl IntoIterator<Item = (f32, f32)>,
    max_range: f32,
    cell_size: f32,
    margin: f32,
) {
    let cell_of = |p: [f32; 2]| -> Option<Cell> {
        let (x, y) = ((p[0] / cell_size).floor(), (p[1] / cell_size).floor());
        (x >= 0.0 && y >= 0.0 && x < u16::MAX as f32 && y < u16::MAX as f32).then(|| Cell::new(x as u16, y as u16))
    };
    if let Some(c) = cell_of(origin) {
        belief.mark(c, Knowledge::Free);
    }
    // Steps of an eighth of a cell: a ray cannot cross a cell's corner region unsampled by more than
    // that.
    let step = cell_size / 8.0;
    for (angle, distance) in rays {
        let (dx, dy) = (angle.cos(), angle.sin());
        let at = |t: f32| [origin[0] + dx * t, origin[1] + dy * t];
        let hit = distance < max_range;
        let free_until = distance.min(max_range);
        let mut t = 0.0;
        while t < free_until {
            if let Some(c) = cell_of(at(t)) {
                belief.mark(c, Knowledge::Free);
            }
            t += step;
        }
        if hit {
            // Blocked wins over the free marks above: every cell whose grown square holds the hit.
            let p = at(distance + 1e-3);
            for dx in [-margin, 0.0, margin] {
                for dy in [-margin, 0.0, margin] {
                    if let Some(c) = cell_of([p[0] + dx, p[1] + dy]) {
                        belief.mark(c, Knowledge::Blocked);
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_hit_blocks_its_cell_and_frees_the_way_to_it() {
        let mut b = Belief::new(6, 3);
        // From the centre of (0, 1) east: a hit 7.5 m away lies in cell (2, 1) (3 m cells); a ray north
        // reaching its full range of 4 m frees (0, 2) and hits nothing.
        sense_rays(&mut b, [1.5, 4.5], [(0.0, 7.5), (std::f32::consts::FRAC_PI_2, 4.0)], 4.0, 3.0, 0.5);
        assert_eq!(b.get(Cell::new(0, 1)), Knowledge::Free);
        assert_eq!(b.get(Cell::new(1, 1)), Knowledge::Free);
        assert_eq!(b.get(Cell::new(0, 2)), Knowledge::Free);
        assert_eq!(b.get(Cell::new(2, 1)), Knowledge::Unknown, "7.5 m lies beyond the 4 m range: not a hit");
        sense_rays(&mut b, [1.5, 4.5], [(0.0, 3.5)], 15.0, 3.0, 0.5);
        assert_eq!(b.get(Cell::new(1, 1)), Knowledge::Blocked, "a hit in a cell once seen free blocks it");
        assert_eq!(b.get(Cell::new(3, 1)), Knowledge::Unknown, "nothing beyond a hit");
        // A hit 0.3 m past the edge of (1, 1) into (2, 1), margin 0.5: both cells are blocked, as the
        // rasteriser blocks a cell a rock comes within its margin of.
        let mut b = Belief::new(6, 3);
        sense_rays(&mut b, [1.5, 4.5], [(0.0, 4.8)], 15.0, 3.0, 0.5);
        assert_eq!((b.get(Cell::new(1, 1)), b.get(Cell::new(2, 1))), (Knowledge::Blocked, Knowledge::Blocked));
        assert_eq!(b.get(Cell::new(0, 1)), Knowledge::Free);
    }
}
