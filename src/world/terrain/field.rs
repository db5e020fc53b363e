//! Continuous terrains: the field in metres, with rocks as convex polygons, craters and sand patches, and
//! its JSON file format.
//!
//! Frame: x east, y north, the field spans `[0, size[0]] × [0, size[1]]` metres, and cell (x, y) of the
//! grid covers `[x·s, (x+1)·s] × [y·s, (y+1)·s]` for cell size `s` (see [`crate::world`]). Angles are in
//! radians, counter-clockwise from east.
//!
//! The file (`FIELD_FORMAT`, version [`FIELD_VERSION`]):
//!
//! ```json
//! {
//!   "format": "marsnav-field", "version": 1, "name": "demo",
//!   "size": [30.0, 30.0], "cell_size": 3.0,
//!   "start": { "position": [1.5, 1.5], "heading": 0.0 },
//!   "rocks": [ { "vertices": [[7.0, 4.0], [8.1, 4.2], [7.6, 5.3]], "height": 0.9 } ],
//!   "craters": [ { "centre": [20.0, 20.0], "radius": 4.0, "obstacle": "rim", "rim_width": 1.0 } ],
//!   "sand": [ { "vertices": [[0.0, 9.0], [9.0, 9.0], [9.0, 15.0], [0.0, 15.0]], "slip": 0.5 } ]
//! }
//! ```
//!
//! A rock's outline is the convex hull of its vertices; a rock lower than the rover can drive over
//! ([`crate::world::terrain::RasterConfig::hazard_height`]) is kept in the file but is no obstacle. A crater is
//! impassable over its whole disc (`"interior"`) or over a ring of `rim_width` inside its radius (`"rim"`).

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rapier2d::math::{Pose, Vector};
use rapier2d::parry::query::intersection_test;
use rapier2d::parry::shape::{Ball, ConvexPolygon, SharedShape};
use serde::{Deserialize, Serialize};

use crate::error::Error;
use crate::world::{Cell, Grid};

/// The `format` tag of a field file.
pub const FIELD_FORMAT: &str = "marsnav-field";

/// The field file version this marsnav reads and writes.
pub const FIELD_VERSION: u32 = 1;

/// Seed of the rock outlines an ASCII map's `#` cells become, so that an ASCII map always builds the
/// same physics world.
pub const ASCII_ROCK_SEED: u64 = 0;

/// Fields with more rocks, craters and sand patches than this are written as compact JSON.
pub const PRETTY_MAX_ITEMS: usize = 5_000;

/// A point or a vector in metres, `[x, y]`.
pub type Point = [f32; 2];

/// A continuous terrain.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Field {
    /// Always [`FIELD_FORMAT`].
    pub format: String,
    /// The file version ([`FIELD_VERSION`]).
    pub version: u32,
    /// A short name for reports.
    #[serde(default)]
    pub name: String,
    /// Width (east) and height (north) in metres: whole multiples of the cell size.
    pub size: [f32; 2],
    /// Edge of one grid cell in metres.
    #[serde(default = "default_cell_size")]
    pub cell_size: f32,
    /// Where the rover starts.
    pub start: StartPose,
    /// Rocks.
    #[serde(default)]
    pub rocks: Vec<Rock>,
    /// Craters.
    #[serde(default)]
    pub craters: Vec<Crater>,
    /// Sand patches, where wheels slip.
    #[serde(default)]
    pub sand: Vec<SandPatch>,
}

fn default_cell_size() -> f32 {
    super::CELL_SIZE_M
}

/// The rover's start: the centre of its footprint and its heading.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StartPose {
    /// Centre in metres.
    pub position: Point,
    /// Heading in radians, counter-clockwise from east.
    #[serde(default)]
    pub heading: f32,
}

/// A rock: its outline (the convex hull of the vertices) and its height.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Rock {
    /// Outline vertices in metres.
    pub vertices: Vec<Point>,
    /// Height in metres above the ground.
    pub height: f32,
}

/// Which part of a crater the rover cannot cross.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CraterObstacle {
    /// The whole disc (a steep, deep bowl).
    Interior,
    /// A ring of `rim_width` inside the radius (a raised rim around a crossable floor).
    Rim,
}

/// A crater.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Crater {
    /// Centre in metres.
    pub centre: Point,
    /// Radius in metres.
    pub radius: f32,
    /// What is impassable.
    pub obstacle: CraterObstacle,
    /// Width of the rim in metres (used when `obstacle` is `rim`).
    #[serde(default = "default_rim_width")]
    pub rim_width: f32,
}

