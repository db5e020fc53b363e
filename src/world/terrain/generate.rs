//! Procedurally generated Mars-like fields: rocks from the Golombek–Rapp size-frequency model, craters from
//! a power-law size-frequency distribution (with the rocks their ejecta bring), sand patches, and presets
//! named after landing sites.
//!
//! **Rocks.** Golombek & Rapp (1997, "Size-frequency distributions of rocks on Mars and Earth analog
//! sites", JGR 102(E2)) fit the cumulative fractional area covered by rocks of diameter ≥ D as
//! F_k(D) = k·exp(−q(k)·D), q(k) = 1.79 + 0.152/k, D in metres, k the total rock abundance. With a rock
//! of diameter D covering πD²/4, the number of rocks per m² per metre of diameter is the area density
//! −dF/dD = k·q·e^(−qD) divided by that area:
//!
//! n(D) = 4·k·q·e^(−qD) / (π·D²).
//!
//! Its integral diverges as D → 0, so rocks are drawn between `d_min` and `d_max` only: their number in
//! an area A is Poisson with mean A·∫n(D)dD over that range, and each diameter is drawn from n(D) by
//! inverting its tabulated cumulative integral ([`RockSizes`]). A rock's outline is an irregular convex
//! polygon scaled to area πD²/4 exactly, so the drawn rocks reproduce F_k(D) for D ≥ `d_min` (tested to
//! 10 %). The model counts area, not rocks: reading an area fraction as a rock count is a known mistake
//! this derivation avoids. Placement is uniform (a Poisson process) or clustered (a Thomas process:
//! Poisson parents, each rock offset from a random parent by a Gaussian of `cluster_radius`), which keeps
//! the count and the size distribution and only groups the rocks. A rock is `height_ratio`·D high
//! (≈ D/2, jittered); rocks lower than the rover can drive over are kept in the file but are no obstacle
//! ([`super::RasterConfig::hazard_height`]).
//!
//! **Craters.** The cumulative number of craters of diameter ≥ D per area follows N(>D) ∝ D^(−b) (b = 2
//! near equilibrium, Trask 1966): `density` craters of at least `d_min` per km², diameters drawn from the
//! power law truncated to [`d_min`, `d_max`] by inverting its CDF. A share `rim_fraction` of them has an
//! impassable raised rim (`rim_width_fraction`·D wide) around a crossable floor, the others an impassable
//! interior. With `ejecta`, each crater adds rocks at abundance `ejecta_abundance` in the annulus from its
//! rim to twice its radius (ejecta blankets are rockier than the plains around them).
//!
//! **Sand** patches are irregular convex blobs covering about `cover` of the field, each with a slip level
//! drawn in [`slip_min`, `slip_max`].
//!
//! The start cell is always free: rocks and craters that would block it (under the raster margin) are
//! removed. Each part draws from its own stream of the seed, so that changing one part's settings leaves
//! the others where they were; the same seed and settings give a byte-identical field file.

use rand::{Rng, RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal, Poisson};
use rapier2d::math::{Pose, Vector};
use rapier2d::parry::query::intersection_test;
use rapier2d::parry::shape::{ConvexPolygon, Cuboid};
use serde::{Deserialize, Serialize};

use super::field::{Crater, CraterObstacle, Field, Point, Rock, SandPatch, cell_centre};
use super::raster::RasterConfig;
use super::rocks::RockSizes;
use super::units::{LandingModel, UnitMap, UnitModel, clear_landing_zone, place_start};
use crate::error::Error;
use crate::world::Cell;

/// How rocks are placed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Placement {
    /// A Poisson process: every position equally likely, independently.
    #[default]
    Uniform,
    /// A Thomas process: rocks gathered around Poisson parents.
    Clustered,
}

/// The rock population.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RockModel {
    /// Total rock abundance k (fractional area of all rocks), in (0, 1).
    pub abundance: f64,
    /// Smallest diameter drawn, m (the model's count diverges below any bound).
    pub d_min: f64,
    /// Largest diameter drawn, m.
    pub d_max: f64,
    /// Height as a share of the diameter.
    pub height_ratio: f64,
    /// Relative jitter of the height (± this share).
    pub height_jitter: f64,
    /// Uniform or clustered.
    pub placement: Placement,
    /// Clustered: mean rocks per cluster.
    pub cluster_size: f64,
    /// Clustered: standard deviation of a rock's offset from its cluster's centre, m.
    pub cluster_radius: f64,
    /// Fewest and most outline vertices of a rock.
    pub vertices: [u32; 2],
    /// How far an outline's radii stray from round (0: a regular polygon; at most 0.6).
    pub irregularity: f64,
}

