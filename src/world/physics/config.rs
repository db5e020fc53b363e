//! Every setting of the physics world, defaults beside them.

use serde::{Deserialize, Serialize};

use crate::error::Error;
use crate::world::terrain::RasterConfig;

/// The rover's body.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RoverConfig {
    /// Footprint length along the heading, metres (Perseverance ≈ 3.0).
    pub length: f32,
    /// Footprint width, metres (≈ 2.7).
    pub width: f32,
    /// Mass, kg (≈ 1,025).
    pub mass: f32,
}

impl Default for RoverConfig {
    fn default() -> Self {
        Self { length: 3.0, width: 2.7, mass: 1_025.0 }
    }
}

/// Speed limits of the drive and the move controller of the discrete-action wrapper.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DriveConfig {
    /// Top forward speed, m/s.
    pub max_speed: f32,
    /// Top turn rate, rad/s.
    pub max_turn_rate: f32,
    /// Forward acceleration limit, m/s².
    pub max_accel: f32,
    /// Turn-rate acceleration limit, rad/s².
    pub max_turn_accel: f32,
    /// A move turns in place until the heading is within this of the move's direction, rad.
    pub heading_tolerance: f32,
    /// A move ends when the rover's centre is within this of the target cell centre along the move, m.
    pub position_tolerance: f32,
    /// Steering gain towards the target while driving, (rad/s) per rad of heading error.
    pub steer_gain: f32,
    /// A move that has not arrived after this much simulated time ends where the rover is, s.
    pub move_time_limit: f32,
}

impl Default for DriveConfig {
    fn default() -> Self {
        Self {
            max_speed: 1.5,
            max_turn_rate: 1.5,
            max_accel: 1.5,
            max_turn_accel: 3.0,
            heading_tolerance: 0.03,
            position_tolerance: 0.1,
            steer_gain: 3.0,
            move_time_limit: 12.0,
        }
    }
}

/// Wheel slip on sand: at slip level `s`, each control period draws uniform noise `u ∈ [0, 1)` (and
/// `v ∈ [−1, 1)`) from the world's seeded stream: forward speed × (1 − s·`speed_loss`·u), a sideways
/// speed s·`lateral`·v·|forward|, a turn-rate error s·`yaw`·v·(|forward| + |turn|).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SlipConfig {
    /// Largest share of the forward speed lost at slip 1.
    pub speed_loss: f32,
    /// Largest sideways speed at slip 1, as a share of the forward speed.
    pub lateral: f32,
    /// Largest turn-rate error at slip 1, rad/s per unit of speed.
    pub yaw: f32,
}

impl Default for SlipConfig {
    fn default() -> Self {
        Self { speed_loss: 0.8, lateral: 0.5, yaw: 0.5 }
    }
}

/// What counts as a collision: a contact pair between the rover and an obstacle collider with an active
/// solver contact whose gap is at most `max_gap` (touching or penetrating; rapier also keeps speculative
/// contacts a little apart), or whose total impulse in one step exceeds `impulse_threshold`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ContactConfig {
    /// Largest gap of a contact point that counts as touching, m.
    pub max_gap: f32,
    /// Contact impulse in one step that counts as a hit whatever the gap, N·s.
    pub impulse_threshold: f32,
}

impl Default for ContactConfig {
    fn default() -> Self {
        Self { max_gap: 0.01, impulse_threshold: 1.0 }
    }
}

/// The range sensors of the continuous simulator: a fan of rays from the rover's centre.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SensorConfig {
    /// Number of rays (0: none).
    pub rays: usize,
    /// Angle the fan spans, centred on the heading, rad.
    pub fov: f32,
    /// Range of a ray, m; a ray that hits nothing reads this.
    pub range: f32,
}

impl Default for SensorConfig {
    fn default() -> Self {
        Self { rays: 9, fov: std::f32::consts::PI, range: 15.0 }
    }
}

/// The physics world: rover, drive, slip, contacts, sensors, time step, and the rasterisation that makes
/// its grid.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PhysicsConfig {
    /// The rover.
    pub rover: RoverConfig,
    /// Speed limits and the move controller.
    pub drive: DriveConfig,
    /// Slip on sand.
    pub slip: SlipConfig,
    /// Contact rule.
    pub contact: ContactConfig,
    /// Range sensors.
    pub sensors: SensorConfig,
    /// Rasterisation of a continuous field into the grid (margin, hazard height).
    pub raster: RasterConfig,
    /// A command is held this long, s.
    pub control_period: f32,
    /// Physics steps per control period.
    pub substeps: u32,
}

impl Default for PhysicsConfig {
    fn default() -> Self {
        Self {
            rover: RoverConfig::default(),
            drive: DriveConfig::default(),
            slip: SlipConfig::default(),
            contact: ContactConfig::default(),
            sensors: SensorConfig::default(),
            raster: RasterConfig::default(),
            control_period: 0.1,
            substeps: 2,
        }
    }
}

impl PhysicsConfig {
    /// Checks ranges; the error names the setting. `cell_size` is the terrain's.
    pub fn validate(&self, cell_size: f32) -> Result<(), Error> {
        let positive = [
            ("rover.length", self.rover.length),
            ("rover.width", self.rover.width),
            ("rover.mass", self.rover.mass),
            ("drive.max_speed", self.drive.max_speed),
            ("drive.max_turn_rate", self.drive.max_turn_rate),
            ("drive.max_accel", self.drive.max_accel),
            ("drive.max_turn_accel", self.drive.max_turn_accel),
            ("drive.heading_tolerance", self.drive.heading_tolerance),
            ("drive.position_tolerance", self.drive.position_tolerance),
            ("drive.move_time_limit", self.drive.move_time_limit),
            ("sensors.range", self.sensors.range),
            ("control_period", self.control_period),
        ];
        if let Some((k, v)) = positive.iter().find(|(_, v)| !(v.is_finite() && *v > 0.0)) {
            return Err(Error::Config(format!("physics.{k} must be positive, got {v}")));
        }
        let non_negative = [
            ("drive.steer_gain", self.drive.steer_gain),
            ("slip.speed_loss", self.slip.speed_loss),
            ("slip.lateral", self.slip.lateral),
            ("slip.yaw", self.slip.yaw),
            ("contact.max_gap", self.contact.max_gap),
            ("contact.impulse_threshold", self.contact.impulse_threshold),
        ];
        if let Some((k, v)) = non_negative.iter().find(|(_, v)| !(v.is_finite() && *v >= 0.0)) {
            return Err(Error::Config(format!("physics.{k} must be at least 0, got {v}")));
        }
        if self.slip.speed_loss > 1.0 {
            return Err(Error::Config(format!(
                "physics.slip.speed_loss must be at most 1, got {}",
                self.slip.speed_loss
            )));
        }
        let fov = self.sensors.fov;
        if !(fov.is_finite() && fov > 0.0 && fov <= std::f32::consts::TAU + 1e-4) {
            return Err(Error::Config(format!("physics.sensors.fov must lie in (0, 2π] radians, got {fov}")));
        }
        if self.substeps == 0 || self.substeps > 100 {
            return Err(Error::Config(format!("physics.substeps must lie in 1..=100, got {}", self.substeps)));
        }
        if self.rover.length > cell_size || self.rover.width > cell_size {
            return Err(Error::Config(format!(
                "the rover ({} m × {} m) is larger than a cell ({cell_size} m): a move could not fit it in one cell",
                self.rover.length, self.rover.width
            )));
        }
        self.raster.validate(cell_size)
    }

    /// The physics time step, s.
    pub fn dt(&self) -> f32 {
        self.control_period / self.substeps as f32
    }
}
