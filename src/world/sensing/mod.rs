//! The rover's sensing: what it has seen of the ground in an episode, and the local view a policy
//! observes.
//!
//! - [`Belief`]: every cell unknown at reset, then free or blocked as the sensor sees it; off the map
//!   counts as blocked.
//! - [`SensingConfig`]: the sensor's range, its line-of-sight rule, the physics world's ray fan, and the
//!   radius of the window a local policy sees.
//! - [`sense_grid`]: the grid world's sensor (the true state of every cell in range with a clear line
//!   of sight); [`sense_rays`]: the physics world's (cells a ray passes through are free, the cell of its
//!   hit blocked).
//! - [`View`]: the `(2r + 1)²` cells of the belief around the rover, with the coarse rings and the trace
//!   when the [`LocalLayout`] has them, captured when it was there, so that a stored transition keeps
//!   what the rover saw then.

mod belief;
mod config;
mod grid_sensor;
mod layout;
mod ray_sensor;
mod view;

pub use belief::{Belief, BlockCounts, Knowledge};
pub use config::{DISTANCE_CAP, GoalDistance, MAX_WINDOW, SensingConfig};
pub use grid_sensor::sense_grid;
pub use layout::{
    COARSE_SCALES, GOAL_FEATURES, LocalLayout, MAX_CROP, MIN_CROP, RING_BLOCKS, RING_SIDE, block_holding, block_offset,
};
pub use ray_sensor::sense_rays;
pub use view::{View, local_dim, write_local};