impl Default for RockModel {
    fn default() -> Self {
        Self {
            abundance: 0.05,
            d_min: 0.5,
            d_max: 4.0,
            height_ratio: 0.5,
            height_jitter: 0.2,
            placement: Placement::Uniform,
            cluster_size: 8.0,
            cluster_radius: 4.0,
            vertices: [6, 9],
            irregularity: 0.35,
        }
    }
}

/// The crater population.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CraterModel {
    /// Craters of diameter ≥ `d_min` per km².
    pub density: f64,
    /// b of N(>D) ∝ D^−b.
    pub slope: f64,
    /// Smallest diameter drawn, m.
    pub d_min: f64,
    /// Largest diameter drawn, m.
    pub d_max: f64,
    /// Share of craters with an impassable rim (the others: an impassable interior).
    pub rim_fraction: f64,
    /// Rim width as a share of the diameter.
    pub rim_width_fraction: f64,
    /// Whether craters bring ejecta rocks.
    pub ejecta: bool,
    /// Rock abundance k of the ejecta, in the annulus from the rim to twice the radius.
    pub ejecta_abundance: f64,
}

impl Default for CraterModel {
    fn default() -> Self {
        Self {
            density: 100.0,
            slope: 2.0,
            d_min: 6.0,
            d_max: 60.0,
            rim_fraction: 0.5,
            rim_width_fraction: 0.12,
            ejecta: true,
            ejecta_abundance: 0.1,
        }
    }
}

/// Sand patches.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SandModel {
    /// Share of the field about covered by sand.
    pub cover: f64,
    /// Smallest and largest patch diameter, m.
    pub d_min: f64,
    /// Largest patch diameter, m.
    pub d_max: f64,
    /// Lowest slip level of a patch.
    pub slip_min: f64,
    /// Highest slip level of a patch.
    pub slip_max: f64,
}

impl Default for SandModel {
    fn default() -> Self {
        Self { cover: 0.1, d_min: 6.0, d_max: 24.0, slip_min: 0.3, slip_max: 0.8 }
    }
}

/// Everything the generator needs besides the seed.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GeneratorConfig {
    /// Columns and rows of 3 m cells.
    pub cells: [u16; 2],
    /// Edge of a cell, m.
    pub cell_size: f32,
    /// The start cell (kept free).
    pub start: [u16; 2],
    /// Rocks.
    pub rocks: RockModel,
    /// Craters.
    pub craters: CraterModel,
    /// Sand.
    pub sand: SandModel,
    /// Rocky units among plains (off: the rock abundance is the same everywhere).
    pub units: UnitModel,
    /// The landing zone and where the start goes.
    pub landing: LandingModel,
}

impl Default for GeneratorConfig {
    fn default() -> Self {
        Self {
            cells: [30, 30],
            cell_size: super::CELL_SIZE_M,
            start: [0, 0],
            rocks: RockModel::default(),
            craters: CraterModel::default(),
            sand: SandModel::default(),
            units: UnitModel::default(),
            landing: LandingModel::default(),
        }
    }
}

/// A landing site's published rock abundance, with crater and sand settings of its kind of plain.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Preset {
    /// Its name on the command line.
    pub name: &'static str,
    /// Rock abundance k (the field's mean, with units).
    pub abundance: f64,
    /// Craters ≥ 6 m per km².
    pub crater_density: f64,
    /// Sand cover.
    pub sand_cover: f64,
    /// Where the abundance comes from.
    pub source: &'static str,
    /// Whether the ground is dense enough to come in rocky units among plains, with a cleared landing
    /// zone and the start in the largest free region ([`UnitModel`], [`LandingModel`]): evenly spread,
    /// its rocks would wall the start in.
    pub dense: bool,
}

/// The landing zone's radius of the dense presets, m: about the area a landing's blast clears.
pub const DENSE_LANDING_ZONE_M: f64 = 9.0;

