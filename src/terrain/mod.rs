//! Terrains: the field a rover drives on, as read from terrain files or bundled with marsnav.
//!
//! For now a terrain is an occupancy grid of 3 m cells with a start cell, read from the ASCII grid format
//! ([`ascii`]). Continuous terrains (rock polygons, craters, sand) rasterise to the same [`Terrain`].

pub mod ascii;

use std::path::Path;

use crate::error::{Error, io_error};
use crate::grid::{Cell, Grid};

/// Edge of one grid cell in metres: one cell holds one rover.
pub const CELL_SIZE_M: f32 = 3.0;

/// A field to navigate: its grid of free and blocked cells and the rover's start cell.
#[derive(Clone, Debug, PartialEq)]
pub struct Terrain {
    /// A short name for reports (the file stem or the bundled name).
    pub name: String,
    /// Free and blocked cells.
    pub grid: Grid,
    /// Where every episode starts.
    pub start: Cell,
    /// Edge of one cell in metres.
    pub cell_size: f32,
}

/// The terrains shipped with marsnav: the three reference maps of the paper's experiments.
pub const BUNDLED: [(&str, &str); 3] = [
    ("paper-10x10", include_str!("../../terrains/paper-10x10.txt")),
    ("paper-20x20", include_str!("../../terrains/paper-20x20.txt")),
    ("paper-20x30", include_str!("../../terrains/paper-20x30.txt")),
];

/// The terrain `marsnav train` uses when none is given.
pub const DEFAULT_TERRAIN: &str = "paper-10x10";

impl Terrain {
    /// A terrain from a grid and a start cell; the start must be a free cell on the grid.
    pub fn new(name: impl Into<String>, grid: Grid, start: Cell) -> Result<Self, Error> {
        let name = name.into();
        if !grid.contains(start) {
            return Err(Error::Terrain { name, reason: format!("start {start} lies outside the map") });
        }
        if grid.is_blocked(start) {
            return Err(Error::Terrain { name, reason: format!("start {start} is on an obstacle") });
        }
        Ok(Self { name, grid, start, cell_size: CELL_SIZE_M })
    }

    /// A bundled terrain by name (see [`BUNDLED`]).
    pub fn bundled(name: &str) -> Result<Self, Error> {
        let (n, text) = BUNDLED.iter().find(|(n, _)| *n == name).ok_or_else(|| Error::Unknown {
            what: "bundled terrain",
            given: name.to_string(),
            valid: bundled_names(),
        })?;
        ascii::parse(text, n)
    }

    /// Reads a terrain file (ASCII grid format).
    pub fn from_file(path: &Path) -> Result<Self, Error> {
        let text = std::fs::read_to_string(path).map_err(|e| io_error(path, e))?;
        let mut t = ascii::parse(&text, &path.display().to_string())?;
        t.name = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or(t.name);
        Ok(t)
    }

    /// A terrain from what a user typed: the path of a terrain file, or the name of a bundled terrain.
    pub fn resolve(spec: &str) -> Result<Self, Error> {
        let path = Path::new(spec);
        if path.exists() {
            return Self::from_file(path);
        }
        if BUNDLED.iter().any(|(n, _)| *n == spec) {
            return Self::bundled(spec);
        }
        Err(Error::Terrain {
            name: spec.to_string(),
            reason: format!("no such file, and not a bundled terrain ({})", bundled_names()),
        })
    }

    /// The terrain in the ASCII grid format (north row first), as [`ascii::parse`] reads it.
    pub fn to_ascii(&self) -> String {
        ascii::write(self)
    }

    /// The step limit of an episode: length + width of the map, as in the paper.
    pub fn step_limit(&self) -> u32 {
        self.grid.width() as u32 + self.grid.height() as u32
    }
}

fn bundled_names() -> String {
    BUNDLED.iter().map(|(n, _)| *n).collect::<Vec<_>>().join(", ")
}
