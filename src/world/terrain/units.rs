//! Dense ground as the sites are: rocky units among smoother plains, a landing zone the lander's blast
//! cleared, and a start in the largest stretch of open ground.
//!
//! **Why.** At a rock abundance of k = 0.15 spread evenly, the raster margin blocks about 60 % of the
//! cells: past the 4-connected site-percolation threshold (about 59 % free cells are needed), so the free
//! cells fall apart into small islands and no start reaches much of the field. Real dense ground is not
//! even: at Jezero, Perseverance drives the smoother plains between rocky units. So the abundance varies
//! across the field in units, with the preset's published abundance as the field's mean.
//!
//! **Units.** A value-noise field (a random lattice of spacing [`UnitModel::scale`] metres, smoothly
//! interpolated, with a second octave at half the spacing) is read at every cell centre; the highest
//! [`UnitModel::rocky_fraction`] of the cells form the rocky units, the rest the plains. Rocks are drawn
//! twice from the Golombek–Rapp model over the whole field, once at the rocky units' abundance `k_r` and
//! once at the plains' `k_p = plains_ratio · k_r`, and each draw keeps the rocks whose centre lies in its
//! own unit: a Poisson process restricted to a region is the Poisson process of that region, so inside
//! each unit the rocks follow Golombek–Rapp at that unit's k (tested within 10 %). With a share `f` of
//! rocky cells the field's mean abundance is `f·k_r + (1 − f)·k_p`, which `k_r` is solved for to equal the
//! preset's.
//!
//! **Landing zone.** Rocks and craters within [`LandingModel::zone_radius`] metres of the start are
//! removed, as a landing clears its site.
//!
//! **Start.** With [`LandingModel::largest_region`], the start moves to the cell of the largest
//! 4-connected region of free cells (under the raster margin) nearest the configured start, before the
//! landing zone is cleared around it.

use rand::RngExt;
use serde::{Deserialize, Serialize};

use super::field::{Field, cell_centre};
use super::raster::{RasterConfig, rasterise};
use crate::error::Error;
use crate::world::{Cell, Grid};

/// Rocky units among plains (`[units]` of the generator's settings).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct UnitModel {
    /// Whether the rock abundance varies across the field (off: the preset's abundance everywhere).
    pub enabled: bool,
    /// Share of the field's cells in rocky units, in (0, 1).
    pub rocky_fraction: f64,
    /// Typical size of a unit, m: the spacing of the noise lattice.
    pub scale: f64,
    /// The plains' rock abundance as a share of the rocky units', in (0, 1].
    pub plains_ratio: f64,
}

impl Default for UnitModel {
    fn default() -> Self {
        Self { enabled: false, rocky_fraction: 0.35, scale: 60.0, plains_ratio: 0.1 }
    }
}

impl UnitModel {
    /// The rocky units' and the plains' abundance whose area-weighted mean is `k`.
    pub fn abundances(&self, k: f64) -> (f64, f64) {
        let f = self.rocky_fraction;
        let rocky = k / (f + (1.0 - f) * self.plains_ratio);
        (rocky, rocky * self.plains_ratio)
    }

    /// Checks ranges against the field's mean abundance `k`; the error names the setting.
    pub fn validate(&self, k: f64) -> Result<(), Error> {
        let bad = |m: String| Err(Error::Config(m));
        if !(self.rocky_fraction > 0.0 && self.rocky_fraction < 1.0) {
            return bad(format!("units.rocky_fraction must lie in (0, 1), got {}", self.rocky_fraction));
        }
        if !(self.scale.is_finite() && self.scale >= 3.0 && self.scale <= 10_000.0) {
            return bad(format!("units.scale must lie in [3, 10000] m, got {}", self.scale));
        }
        if !(self.plains_ratio > 0.0 && self.plains_ratio <= 1.0) {
            return bad(format!("units.plains_ratio must lie in (0, 1], got {}", self.plains_ratio));
        }
        let (rocky, _) = self.abundances(k);
        if self.enabled && rocky >= 1.0 {
            return bad(format!(
                "units: a mean abundance of {k} needs rocky units at k = {rocky:.2} ≥ 1: raise \
                 units.rocky_fraction or units.plains_ratio"
            ));
        }
        Ok(())
    }
}

/// The landing site (`[landing]` of the generator's settings).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LandingModel {
    /// Rocks and craters within this many metres of the start's centre are removed (0: none).
    pub zone_radius: f64,
    /// Whether the start moves to the largest connected region of free cells.
    pub largest_region: bool,
}