/// The site presets.
pub const PRESETS: [Preset; 5] = [
    Preset {
        name: "phoenix",
        abundance: 0.02,
        crater_density: 30.0,
        sand_cover: 0.05,
        source: "Phoenix landing site, ≈ 2 % (Golombek et al. 2008, JGR 113)",
        dense: false,
    },
    Preset {
        name: "insight",
        abundance: 0.03,
        crater_density: 150.0,
        sand_cover: 0.15,
        source: "InSight, Homestead hollow, ≈ 1–3 % (Golombek et al. 2020, Nat. Commun. 11)",
        dense: false,
    },
    Preset {
        name: "gusev",
        abundance: 0.05,
        crater_density: 100.0,
        sand_cover: 0.1,
        source: "Spirit, Gusev crater plains, ≈ 5 % (Golombek et al. 2006, JGR 111)",
        dense: false,
    },
    Preset {
        name: "jezero",
        abundance: 0.15,
        crater_density: 60.0,
        sand_cover: 0.1,
        source: "Perseverance, Jezero crater floor, ≈ 15–20 % in its rocky units",
        dense: true,
    },
    Preset {
        name: "pathfinder",
        abundance: 0.19,
        crater_density: 40.0,
        sand_cover: 0.05,
        source: "Mars Pathfinder, Ares Vallis, ≈ 19 % (Golombek et al. 1999, JGR 104)",
        dense: true,
    },
];

impl GeneratorConfig {
    /// The settings of the preset `name` on `cells`.
    pub fn preset(name: &str) -> Result<Self, Error> {
        let p = PRESETS.iter().find(|p| p.name == name).ok_or_else(|| Error::Unknown {
            what: "terrain preset",
            given: name.to_string(),
            valid: PRESETS.map(|p| p.name).join(", "),
        })?;
        let mut cfg = Self::default();
        cfg.rocks.abundance = p.abundance;
        cfg.craters.density = p.crater_density;
        cfg.sand.cover = p.sand_cover;
        if p.dense {
            cfg.units.enabled = true;
            cfg.landing = LandingModel { zone_radius: DENSE_LANDING_ZONE_M, largest_region: true };
        }
        Ok(cfg)
    }

    /// The rocky units of field `seed`, as the generator draws them; `None` when units are off.
    pub fn unit_map(&self, seed: u64) -> Option<UnitMap> {
        let [w, h] = self.cells;
        self.units.enabled.then(|| UnitMap::draw(&self.units, w, h, self.cell_size, &mut stream(seed, 6)))
    }

    /// Checks ranges; the error names the setting.
    pub fn validate(&self) -> Result<(), Error> {
        let bad = |m: String| Err(Error::Config(m));
        let [w, h] = self.cells;
        if w == 0 || h == 0 {
            return bad(format!("cells must be at least 1×1, got {w}×{h}"));
        }
        if self.start[0] >= w || self.start[1] >= h {
            return bad(format!("start ({}, {}) lies outside the {w}×{h} cells", self.start[0], self.start[1]));
        }
        if !(self.cell_size.is_finite() && self.cell_size > 0.0) {
            return bad(format!("cell_size must be positive, got {}", self.cell_size));
        }
        let r = &self.rocks;
        if !(r.abundance > 0.0 && r.abundance < 1.0) {
            return bad(format!("rocks.abundance (rock abundance k) must lie in (0, 1), got {}", r.abundance));
        }
        if !(r.d_min > 0.0 && r.d_min.is_finite() && r.d_max.is_finite()) {
            return bad(format!("rocks.d_min must be positive, got {}", r.d_min));
        }
        if r.d_min >= r.d_max {
            return bad(format!("rocks.d_min ({} m) must be below rocks.d_max ({} m)", r.d_min, r.d_max));
        }
        if !(r.height_ratio > 0.0 && (0.0..1.0).contains(&r.height_jitter)) {
            return bad("rocks.height_ratio must be positive and rocks.height_jitter in [0, 1)".into());
        }
        if !(r.cluster_size >= 1.0 && r.cluster_radius > 0.0) {
            return bad("rocks.cluster_size must be at least 1 and rocks.cluster_radius positive".into());
        }
        if r.vertices[0] < 3 || r.vertices[0] > r.vertices[1] || r.vertices[1] > 32 {
            return bad(format!("rocks.vertices must be [min, max] with 3 ≤ min ≤ max ≤ 32, got {:?}", r.vertices));
        }
        if !(0.0..=0.6).contains(&r.irregularity) {
            return bad(format!("rocks.irregularity must lie in [0, 0.6], got {}", r.irregularity));
        }
        let c = &self.craters;
        if !(c.density >= 0.0 && c.density.is_finite() && c.slope > 0.0) {
            return bad("craters.density must be at least 0 and craters.slope positive".into());
        }
        if !(c.d_min > 0.0 && c.d_min < c.d_max && c.d_max.is_finite()) {
            return bad(format!(
                "craters.d_min ({} m) must be positive and below craters.d_max ({} m)",
                c.d_min, c.d_max
            ));
        }
        if !((0.0..=1.0).contains(&c.rim_fraction) && c.rim_width_fraction > 0.0 && c.rim_width_fraction <= 0.5) {
            return bad("craters.rim_fraction must lie in [0, 1] and craters.rim_width_fraction in (0, 0.5]".into());
        }
        if !(0.0..1.0).contains(&c.ejecta_abundance) {
            return bad(format!("craters.ejecta_abundance must lie in [0, 1), got {}", c.ejecta_abundance));
        }
        let s = &self.sand;
        if !((0.0..=1.0).contains(&s.cover) && s.d_min > 0.0 && s.d_min <= s.d_max && s.d_max.is_finite()) {
            return bad("sand.cover must lie in [0, 1] and 0 < sand.d_min ≤ sand.d_max".into());
        }
        if !(0.0 <= s.slip_min && s.slip_min <= s.slip_max && s.slip_max <= 1.0) {
            return bad("sand.slip_min and sand.slip_max must satisfy 0 ≤ slip_min ≤ slip_max ≤ 1".into());
        }
        self.units.validate(r.abundance)?;
        self.landing.validate()
    }
}

