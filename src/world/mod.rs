//! The worlds and the terrains they are made of, from the bottom up: the [grid](Grid) of 3 m cells and
//! its shortest paths, the [`terrain`] (files, bundled maps, continuous fields, the generator and the
//! rasteriser), the rapier2d rover of the [`physics`] world, what the rover [senses](sensing), and the [`env`](mod@env) contract through which a
//! learner sees either world.

pub mod env;
mod grid;
pub mod physics;
pub mod sensing;
mod settings;
pub mod symmetry;
pub mod terrain;

pub use grid::{Cell, CellFrame, DistanceField, Grid, Move};
pub use settings::WorldSettings;
