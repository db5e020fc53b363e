//! Terrains: the field a rover drives on, as read from terrain files, generated, or bundled with marsnav.
//!
//! A [`Terrain`] is what every world runs on: an occupancy grid of 3 m cells with a start cell, and the
//! continuous field under it. It comes from the ASCII grid format ([`parse_ascii`], every `#` cell
//! becoming a rock), from a continuous [`Field`] file (rocks, craters and sand in metres), or from the
//! Mars-like field [generator](generate) (a [`GenSpec`] names one on the command line); a field becomes
//! a grid by [`rasterise`]. A [`survey`] reads a terrain's figures back.

mod ascii;
mod budget;
mod field;
mod generate;
mod map;
mod raster;
mod rocks;
mod source;
mod survey;
mod units;

pub use ascii::{parse_ascii, write_ascii};
pub use budget::{BYTES_PER_CELL, LARGE_FIELD_CELLS, check_cells, machine_memory};
pub use field::{
    ASCII_ROCK_SEED, Crater, CraterObstacle, FIELD_FORMAT, FIELD_VERSION, Field, Obstacle, ObstacleSource,
    PRETTY_MAX_ITEMS, Point, Rock, SandMap, SandPatch, StartPose, cell_centre,
};
pub use generate::{
    CraterModel, DENSE_LANDING_ZONE_M, GeneratorConfig, PRESETS, Placement, Preset, RockModel, SandModel, generate,
};
pub use map::{CELL_SIZE_M, Terrain};
pub use raster::{RasterConfig, rasterise};
pub use rocks::{RockSizes, abundance_from_fraction, cumulative_area_fraction, golombek_rapp_q, number_density};
pub use source::{BUNDLED, DEFAULT_TERRAIN, GenSpec, parse_cells};
pub use survey::{Survey, area_fraction_at_least, polygon_area, rock_diameter, survey};
pub use units::{LandingModel, UnitMap, UnitModel, clear_landing_zone, largest_region_cell, place_start};