/// The random stream of one part of the field.
fn stream(seed: u64, part: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(part);
    rng
}

/// A Poisson draw of mean `mean` (0 for a mean of 0).
fn poisson(rng: &mut impl Rng, mean: f64) -> u64 {
    if mean <= 0.0 {
        return 0;
    }
    Poisson::new(mean).map_or(0, |p| p.sample(rng) as u64)
}

/// Rounds to the millimetre, so that files stay short and every platform prints the same digits.
fn mm(v: f64) -> f32 {
    ((v * 1000.0).round() / 1000.0) as f32
}

/// An irregular convex outline of area π·d²/4 around `centre`.
fn outline(rng: &mut impl Rng, centre: [f64; 2], d: f64, m: &RockModel) -> Vec<Point> {
    let n = rng.random_range(m.vertices[0]..=m.vertices[1]) as usize;
    let phase = rng.random_range(0.0..std::f64::consts::TAU);
    let pts: Vec<Vector> = (0..n)
        .map(|i| {
            let a = phase + std::f64::consts::TAU * (i as f64 + rng.random_range(-0.3..0.3)) / n as f64;
            let r = 1.0 + m.irregularity * rng.random_range(-1.0..1.0);
            Vector::new((r * a.cos()) as f32, (r * a.sin()) as f32)
        })
        .collect();
    let hull = ConvexPolygon::from_convex_hull(&pts).map(|h| h.points().to_vec()).unwrap_or(pts);
    let area = (0..hull.len()).map(|i| hull[i].perp_dot(hull[(i + 1) % hull.len()]) as f64).sum::<f64>().abs() / 2.0;
    let scale = (std::f64::consts::PI * d * d / 4.0 / area.max(1e-9)).sqrt();
    hull.iter().map(|p| [mm(centre[0] + scale * p.x as f64), mm(centre[1] + scale * p.y as f64)]).collect()
}

/// Rocks of abundance `k` (diameters from `m`) placed by `place`, which maps a uniform draw to a position
/// (or `None` to drop it).
fn draw_rocks(
    rng: &mut impl Rng,
    k: f64,
    area: f64,
    m: &RockModel,
    mut place: impl FnMut(&mut dyn FnMut() -> f64) -> Option<[f64; 2]>,
    out: &mut Vec<Rock>,
) {
    let sizes = RockSizes::new(k, m.d_min, m.d_max);
    let n = poisson(rng, sizes.per_m2 * area);
    for _ in 0..n {
        let d = sizes.quantile(rng.random_range(0.0..1.0));
        let mut uniform = || rng.random_range(0.0..1.0);
        let Some(centre) = place(&mut uniform) else { continue };
        let height = m.height_ratio * d * (1.0 + m.height_jitter * rng.random_range(-1.0..1.0));
        out.push(Rock { vertices: outline(rng, centre, d, m), height: mm(height) });
    }
}

