//! Rasterisation: the occupancy grid of a continuous [`Field`].
//!
//! A cell is blocked when an obstacle shape intersects the cell's square grown by
//! [`RasterConfig::margin`] on every side, tested with exact shape queries (convex polygon or disc
//! against a box), not by sampling points. The margin is how much of the rover's footprint beyond the
//! cell counts: a rover of 3.0 m × 2.7 m turning in place on a cell centre sweeps a disc of radius
//! ½·√(3.0² + 2.7²) ≈ 2.02 m, 0.52 m past a 3 m cell's edge, and a move arrives within the drive's
//! position tolerance (0.1 m) of the centre, so the default 0.65 m blocks every cell in which turning
//! could touch a rock. A margin of 0 blocks only the cells an obstacle enters, and leaves moves that
//! graze a rock to the physics world to judge.

use rapier2d::math::{Pose, Vector};
use rapier2d::parry::query::intersection_test;
use rapier2d::parry::shape::Cuboid;
use serde::{Deserialize, Serialize};

use super::field::Field;
use crate::error::Error;
use crate::world::Grid;

/// How a field becomes a grid.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RasterConfig {
    /// Metres beyond each cell edge an obstacle still blocks the cell (the rover's turning sweep).
    pub margin: f32,
    /// Rocks lower than this (metres) are driven over: neither blocked cells nor colliders. The rover's
    /// ground clearance; the physics world uses the same value so that both worlds see the same rocks.
    pub hazard_height: f32,
}

impl Default for RasterConfig {
    fn default() -> Self {
        Self { margin: 0.65, hazard_height: 0.35 }
    }
}

impl RasterConfig {
    /// Checks ranges; the error names the setting.
    pub fn validate(&self, cell_size: f32) -> Result<(), Error> {
        if !(self.margin.is_finite() && self.margin >= 0.0 && self.margin < cell_size) {
            return Err(Error::Config(format!(
                "physics.raster.margin must lie in [0, cell size {cell_size} m), got {}",
                self.margin
            )));
        }
        if !(self.hazard_height.is_finite() && self.hazard_height >= 0.0) {
            return Err(Error::Config(format!(
                "physics.raster.hazard_height must be at least 0, got {}",
                self.hazard_height
            )));
        }
        Ok(())
    }
}

/// The grid of `field` under `cfg`.
pub fn rasterise(field: &Field, cfg: &RasterConfig) -> Grid {
    let (w, h) = field.cells();
    let s = field.cell_size;
    let mut blocked = vec![false; w as usize * h as usize];
    let cell_box = Cuboid::new(Vector::splat(s / 2.0 + cfg.margin));
    let range = |lo: f32, hi: f32, n: u16| {
        let a = ((lo - cfg.margin) / s).floor().max(0.0) as usize;
        let b = (((hi + cfg.margin) / s).floor().max(0.0) as usize).min(n as usize - 1);
        a..=b
    };
    for o in field.obstacles(cfg.hazard_height) {
        let aabb = o.shape.compute_aabb(&o.pose);
        for y in range(aabb.mins.y, aabb.maxs.y, h) {
            for x in range(aabb.mins.x, aabb.maxs.x, w) {
                let i = y * w as usize + x;
                if blocked[i] {
                    continue;
                }
                let centre = Pose::from_translation(Vector::new((x as f32 + 0.5) * s, (y as f32 + 0.5) * s));
                blocked[i] =
                    intersection_test(&centre, &cell_box, &o.pose, o.shape.as_ref()).is_ok_and(|r| r.intersecting);
            }
        }
    }
    Grid::new(w, h, blocked)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::Cell;
    use crate::world::terrain::Rock;

    #[test]
    fn a_rock_blocks_the_cells_it_enters_and_those_within_the_margin() {
        let mut f = Field::empty("t", 5, 5, 3.0, Cell::new(0, 0));
        // A rock in cell (2, 2) reaching to 0.3 m of cell (3, 2)'s west edge at x = 9.
        f.rocks.push(Rock { vertices: vec![[7.0, 7.0], [8.7, 7.0], [8.7, 8.0], [7.0, 8.0]], height: 1.0 });
        let tight = rasterise(&f, &RasterConfig { margin: 0.0, ..RasterConfig::default() });
        let wide = rasterise(&f, &RasterConfig::default());
        assert!(tight.is_blocked(Cell::new(2, 2)) && !tight.is_blocked(Cell::new(3, 2)));
        assert!(wide.is_blocked(Cell::new(2, 2)) && wide.is_blocked(Cell::new(3, 2)));
        assert!(!wide.is_blocked(Cell::new(1, 2)), "1 m away from the rock");
        let low = rasterise(&f, &RasterConfig { hazard_height: 1.5, ..RasterConfig::default() });
        assert!(!low.is_blocked(Cell::new(2, 2)), "a rock lower than the hazard height is driven over");
    }
}