fn default_rim_width() -> f32 {
    1.0
}

/// A sand patch: a convex polygon where the drive slips.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SandPatch {
    /// Outline vertices in metres (their convex hull).
    pub vertices: Vec<Point>,
    /// Slip level from 0 (firm) to 1 (the wheels' effort is lost at random up to the slip noise).
    pub slip: f32,
}

/// What an obstacle shape comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ObstacleSource {
    /// `rocks[i]` of the field.
    Rock(u32),
    /// `craters[i]` of the field.
    Crater(u32),
    /// The field's edge.
    Boundary,
}

/// One obstacle shape, in the form both the rasteriser and the physics world use.
#[derive(Clone)]
pub struct Obstacle {
    /// The convex shape in its local frame.
    pub shape: SharedShape,
    /// Where it is.
    pub pose: Pose,
    /// What it comes from.
    pub source: ObstacleSource,
}

impl std::fmt::Debug for Obstacle {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Obstacle").field("pose", &self.pose).field("source", &self.source).finish()
    }
}

/// Vertices of a rim ring's pieces: one convex quadrilateral per arc of at most this length (metres).
const RIM_PIECE_M: f32 = 1.5;

impl Field {
    /// An empty field of `width × height` cells with the rover at the centre of `start`, heading east.
    pub fn empty(name: impl Into<String>, width: u16, height: u16, cell_size: f32, start: Cell) -> Self {
        Self {
            format: FIELD_FORMAT.into(),
            version: FIELD_VERSION,
            name: name.into(),
            size: [width as f32 * cell_size, height as f32 * cell_size],
            cell_size,
            start: StartPose { position: cell_centre(start, cell_size), heading: 0.0 },
            rocks: Vec::new(),
            craters: Vec::new(),
            sand: Vec::new(),
        }
    }

    /// The continuous form of an occupancy grid: every blocked cell holds one irregular convex rock
    /// (8 vertices at 0.18–0.26 cell sizes from the centre, 1 m high) drawn from `seed`, so that it stays
    /// more than 0.24 cell sizes away from the cell's edges and the grid rasterises back to itself for
    /// any margin below that (0.72 m for 3 m cells).
    pub fn from_grid(name: impl Into<String>, grid: &Grid, start: Cell, cell_size: f32, seed: u64) -> Self {
        let mut field = Self::empty(name, grid.width(), grid.height(), cell_size, start);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        for i in 0..grid.len() {
            let cell = grid.cell(i);
            if !grid.is_blocked(cell) {
                continue;
            }
            let [cx, cy] = cell_centre(cell, cell_size);
            let n = 8;
            let phase: f32 = rng.random_range(0.0..std::f32::consts::TAU);
            let vertices = (0..n)
                .map(|k| {
                    let a = phase + std::f32::consts::TAU * (k as f32 + rng.random_range(-0.3..0.3)) / n as f32;
                    let r = cell_size * rng.random_range(0.18..0.26);
                    [cx + r * a.cos(), cy + r * a.sin()]
                })
                .collect();
            field.rocks.push(Rock { vertices, height: 1.0 });
        }
        field
    }

    /// Reads a field from JSON text; `source` names the file in errors, which give the line and column
    /// of a syntax error and the element (`rocks[3].vertices`) of a bad value.
    pub fn from_json(text: &str, source: &str) -> Result<Self, Error> {
        let field: Self = serde_json::from_str(text).map_err(|e| Error::TerrainSyntax {
            path: source.to_string(),
            line: e.line(),
            column: e.column(),
            message: e.to_string().split(" at line ").next().unwrap_or_default().to_string(),
        })?;
        field.validate(source)?;
        Ok(field)
    }

    /// The field as JSON (what [`Field::from_json`] reads): pretty-printed up to [`PRETTY_MAX_ITEMS`]
    /// rocks, craters and sand patches, compact beyond (a 1,000 × 1,000-cell field holds about a million
    /// rocks, and indentation would double its size).
    pub fn to_json(&self) -> String {
        let items = self.rocks.len() + self.craters.len() + self.sand.len();
        let mut text =
            if items <= PRETTY_MAX_ITEMS { serde_json::to_string_pretty(self) } else { serde_json::to_string(self) }
                .expect("a field serialises");
        text.push('\n');
        text
    }

    /// Grid columns and rows.
    pub fn cells(&self) -> (u16, u16) {
        ((self.size[0] / self.cell_size).round() as u16, (self.size[1] / self.cell_size).round() as u16)
    }