/// Generates the field of `cfg` from `seed`; the start cell is kept free under `raster`.
pub fn generate(cfg: &GeneratorConfig, seed: u64, raster: &RasterConfig, name: &str) -> Result<Field, Error> {
    cfg.validate()?;
    let [w, h] = cfg.cells;
    super::budget::check_cells(w as u64, h as u64)?;
    let s = cfg.cell_size as f64;
    let (sx, sy) = (w as f64 * s, h as f64 * s);
    let area = sx * sy;
    let start = Cell::new(cfg.start[0], cfg.start[1]);
    let mut field = Field::empty(name, w, h, cfg.cell_size, start);

    // Craters first: their ejecta are rocks.
    let mut rng = stream(seed, 2);
    let c = &cfg.craters;
    let n = poisson(&mut rng, c.density * area / 1e6);
    let keep = (c.d_min / c.d_max).powf(c.slope);
    for _ in 0..n {
        // Inverse CDF of the power law truncated to [d_min, d_max].
        let u: f64 = rng.random_range(0.0..1.0);
        let d = c.d_min * (1.0 - u * (1.0 - keep)).powf(-1.0 / c.slope);
        let centre = [rng.random_range(0.0..sx), rng.random_range(0.0..sy)];
        let rim = rng.random_range(0.0..1.0) < c.rim_fraction;
        field.craters.push(Crater {
            centre: [mm(centre[0]), mm(centre[1])],
            radius: mm(d / 2.0),
            obstacle: if rim { CraterObstacle::Rim } else { CraterObstacle::Interior },
            rim_width: mm((c.rim_width_fraction * d).max(0.3)),
        });
    }

    // Rocks: one population at the preset's abundance, or one per unit, each kept inside its own.
    let m = &cfg.rocks;
    match cfg.unit_map(seed) {
        None => place_rocks(&mut stream(seed, 1), seed, m.abundance, [sx, sy], m, &|_| true, &mut field.rocks),
        Some(units) => {
            let (rocky, plains) = cfg.units.abundances(m.abundance);
            place_rocks(&mut stream(seed, 1), seed, rocky, [sx, sy], m, &|p| units.rocky_at(p), &mut field.rocks);
            let plain = |p: [f64; 2]| !units.rocky_at(p);
            place_rocks(&mut stream(seed, 7), seed, plains, [sx, sy], m, &plain, &mut field.rocks);
        }
    }

    // Ejecta around the craters, inside the field.
    if c.ejecta && c.ejecta_abundance > 0.0 {
        let mut rng = stream(seed, 3);
        for crater in field.craters.clone() {
            let r = crater.radius as f64;
            let (cx, cy) = (crater.centre[0] as f64, crater.centre[1] as f64);
            let annulus = std::f64::consts::PI * 3.0 * r * r;
            let place = |u: &mut dyn FnMut() -> f64| {
                let rr = (r * r + u() * 3.0 * r * r).sqrt();
                let a = u() * std::f64::consts::TAU;
                let p = [cx + rr * a.cos(), cy + rr * a.sin()];
                (p[0] >= 0.0 && p[0] <= sx && p[1] >= 0.0 && p[1] <= sy).then_some(p)
            };
            draw_rocks(&mut rng, c.ejecta_abundance, annulus, m, place, &mut field.rocks);
        }
    }

    // Sand.
    let mut rng = stream(seed, 5);
    let sand = &cfg.sand;
    let mean_area = std::f64::consts::PI / 4.0
        * (sand.d_min * sand.d_min + sand.d_min * sand.d_max + sand.d_max * sand.d_max)
        / 3.0;
    let n = poisson(&mut rng, sand.cover * area / mean_area);
    for _ in 0..n {
        let d = rng.random_range(sand.d_min..=sand.d_max);
        let centre = [rng.random_range(0.0..sx), rng.random_range(0.0..sy)];
        let blob = RockModel { vertices: [10, 14], irregularity: 0.3, ..*m };
        let vertices = outline(&mut rng, centre, d, &blob)
            .into_iter()
            .map(|[x, y]| [x.clamp(0.0, sx as f32), y.clamp(0.0, sy as f32)])
            .collect();
        let slip = mm(rng.random_range(sand.slip_min..=sand.slip_max));
        field.sand.push(SandPatch { vertices, slip });
    }

    let start = place_start(&field, start, &cfg.landing, raster);
    field.start.position = cell_centre(start, field.cell_size);
    clear_landing_zone(&mut field, start, cfg.landing.zone_radius);
    clear_start(&mut field, start, raster);
    field.validate(name)?;
    Ok(field)
}

