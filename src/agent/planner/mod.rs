//! Classical baselines that act through the same [`Policy`](crate::agent::Policy) trait as the learned
//! policies, so that evaluation, transfer, reports and recordings run them unchanged.
//!
//! - [`AStar`]: A* on the full, true map (the oracle): it knows every obstacle from the start.
//! - [`DStarLite`]: D* Lite on the rover's belief map, unknown cells taken as free, repairing its plan
//!   after every move with what the sensor saw: the planner a rover with the same sensor would run.

mod astar;
mod dstar_lite;
mod kind;

pub use astar::{AStar, astar_path};
pub use dstar_lite::DStarLite;
pub use kind::Planner;