impl Default for LandingModel {
    fn default() -> Self {
        Self { zone_radius: 0.0, largest_region: false }
    }
}

impl LandingModel {
    /// Checks ranges; the error names the setting.
    pub fn validate(&self) -> Result<(), Error> {
        if !(self.zone_radius.is_finite() && (0.0..=1_000.0).contains(&self.zone_radius)) {
            return Err(Error::Config(format!(
                "landing.zone_radius must lie in [0, 1000] m, got {}",
                self.zone_radius
            )));
        }
        Ok(())
    }
}

/// Which cells of a `width × height` field lie in rocky units: row-major, from the south-west corner.
#[derive(Clone, Debug, PartialEq)]
pub struct UnitMap {
    width: u16,
    height: u16,
    cell_size: f32,
    rocky: Vec<bool>,
}

impl UnitMap {
    /// The units of `model` on a field of `width × height` cells of `cell_size` m, from `rng`.
    pub fn draw(model: &UnitModel, width: u16, height: u16, cell_size: f32, rng: &mut impl rand::Rng) -> Self {
        let s = cell_size as f64;
        let noise =
            [Lattice::new(model.scale, width, height, s, rng), Lattice::new(model.scale / 2.0, width, height, s, rng)];
        let values: Vec<f64> = (0..height as usize * width as usize)
            .map(|i| {
                let (x, y) = (((i % width as usize) as f64 + 0.5) * s, ((i / width as usize) as f64 + 0.5) * s);
                noise[0].at(x, y) + 0.5 * noise[1].at(x, y)
            })
            .collect();
        // The threshold that leaves `rocky_fraction` of the cells above it.
        let mut sorted = values.clone();
        sorted.sort_by(f64::total_cmp);
        let rocky_cells = (model.rocky_fraction * values.len() as f64).round() as usize;
        let rocky = match rocky_cells {
            0 => vec![false; values.len()],
            n => {
                let threshold = sorted[values.len() - n.min(values.len())];
                values.iter().map(|&v| v >= threshold).collect()
            }
        };
        Self { width, height, cell_size, rocky }
    }

    /// Whether the cell holding the point `[x, y]` (metres) is rocky; points off the field count as
    /// the nearest cell's.
    pub fn rocky_at(&self, p: [f64; 2]) -> bool {
        let s = self.cell_size as f64;
        let x = ((p[0] / s).floor().max(0.0) as usize).min(self.width as usize - 1);
        let y = ((p[1] / s).floor().max(0.0) as usize).min(self.height as usize - 1);
        self.rocky[y * self.width as usize + x]
    }

    /// Whether `cell` is rocky.
    pub fn is_rocky(&self, cell: Cell) -> bool {
        self.rocky[cell.y as usize * self.width as usize + cell.x as usize]
    }

    /// The share of rocky cells.
    pub fn rocky_fraction(&self) -> f64 {
        self.rocky.iter().filter(|&&r| r).count() as f64 / self.rocky.len() as f64
    }
}

/// Value noise: random values on a square lattice of `spacing` m, interpolated with a smooth step.
struct Lattice {
    spacing: f64,
    columns: usize,
    values: Vec<f64>,
}

impl Lattice {
    fn new(spacing: f64, width: u16, height: u16, cell: f64, rng: &mut impl rand::Rng) -> Self {
        let columns = (width as f64 * cell / spacing).ceil() as usize + 2;
        let rows = (height as f64 * cell / spacing).ceil() as usize + 2;
        let values = (0..columns * rows).map(|_| rng.random_range(0.0..1.0)).collect();
        Self { spacing, columns, values }
    }

    fn at(&self, x: f64, y: f64) -> f64 {
        let (u, v) = (x / self.spacing, y / self.spacing);
        let (i, j) = (u.floor() as usize, v.floor() as usize);
        let smooth = |t: f64| t * t * (3.0 - 2.0 * t);
        let (tx, ty) = (smooth(u - i as f64), smooth(v - j as f64));
        let at = |a: usize, b: usize| self.values[b * self.columns + a];
        let south = at(i, j) + tx * (at(i + 1, j) - at(i, j));
        let north = at(i, j + 1) + tx * (at(i + 1, j + 1) - at(i, j + 1));
        south + ty * (north - south)
    }
}