/// Rocks of abundance `k` over a field of `size` metres, placed as `m` says, kept where `keep` holds
/// (a unit's own ground).
fn place_rocks(
    rng: &mut ChaCha8Rng,
    seed: u64,
    k: f64,
    size: [f64; 2],
    m: &RockModel,
    keep: &dyn Fn([f64; 2]) -> bool,
    out: &mut Vec<Rock>,
) {
    let [sx, sy] = size;
    let area = sx * sy;
    match m.placement {
        Placement::Uniform => {
            draw_rocks(rng, k, area, m, |u| Some([u() * sx, u() * sy]).filter(|&p| keep(p)), out);
        }
        Placement::Clustered => {
            let sizes = RockSizes::new(k, m.d_min, m.d_max);
            let parents = ((sizes.per_m2 * area / m.cluster_size).round() as usize).max(1);
            let centres: Vec<[f64; 2]> =
                (0..parents).map(|_| [rng.random_range(0.0..sx), rng.random_range(0.0..sy)]).collect();
            let normal = Normal::new(0.0, m.cluster_radius).expect("a positive radius");
            let mut offsets = stream(seed, 4);
            // Offsets wrap around the field's edges so that clusters near them keep their rocks and the
            // density stays uniform on average.
            let place = |u: &mut dyn FnMut() -> f64| {
                let p = centres[((u() * parents as f64) as usize).min(parents - 1)];
                let x = (p[0] + normal.sample(&mut offsets)).rem_euclid(sx);
                let y = (p[1] + normal.sample(&mut offsets)).rem_euclid(sy);
                Some([x, y]).filter(|&p| keep(p))
            };
            draw_rocks(rng, k, area, m, place, out);
        }
    }
}

/// Removes the rocks and craters that would block the start cell under `raster`'s margin.
fn clear_start(field: &mut Field, start: Cell, raster: &RasterConfig) {
    let [x, y] = cell_centre(start, field.cell_size);
    let cell = Cuboid::new(Vector::splat(field.cell_size / 2.0 + raster.margin));
    let at = Pose::from_translation(Vector::new(x, y));
    let reach = field.cell_size / 2.0 + raster.margin;
    // Craters: drop any whose disc comes near the start cell (conservative for rims).
    field.craters.retain(|c| {
        let dx = (c.centre[0] - x).abs() - reach;
        let dy = (c.centre[1] - y).abs() - reach;
        dx.max(0.0).hypot(dy.max(0.0)) > c.radius
    });
    let blocked: std::collections::HashSet<u32> = field
        .obstacles_within(0.0, Some(([x, y], reach)))
        .into_iter()
        .filter(|o| intersection_test(&at, &cell, &o.pose, o.shape.as_ref()).is_ok_and(|r| r.intersecting))
        .filter_map(|o| match o.source {
            super::ObstacleSource::Rock(i) => Some(i),
            _ => None,
        })
        .collect();
    let mut i = 0;
    field.rocks.retain(|_| {
        i += 1;
        !blocked.contains(&(i - 1))
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_settings_are_named() {
        let mut cfg = GeneratorConfig::default();
        cfg.rocks.abundance = 1.2;
        assert!(cfg.validate().unwrap_err().to_string().contains("(0, 1)"));
        cfg = GeneratorConfig { cells: [0, 10], ..GeneratorConfig::default() };
        assert!(cfg.validate().unwrap_err().to_string().contains("cells"));
        cfg = GeneratorConfig::default();
        cfg.rocks.d_min = 5.0;
        assert!(cfg.validate().unwrap_err().to_string().contains("rocks.d_min (5 m) must be below rocks.d_max"));
        assert!(GeneratorConfig::preset("olympus").unwrap_err().to_string().contains("phoenix, insight, gusev"));
    }
}
