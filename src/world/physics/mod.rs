//! The physics world: the terrain's continuous field in rapier2d, top-down without gravity, with the
//! rover as a dynamic body.
//!
//! - [`RoverSim`] is the continuous simulator, usable on its own: a [`Command`] (forward speed, turn
//!   rate) is held for one control period; it observes the pose, the velocity, the goal and a fan of
//!   range readings, and reports contacts.
//! - [`drive_to`] is the move controller the discrete-action wrapper ([`crate::world::env::PhysicsEnv`]) is
//!   built on: turn in place, then drive to the next cell centre.
//! - [`PhysicsConfig`] holds every setting, defaults beside them.

mod config;
mod drive;
mod sim;

pub use config::{ContactConfig, DriveConfig, PhysicsConfig, RoverConfig, SensorConfig, SlipConfig};
pub use drive::{MoveEnd, MoveReport, angle_diff, drive_to};
pub use sim::{Command, Contact, Pose2d, RoverSim, SimObservation, SimStep, wall_gap};