/// Removes the rocks and craters of `field` that come within `radius` metres of the centre of `start`.
pub fn clear_landing_zone(field: &mut Field, start: Cell, radius: f64) {
    if radius <= 0.0 {
        return;
    }
    let [x, y] = cell_centre(start, field.cell_size);
    let (x, y, r) = (x as f64, y as f64, radius);
    let near = |p: &[f32; 2]| (p[0] as f64 - x).hypot(p[1] as f64 - y) <= r;
    field.rocks.retain(|rock| !rock.vertices.iter().any(near) && !near(&centroid(&rock.vertices)));
    field.craters.retain(|c| (c.centre[0] as f64 - x).hypot(c.centre[1] as f64 - y) > r + c.radius as f64);
}

fn centroid(vertices: &[[f32; 2]]) -> [f32; 2] {
    let n = vertices.len().max(1) as f32;
    let (sx, sy) = vertices.iter().fold((0.0, 0.0), |(a, b), p| (a + p[0], b + p[1]));
    [sx / n, sy / n]
}

/// The cell of the largest 4-connected region of free cells of `grid` nearest `from` (the first such
/// cell in row-major order among the nearest); `None` when every cell is blocked.
pub fn largest_region_cell(grid: &Grid, from: Cell) -> Option<Cell> {
    let (w, h) = (grid.width() as usize, grid.height() as usize);
    let mut region = vec![u32::MAX; w * h];
    let mut sizes: Vec<usize> = Vec::new();
    let mut queue = Vec::new();
    for seed in 0..w * h {
        if region[seed] != u32::MAX || grid.is_blocked(grid.cell(seed)) {
            continue;
        }
        let id = sizes.len() as u32;
        region[seed] = id;
        queue.push(seed);
        let mut size = 0;
        while let Some(i) = queue.pop() {
            size += 1;
            let (x, y) = (i % w, i / w);
            let around = [
                (x > 0).then(|| i - 1),
                (x + 1 < w).then(|| i + 1),
                (y > 0).then(|| i - w),
                (y + 1 < h).then(|| i + w),
            ];
            for j in around.into_iter().flatten() {
                if region[j] == u32::MAX && !grid.is_blocked(grid.cell(j)) {
                    region[j] = id;
                    queue.push(j);
                }
            }
        }
        sizes.push(size);
    }
    let largest = (0..sizes.len()).max_by_key(|&r| (sizes[r], std::cmp::Reverse(r)))? as u32;
    let d2 = |i: usize| {
        let (dx, dy) = ((i % w) as i64 - from.x as i64, (i / w) as i64 - from.y as i64);
        dx * dx + dy * dy
    };
    (0..w * h).filter(|&i| region[i] == largest).min_by_key(|&i| (d2(i), i)).map(|i| grid.cell(i))
}

/// The start of a generated field under `landing`: `start` itself, or with
/// [`LandingModel::largest_region`] the cell of the largest free region nearest it on the field's grid
/// under `raster`.
pub fn place_start(field: &Field, start: Cell, landing: &LandingModel, raster: &RasterConfig) -> Cell {
    if !landing.largest_region {
        return start;
    }
    largest_region_cell(&rasterise(field, raster), start).unwrap_or(start)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn units_cover_their_share_and_keep_the_mean_abundance() {
        let model = UnitModel { enabled: true, ..UnitModel::default() };
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let map = UnitMap::draw(&model, 60, 40, 3.0, &mut rng);
        assert!((map.rocky_fraction() - 0.35).abs() < 0.01, "{}", map.rocky_fraction());
        let (rocky, plains) = model.abundances(0.15);
        assert!((0.35 * rocky + 0.65 * plains - 0.15).abs() < 1e-12);
        assert!((plains / rocky - 0.1).abs() < 1e-12);
        assert!(
            UnitModel { plains_ratio: 0.0, ..model }.validate(0.15).unwrap_err().to_string().contains("plains_ratio")
        );
        let err = UnitModel { rocky_fraction: 0.05, plains_ratio: 0.05, ..model }.validate(0.19).unwrap_err();
        assert!(err.to_string().contains("≥ 1"), "{err}");
    }

    #[test]
    fn the_largest_region_is_found_nearest_the_start() {
        // A wall splits a 6 × 3 grid: two columns west of it, three east (the larger region).
        let mut cells = vec![false; 18];
        for y in 0..3 {
            cells[y * 6 + 2] = true;
        }
        let g = Grid::new(6, 3, cells);
        assert_eq!(largest_region_cell(&g, Cell::new(0, 0)), Some(Cell::new(3, 0)));
        assert_eq!(largest_region_cell(&g, Cell::new(5, 2)), Some(Cell::new(5, 2)));
        assert_eq!(largest_region_cell(&Grid::new(2, 1, vec![true, true]), Cell::new(0, 0)), None);
    }
}
