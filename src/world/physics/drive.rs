//! The move controller of the discrete-action wrapper: one grid move becomes a turn in place to face
//! the move's direction, then a drive to the next cell centre, through [`RoverSim::step`] commands.
//!
//! Both phases use a bang-bang profile within the acceleration limits: the commanded rate is the
//! smaller of the top rate and √(2·a·remaining), so the rover slows to arrive. While driving, the
//! heading is steered towards the target (gain [`DriveConfig::steer_gain`]), which takes out the
//! sideways drift of slip. A move ends when the centre has come within the position tolerance of the
//! target along the move's direction (the rover then stops at once: wheels brake far harder than they
//! accelerate; a sideways offset slip left stays, and shows in the pose), at the first contact, or after
//! the move's time limit, wherever the rover is then.

use serde::{Deserialize, Serialize};

use super::config::DriveConfig;
use super::sim::{Command, Contact, Pose2d, RoverSim};
use crate::world::terrain::Point;

/// How a move ended.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MoveEnd {
    /// The rover's centre reached the target within the tolerance.
    Arrived,
    /// The rover touched an obstacle.
    Contact,
    /// The move's time limit passed first.
    TimedOut,
}

/// What one move did.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MoveReport {
    /// How it ended.
    pub end: MoveEnd,
    /// The pose at its end.
    pub pose: Pose2d,
    /// Simulated time since the episode's reset at its end, s.
    pub sim_time: f32,
    /// Control periods it took.
    pub periods: u32,
    /// The highest slip level met.
    pub slip: f32,
    /// The contact that ended it, if one did.
    pub contact: Option<Contact>,
}

/// The smallest signed angle from `from` to `to`, in (−π, π].
pub fn angle_diff(to: f32, from: f32) -> f32 {
    let d = (to - from).rem_euclid(std::f32::consts::TAU);
    if d > std::f32::consts::PI { d - std::f32::consts::TAU } else { d }
}

/// Turns `sim`'s rover in place to `heading`, then drives it to `target`.
pub fn drive_to(sim: &mut RoverSim, target: Point, heading: f32) -> MoveReport {
    let d: DriveConfig = sim.config().drive;
    let period = sim.config().control_period;
    let start_time = sim.time();
    let mut slip: f32 = 0.0;
    let mut periods = 0;
    let mut turning = true;
    let (c, sn) = (heading.cos(), heading.sin());
    let end = loop {
        let pose = sim.pose();
        let (dx, dy) = (target[0] - pose.x, target[1] - pose.y);
        // Distance still to go along the move's direction.
        let along = dx * c + dy * sn;
        if !turning && along <= d.position_tolerance {
            break MoveEnd::Arrived;
        }
        if sim.time() - start_time >= d.move_time_limit {
            break MoveEnd::TimedOut;
        }
        let err = angle_diff(heading, pose.heading);
        if turning && err.abs() <= d.heading_tolerance && sim.drive_state()[1].abs() < d.max_turn_accel * period {
            turning = false;
        }
        let cmd = if turning {
            Command { forward: 0.0, turn: profile(err, d.max_turn_rate, d.max_turn_accel) }
        } else {
            // Steer at the target while well short of it, then hold the move's heading.
            let aim = if along > 0.5 { angle_diff(dy.atan2(dx), pose.heading) } else { err };
            Command {
                forward: profile(along, d.max_speed, d.max_accel).max(0.1),
                turn: (d.steer_gain * aim).clamp(-d.max_turn_rate, d.max_turn_rate),
            }
        };
        let step = sim.step(cmd);
        periods += 1;
        slip = slip.max(step.slip);
        if let Some(contact) = step.contact {
            sim.stop();
            return MoveReport {
                end: MoveEnd::Contact,
                pose: sim.pose(),
                sim_time: sim.time(),
                periods,
                slip,
                contact: Some(contact),
            };
        }
    };
    sim.stop();
    MoveReport { end, pose: sim.pose(), sim_time: sim.time(), periods, slip, contact: None }
}

/// The rate that closes `remaining` fastest and still stops in time: min(top, √(2·accel·|remaining|)).
fn profile(remaining: f32, top: f32, accel: f32) -> f32 {
    (2.0 * accel * remaining.abs()).sqrt().min(top).copysign(remaining)
}