    /// The cell holding point `p` (clamped onto the grid).
    pub fn cell_of(&self, p: Point) -> Cell {
        let (w, h) = self.cells();
        let c = |v: f32, n: u16| ((v / self.cell_size).floor().max(0.0) as u32).min(n.saturating_sub(1) as u32) as u16;
        Cell::new(c(p[0], w), c(p[1], h))
    }

    /// Checks every value; the error names the element at fault.
    pub fn validate(&self, source: &str) -> Result<(), Error> {
        let bad = |reason: String| Err(Error::Terrain { name: source.to_string(), reason });
        if self.format != FIELD_FORMAT {
            return bad(format!("format: expected \"{FIELD_FORMAT}\", found \"{}\"", self.format));
        }
        if self.version != FIELD_VERSION {
            return bad(format!("version: this marsnav reads version {FIELD_VERSION}, found {}", self.version));
        }
        if !(self.cell_size.is_finite() && self.cell_size > 0.0) {
            return bad(format!("cell_size: must be positive, found {}", self.cell_size));
        }
        for (axis, &len) in ["width", "height"].iter().zip(&self.size) {
            let cells = len / self.cell_size;
            if !(len.is_finite() && len > 0.0)
                || (cells - cells.round()).abs() > 1e-3
                || cells.round() > u16::MAX as f32
            {
                return bad(format!(
                    "size: the {axis} {len} m must be a positive whole multiple of the cell size {} m (at most {} cells)",
                    self.cell_size,
                    u16::MAX
                ));
            }
        }
        let (w, h) = self.cells();
        super::budget::check_cells(w as u64, h as u64)?;
        let p = self.start.position;
        if !(self.inside(p) && self.start.heading.is_finite()) {
            return bad(format!("start.position: ({}, {}) lies outside the field", p[0], p[1]));
        }
        for (i, rock) in self.rocks.iter().enumerate() {
            check_polygon(&rock.vertices)
                .map_err(|r| Error::Terrain { name: source.into(), reason: format!("rocks[{i}].vertices: {r}") })?;
            if !(rock.height.is_finite() && rock.height >= 0.0) {
                return bad(format!("rocks[{i}].height: must be at least 0, found {}", rock.height));
            }
        }
        for (i, c) in self.craters.iter().enumerate() {
            if !(c.centre.iter().all(|v| v.is_finite()) && c.radius.is_finite() && c.radius > 0.0) {
                return bad(format!("craters[{i}]: a finite centre and a positive radius are needed"));
            }
            if c.obstacle == CraterObstacle::Rim && !(c.rim_width > 0.0 && c.rim_width <= c.radius) {
                return bad(format!("craters[{i}].rim_width: must lie in (0, radius], found {}", c.rim_width));
            }
        }
        for (i, s) in self.sand.iter().enumerate() {
            check_polygon(&s.vertices)
                .map_err(|r| Error::Terrain { name: source.into(), reason: format!("sand[{i}].vertices: {r}") })?;
            if !(0.0..=1.0).contains(&s.slip) {
                return bad(format!("sand[{i}].slip: must lie in [0, 1], found {}", s.slip));
            }
        }
        // Any obstacle, hazard or not: a start inside a rock is a mistake whatever the rover.
        let centre = Pose::from_translation(Vector::new(p[0], p[1]));
        let dot = Ball::new(1e-3);
        for o in self.obstacles_within(0.0, Some((p, 0.01))) {
            if intersection_test(&centre, &dot, &o.pose, o.shape.as_ref()).is_ok_and(|r| r.intersecting) {
                let what = match o.source {
                    ObstacleSource::Rock(i) => format!("rocks[{i}]"),
                    ObstacleSource::Crater(i) => format!("the impassable part of craters[{i}]"),
                    ObstacleSource::Boundary => "the boundary".into(),
                };
                return bad(format!("start.position: ({}, {}) lies inside {what}", p[0], p[1]));
            }
        }
        Ok(())
    }

    /// Whether `p` lies inside the field.
    pub fn inside(&self, p: Point) -> bool {
        p.iter().all(|v| v.is_finite()) && (0.0..=self.size[0]).contains(&p[0]) && (0.0..=self.size[1]).contains(&p[1])
    }

    /// The obstacle shapes: rocks at least `hazard_height` high, and the impassable parts of craters.
    /// The field boundary is not among them (it is no cell's obstacle; the physics world adds walls).
    pub fn obstacles(&self, hazard_height: f32) -> Vec<Obstacle> {
        self.obstacles_within(hazard_height, None)
    }

