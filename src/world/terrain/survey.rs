//! What a field holds, measured: rock counts and areas, the rock abundance they imply, crater and sand
//! cover, blocked and reachable cells (what `marsnav terrain show` prints).

use serde::{Deserialize, Serialize};

use super::field::{Field, Rock};
use super::map::Terrain;
use super::rocks::abundance_from_fraction;

/// A rock's diameter: that of the disc of the same area.
pub fn rock_diameter(rock: &Rock) -> f64 {
    (4.0 * polygon_area(&rock.vertices) / std::f64::consts::PI).sqrt()
}

/// The area of a convex outline, m².
pub fn polygon_area(vertices: &[[f32; 2]]) -> f64 {
    let n = vertices.len();
    (0..n)
        .map(|i| {
            let (a, b) = (vertices[i], vertices[(i + 1) % n]);
            a[0] as f64 * b[1] as f64 - b[0] as f64 * a[1] as f64
        })
        .sum::<f64>()
        .abs()
        / 2.0
}

/// The measured cumulative fractional area of rocks of diameter ≥ `d`: F(D) of the Golombek–Rapp model.
pub fn area_fraction_at_least(field: &Field, d: f64) -> f64 {
    let area = field.size[0] as f64 * field.size[1] as f64;
    field
        .rocks
        .iter()
        .map(|r| polygon_area(&r.vertices))
        .filter(|&a| (4.0 * a / std::f64::consts::PI).sqrt() >= d)
        .sum::<f64>()
        / area
}

/// The survey of a terrain.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Survey {
    /// The terrain's name.
    pub name: String,
    /// Columns and rows.
    pub cells: [u16; 2],
    /// Field size, m.
    pub size_m: [f32; 2],
    /// Rocks in the file.
    pub rocks: usize,
    /// Rocks high enough to be obstacles.
    pub hazard_rocks: usize,
    /// Smallest rock diameter in the file, m.
    pub smallest_rock_m: f64,
    /// Share of the field covered by rocks (all of them).
    pub rock_area_fraction: f64,
    /// The rock abundance k whose F_k(smallest diameter) matches the measured cover (the model's k).
    pub estimated_abundance: Option<f64>,
    /// Craters.
    pub craters: usize,
    /// Sand patches.
    pub sand_patches: usize,
    /// Share of cells blocked in the grid.
    pub obstacle_fraction: f64,
    /// Cells reachable from the start (the goal set, the start excluded).
    pub reachable_cells: usize,
    /// Free cells that cannot be reached.
    pub unreachable_cells: usize,
}

/// Surveys `terrain` (rocks shorter than `hazard_height` are counted but are no obstacles).
pub fn survey(terrain: &Terrain, hazard_height: f32) -> Survey {
    let field = terrain.field();
    let g = &terrain.grid;
    let area = field.size[0] as f64 * field.size[1] as f64;
    let rock_area: f64 = field.rocks.iter().map(|r| polygon_area(&r.vertices)).sum();
    let smallest = field.rocks.iter().map(rock_diameter).fold(f64::INFINITY, f64::min);
    let blocked = (0..g.len()).filter(|&i| g.is_blocked(g.cell(i))).count();
    // The task's goal set: free cells reachable from the (free) start, the start excluded.
    let reachable = g.distances_from(terrain.start).reachable().filter(|&c| c != terrain.start).count();
    let unreachable = g.len() - blocked - 1 - reachable;
    Survey {
        name: terrain.name.clone(),
        cells: [g.width(), g.height()],
        size_m: field.size,
        rocks: field.rocks.len(),
        hazard_rocks: field.rocks.iter().filter(|r| r.height >= hazard_height).count(),
        smallest_rock_m: if smallest.is_finite() { smallest } else { 0.0 },
        rock_area_fraction: rock_area / area,
        estimated_abundance: smallest
            .is_finite()
            .then(|| abundance_from_fraction(rock_area / area, smallest))
            .flatten(),
        craters: field.craters.len(),
        sand_patches: field.sand.len(),
        obstacle_fraction: blocked as f64 / g.len() as f64,
        reachable_cells: reachable,
        unreachable_cells: unreachable,
    }
}
