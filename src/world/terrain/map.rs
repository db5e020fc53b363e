//! A terrain: the grid of 3 m cells a rover drives on, its start, and the continuous field under it.

use std::borrow::Cow;

use super::field::{ASCII_ROCK_SEED, Field};
use super::raster::{RasterConfig, rasterise};
use crate::error::Error;
use crate::world::{Cell, Grid};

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
    /// The continuous field the grid was rasterised from; `None` for an ASCII map, whose field is built
    /// on demand ([`Terrain::field`]).
    pub field: Option<Field>,
}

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
        Ok(Self { name, grid, start, cell_size: CELL_SIZE_M, field: None })
    }

    /// The terrain of a continuous field: its grid rasterised under `raster`, the start the cell of the
    /// field's start position (which must be free).
    pub fn from_field(field: Field, raster: &RasterConfig) -> Result<Self, Error> {
        let name = field.name.clone();
        field.validate(&name)?;
        raster.validate(field.cell_size)?;
        let grid = rasterise(&field, raster);
        let start = field.cell_of(field.start.position);
        if grid.is_blocked(start) {
            return Err(Error::Terrain {
                name,
                reason: format!(
                    "the start cell {start} is blocked: an obstacle lies within the raster margin of {} m",
                    raster.margin
                ),
            });
        }
        let mut t = Self::new(name, grid, start)?;
        t.cell_size = field.cell_size;
        t.field = Some(field);
        Ok(t)
    }

    /// The continuous field: the one the terrain was made from, or for an ASCII map one rock per blocked
    /// cell ([`Field::from_grid`], seeded with [`ASCII_ROCK_SEED`]).
    pub fn field(&self) -> Cow<'_, Field> {
        match &self.field {
            Some(f) => Cow::Borrowed(f),
            None => {
                Cow::Owned(Field::from_grid(self.name.clone(), &self.grid, self.start, self.cell_size, ASCII_ROCK_SEED))
            }
        }
    }

    /// Whether a free cell besides the start can be reached from it: a field without one holds no task.
    pub fn has_goals(&self) -> bool {
        self.grid.distances_from(self.start).reachable().any(|c| c != self.start)
    }

    /// The step limit of an episode: length + width of the map, as in the paper.
    pub fn step_limit(&self) -> u32 {
        self.grid.width() as u32 + self.grid.height() as u32
    }
}