    /// [`Field::obstacles`] whose bounding box meets the square of half-side `reach` around `centre`
    /// (all of them for `None`): a start check on a field of a million rocks builds the few near it.
    pub fn obstacles_within(&self, hazard_height: f32, near: Option<(Point, f32)>) -> Vec<Obstacle> {
        let meets = |lo: Point, hi: Point| {
            near.is_none_or(|(c, r)| lo[0] <= c[0] + r && hi[0] >= c[0] - r && lo[1] <= c[1] + r && hi[1] >= c[1] - r)
        };
        let mut out = Vec::new();
        for (i, rock) in self.rocks.iter().enumerate() {
            if rock.height < hazard_height {
                continue;
            }
            let lo = rock.vertices.iter().fold([f32::INFINITY; 2], |a, v| [a[0].min(v[0]), a[1].min(v[1])]);
            let hi = rock.vertices.iter().fold([f32::NEG_INFINITY; 2], |a, v| [a[0].max(v[0]), a[1].max(v[1])]);
            if !meets(lo, hi) {
                continue;
            }
            if let Some((shape, pose)) = convex(&rock.vertices) {
                out.push(Obstacle { shape, pose, source: ObstacleSource::Rock(i as u32) });
            }
        }
        for (i, c) in self.craters.iter().enumerate() {
            let (lo, hi) =
                ([c.centre[0] - c.radius, c.centre[1] - c.radius], [c.centre[0] + c.radius, c.centre[1] + c.radius]);
            if !meets(lo, hi) {
                continue;
            }
            let source = ObstacleSource::Crater(i as u32);
            let centre = Vector::new(c.centre[0], c.centre[1]);
            match c.obstacle {
                CraterObstacle::Interior => out.push(Obstacle {
                    shape: SharedShape::ball(c.radius),
                    pose: Pose::from_translation(centre),
                    source,
                }),
                CraterObstacle::Rim => {
                    let pieces = ((std::f32::consts::TAU * c.radius / RIM_PIECE_M).ceil() as usize).max(12);
                    let (r0, r1) = (c.radius - c.rim_width, c.radius);
                    for k in 0..pieces {
                        let a0 = std::f32::consts::TAU * k as f32 / pieces as f32;
                        let a1 = std::f32::consts::TAU * (k + 1) as f32 / pieces as f32;
                        let at = |r: f32, a: f32| [c.centre[0] + r * a.cos(), c.centre[1] + r * a.sin()];
                        // The outer arc's chord cuts inside the circle: push the outer corners out so the
                        // pieces cover the whole ring.
                        let r1 = r1 / ((a1 - a0) / 2.0).cos();
                        if let Some((shape, pose)) = convex(&[at(r0, a0), at(r1, a0), at(r1, a1), at(r0, a1)]) {
                            out.push(Obstacle { shape, pose, source });
                        }
                    }
                }
            }
        }
        out
    }

    /// The slip level at `p`: the highest of the sand patches holding it, 0 on firm ground (for many
    /// queries, build the [`SandMap`] once).
    pub fn slip_at(&self, p: Point) -> f32 {
        self.sand_map().slip_at(p)
    }

    /// The sand patches as shapes, for repeated slip queries.
    pub fn sand_map(&self) -> SandMap {
        SandMap {
            patches: self
                .sand
                .iter()
                .filter_map(|s| convex(&s.vertices).map(|(shape, pose)| (shape, pose, s.slip)))
                .collect(),
        }
    }
}

/// The sand patches of a field as convex shapes: where the wheels slip, and how much.
#[derive(Clone)]
pub struct SandMap {
    patches: Vec<(SharedShape, Pose, f32)>,
}

impl SandMap {
    /// The slip level at `p`: the highest of the patches holding it, 0 on firm ground.
    pub fn slip_at(&self, p: Point) -> f32 {
        let v = Vector::new(p[0], p[1]);
        self.patches.iter().filter(|(shape, pose, _)| shape.contains_point(pose, v)).map(|p| p.2).fold(0.0, f32::max)
    }
}

/// The centre of `cell` in metres.
pub fn cell_centre(cell: Cell, cell_size: f32) -> Point {
    [(cell.x as f32 + 0.5) * cell_size, (cell.y as f32 + 0.5) * cell_size]
}

/// Why a vertex list is not a usable outline, if it is not.
fn check_polygon(vertices: &[Point]) -> Result<(), String> {
    if vertices.len() < 3 {
        return Err(format!("an outline needs at least 3 vertices, found {}", vertices.len()));
    }
    if let Some(v) = vertices.iter().find(|v| !v.iter().all(|c| c.is_finite())) {
        return Err(format!("vertex [{}, {}] is not finite", v[0], v[1]));
    }
    if convex(vertices).is_none() {
        return Err("the vertices span no area (all on one line?)".into());
    }
    Ok(())
}

/// The convex hull of `vertices` as a shape around its centroid (which keeps the shape's numbers small),
/// with that centroid as its pose; `None` when the hull is degenerate.
fn convex(vertices: &[Point]) -> Option<(SharedShape, Pose)> {
    let n = vertices.len() as f32;
    let c = vertices.iter().fold([0.0, 0.0], |a, v| [a[0] + v[0] / n, a[1] + v[1] / n]);
    let local: Vec<Vector> = vertices.iter().map(|v| Vector::new(v[0] - c[0], v[1] - c[1])).collect();
    let hull = ConvexPolygon::from_convex_hull(&local)?;
    let area = polygon_area(hull.points());
    (area > 1e-6).then(|| (SharedShape::new(hull), Pose::from_translation(Vector::new(c[0], c[1]))))
}

fn polygon_area(points: &[Vector]) -> f32 {
    let n = points.len();
    (0..n).map(|i| points[i].perp_dot(points[(i + 1) % n])).sum::<f32>().abs() / 2.0
}

#[cfg(test)]
mod tests {
    use super::*;

    fn demo() -> Field {
        let mut f = Field::empty("demo", 10, 10, 3.0, Cell::new(0, 0));
        f.rocks.push(Rock { vertices: vec![[7.0, 4.0], [8.1, 4.2], [7.6, 5.3]], height: 0.9 });
        f.craters.push(Crater { centre: [20.0, 20.0], radius: 4.0, obstacle: CraterObstacle::Rim, rim_width: 1.0 });
        f.sand.push(SandPatch { vertices: vec![[0.0, 9.0], [9.0, 9.0], [9.0, 15.0], [0.0, 15.0]], slip: 0.5 });
        f
    }

    #[test]
    fn json_round_trips() {
        let f = demo();
        assert_eq!(Field::from_json(&f.to_json(), "demo.json").unwrap(), f);
    }

    #[test]
    fn errors_say_where() {
        let text = demo().to_json().replace("\"height\": 0.9", "\"hieght\": 0.9");
        let err = Field::from_json(&text, "f.json").unwrap_err().to_string();
        assert!(err.starts_with("f.json:") && err.contains("unknown field `hieght`"), "{err}");
        let mut f = demo();
        f.rocks[0].vertices.truncate(2);
        let err = Field::from_json(&f.to_json(), "f.json").unwrap_err().to_string();
        assert!(err.contains("rocks[0].vertices: an outline needs at least 3 vertices"), "{err}");
        let mut f = demo();
        f.sand[0].slip = 1.5;
        assert!(Field::from_json(&f.to_json(), "f.json").unwrap_err().to_string().contains("sand[0].slip"));
        let mut f = demo();
        f.size[0] = 31.0;
        assert!(Field::from_json(&f.to_json(), "f.json").unwrap_err().to_string().contains("whole multiple"));
        let mut f = demo();
        f.version = 2;
        assert!(Field::from_json(&f.to_json(), "f.json").unwrap_err().to_string().contains("version"));
    }

    #[test]
    fn a_start_inside_a_rock_is_refused() {
        let mut f = demo();
        f.start.position = [7.6, 4.5];
        let err = f.validate("f.json").unwrap_err().to_string();
        assert!(err.contains("start.position") && err.contains("inside rocks[0]"), "{err}");
    }

    #[test]
    fn rim_pieces_cover_the_ring_and_leave_the_floor() {
        let f = demo();
        let obstacles = f.obstacles(0.35);
        let hit = |p: Point| {
            let at = Pose::from_translation(Vector::new(p[0], p[1]));
            obstacles
                .iter()
                .any(|o| intersection_test(&at, &Ball::new(1e-3), &o.pose, o.shape.as_ref()).unwrap().intersecting)
        };
        for k in 0..90 {
            let a = k as f32 * std::f32::consts::TAU / 90.0;
            assert!(hit([20.0 + 3.5 * a.cos(), 20.0 + 3.5 * a.sin()]), "rim at angle {a}");
            assert!(hit([20.0 + 3.98 * a.cos(), 20.0 + 3.98 * a.sin()]), "outer edge at angle {a}");
        }
        assert!(!hit([20.0, 20.0]) && !hit([21.5, 20.0]), "the floor is crossable");
        assert_eq!(f.slip_at([3.0, 10.0]), 0.5);
        assert_eq!(f.slip_at([3.0, 16.0]), 0.0);
    }
}
