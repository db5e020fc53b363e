//! The continuous simulator: a dynamic rover body among fixed obstacle colliders, driven by forward-speed
//! and turn-rate commands held for one control period.
//!
//! The rover is a `dynamic` rigid body (so that contacts push back on it; a kinematic one would drive
//! through rocks). Each physics step sets its velocity to the drive's state (ramped towards the command
//! within the acceleration limits, then perturbed by slip on sand), lets rapier resolve contacts, and
//! reads the rover's contact pairs: a pair with an active contact whose gap is at most
//! [`ContactConfig::max_gap`](super::ContactConfig::max_gap), or whose impulse exceeds the threshold, is
//! a [`Contact`]. Every reset restores a snapshot of the world taken at construction, so an episode
//! depends only on the random stream's state and the commands, not on the episodes before it.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rapier2d::prelude::*;
use serde::{Deserialize, Serialize};

use super::config::PhysicsConfig;
use crate::error::Error;
use crate::world::terrain::{Field, ObstacleSource, Point, SandMap};

/// A planar pose: centre in metres, heading in radians counter-clockwise from east.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Pose2d {
    /// East, m.
    pub x: f32,
    /// North, m.
    pub y: f32,
    /// Heading, rad, in (−π, π].
    pub heading: f32,
}

impl Pose2d {
    /// The position `[x, y]`.
    pub fn position(&self) -> Point {
        [self.x, self.y]
    }
}

/// A drive command, held for one control period.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Command {
    /// Forward speed, m/s (negative: reverse); clamped to the drive's top speed.
    pub forward: f32,
    /// Turn rate, rad/s, counter-clockwise positive; clamped to the top turn rate.
    pub turn: f32,
}

/// A contact between the rover and an obstacle.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Contact {
    /// Where, in metres (the deepest contact point on the obstacle).
    pub point: Point,
    /// What the rover touched.
    pub obstacle: ObstacleSource,
    /// Gap of that point, m (negative: penetration).
    pub gap: f32,
    /// Total contact impulse of the pair in the step, N·s.
    pub impulse: f32,
    /// Simulated time of the step, s.
    pub time: f32,
}

/// What the continuous simulator observes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SimObservation {
    /// The rover's pose.
    pub pose: Pose2d,
    /// Forward speed (m/s) and turn rate (rad/s) in the rover's frame.
    pub velocity: [f32; 2],
    /// The goal position, m.
    pub goal: Point,
    /// Range of each ray of the sensor fan, from the leftmost (heading + fov/2) to the rightmost, m.
    pub ranges: Vec<f32>,
}

/// The result of one control period.
#[derive(Clone, Debug, PartialEq)]
pub struct SimStep {
    /// The observation at its end.
    pub obs: SimObservation,
    /// The first contact of the period, if any (the period stops at its step).
    pub contact: Option<Contact>,
    /// The slip level under the rover during the period.
    pub slip: f32,
}

/// The rapier state restored at every reset.
#[derive(Clone)]
struct World {
    islands: IslandManager,
    broad_phase: BroadPhaseBvh,
    narrow_phase: NarrowPhase,
    bodies: RigidBodySet,
    colliders: ColliderSet,
    impulse_joints: ImpulseJointSet,
    multibody_joints: MultibodyJointSet,
    soft_bodies: SoftBodySet,
}

/// Tags of collider user data: the obstacle kind in the high bits, its index in the low ones.
const TAG_ROCK: u128 = 1 << 64;
const TAG_CRATER: u128 = 2 << 64;
const TAG_BOUNDARY: u128 = 3 << 64;

/// The rover on a field, in rapier2d.
pub struct RoverSim {
    field: Field,
    sand: SandMap,
    cfg: PhysicsConfig,
    params: IntegrationParameters,
    pipeline: PhysicsPipeline,
    ccd: CCDSolver,
    pristine: World,
    world: World,
    rover: RigidBodyHandle,
    rover_collider: ColliderHandle,
    rng: ChaCha8Rng,
    /// The drive's state: forward speed and turn rate before slip.
    drive: [f32; 2],
    goal: Point,
    time: f32,
}

impl RoverSim {
    /// A world of `field`'s obstacles (rocks at least `cfg.raster.hazard_height` high, craters) and
    /// boundary walls, with the rover at the field's start; slip noise seeded by `seed`.
    pub fn new(field: &Field, cfg: &PhysicsConfig, seed: u64) -> Result<Self, Error> {
        field.validate(&field.name)?;
        cfg.validate(field.cell_size)?;
        let mut w = World {
            islands: IslandManager::new(),
            broad_phase: BroadPhaseBvh::new(),
            narrow_phase: NarrowPhase::new(),
            bodies: RigidBodySet::new(),
            colliders: ColliderSet::new(),
            impulse_joints: ImpulseJointSet::new(),
            multibody_joints: MultibodyJointSet::new(),
            soft_bodies: SoftBodySet::new(),
        };
        let ground = w.bodies.insert(RigidBodyBuilder::fixed());
        for o in field.obstacles(cfg.raster.hazard_height) {
            let tag = match o.source {
                ObstacleSource::Rock(i) => TAG_ROCK | i as u128,
                ObstacleSource::Crater(i) => TAG_CRATER | i as u128,
                ObstacleSource::Boundary => TAG_BOUNDARY,
            };
            let c = ColliderBuilder::new(o.shape).position(o.pose).user_data(tag);
            w.colliders.insert_with_parent(c, ground, &mut w.bodies);
        }
        // Walls one metre thick, `wall_gap` outside the field: just beyond the rover's turning sweep from
        // an edge cell's centre, so that turning there is free and a move off the map meets the wall.
        let [sx, sy] = field.size;
        let g = wall_gap(cfg, field.cell_size) + 0.5;
        for (cx, cy, hx, hy) in [
            (sx / 2.0, -g, sx / 2.0 + g + 0.5, 0.5),
            (sx / 2.0, sy + g, sx / 2.0 + g + 0.5, 0.5),
            (-g, sy / 2.0, 0.5, sy / 2.0 + g + 0.5),
            (sx + g, sy / 2.0, 0.5, sy / 2.0 + g + 0.5),
        ] {
            let c = ColliderBuilder::cuboid(hx, hy).translation(Vector::new(cx, cy)).user_data(TAG_BOUNDARY);
            w.colliders.insert_with_parent(c, ground, &mut w.bodies);
        }
        let start = field.start;
        let body = RigidBodyBuilder::dynamic()
            .pose(Pose::new(Vector::new(start.position[0], start.position[1]), start.heading))
            .can_sleep(false);
        let rover = w.bodies.insert(body);
        let r = cfg.rover;
        let collider = ColliderBuilder::cuboid(r.length / 2.0, r.width / 2.0).mass(r.mass).friction(0.5);
        let rover_collider = w.colliders.insert_with_parent(collider, rover, &mut w.bodies);
        let params = IntegrationParameters { dt: cfg.dt(), ..IntegrationParameters::default() };
        let mut sim = Self {
            field: field.clone(),
            sand: field.sand_map(),
            cfg: *cfg,
            params,
            pipeline: PhysicsPipeline::new(),
            ccd: CCDSolver::new(),
            pristine: w.clone(),
            world: w,
            rover,
            rover_collider,
            rng: ChaCha8Rng::seed_from_u64(seed),
            drive: [0.0; 2],
            goal: start.position,
            time: 0.0,
        };
        // A step of zero length builds the broad phase's tree, so that ray casts work before the first
        // command and every reset starts from a world that already knows its colliders.
        sim.physics_step(0.0);
        sim.pristine = sim.world.clone();
        Ok(sim)
    }

    /// The field.
    pub fn field(&self) -> &Field {
        &self.field
    }

    /// The settings.
    pub fn config(&self) -> &PhysicsConfig {
        &self.cfg
    }

    /// Puts the rover at `pose`, at rest, with `goal` as the goal; the world returns to its state at
    /// construction. Fails when the rover's footprint there touches an obstacle or leaves the field.
    pub fn reset(&mut self, pose: Pose2d, goal: Point) -> Result<SimObservation, Error> {
        self.world = self.pristine.clone();
        let body = &mut self.world.bodies[self.rover];
        body.set_position(Pose::new(Vector::new(pose.x, pose.y), pose.heading), true);
        body.set_linvel(Vector::ZERO, true);
        body.set_angvel(0.0, true);
        self.drive = [0.0; 2];
        self.goal = goal;
        self.time = 0.0;
        if let Some(o) = self.footprint_hit(pose) {
            return Err(Error::Terrain {
                name: self.field.name.clone(),
                reason: format!("the rover at ({:.2}, {:.2}) overlaps {o:?}", pose.x, pose.y),
            });
        }
        self.physics_step(0.0);
        Ok(self.observe())
    }

    /// Reseeds the slip noise.
    pub fn reseed(&mut self, seed: u64) {
        self.rng = ChaCha8Rng::seed_from_u64(seed);
    }

    /// The slip noise's random stream.
    pub fn rng(&self) -> &ChaCha8Rng {
        &self.rng
    }

    /// Replaces the slip noise's random stream (to continue a run exactly).
    pub fn set_rng(&mut self, rng: ChaCha8Rng) {
        self.rng = rng;
    }

    /// The rover's pose.
    pub fn pose(&self) -> Pose2d {
        let b = &self.world.bodies[self.rover];
        let t = b.translation();
        Pose2d { x: t.x, y: t.y, heading: b.rotation().angle() }
    }

    /// Simulated time since the reset, s.
    pub fn time(&self) -> f32 {
        self.time
    }

    /// The drive's forward speed and turn rate (before slip).
    pub fn drive_state(&self) -> [f32; 2] {
        self.drive
    }

    /// The goal.
    pub fn goal(&self) -> Point {
        self.goal
    }

    /// What the rover observes now.
    pub fn observe(&self) -> SimObservation {
        SimObservation { pose: self.pose(), velocity: self.drive, goal: self.goal, ranges: self.ranges() }
    }

    /// Holds `cmd` for one control period; stops at the first step with a contact.
    pub fn step(&mut self, cmd: Command) -> SimStep {
        let d = self.cfg.drive;
        let pose = self.pose();
        let slip = self.sand.slip_at(pose.position());
        // Slip noise is drawn once per period, only on sand, so that firm ground consumes no randomness.
        let noise: [f32; 3] = if slip > 0.0 {
            [self.rng.random_range(0.0..1.0), self.rng.random_range(-1.0..1.0), self.rng.random_range(-1.0..1.0)]
        } else {
            [0.0; 3]
        };
        let target = [cmd.forward.clamp(-d.max_speed, d.max_speed), cmd.turn.clamp(-d.max_turn_rate, d.max_turn_rate)];
        let dt = self.cfg.dt();
        let mut contact = None;
        for _ in 0..self.cfg.substeps {
            self.drive[0] = approach(self.drive[0], target[0], d.max_accel * dt);
            self.drive[1] = approach(self.drive[1], target[1], d.max_turn_accel * dt);
            let s = self.cfg.slip;
            let [v, w] = self.drive;
            let forward = v * (1.0 - slip * s.speed_loss * noise[0]);
            let lateral = slip * s.lateral * noise[1] * v.abs();
            let turn = w + slip * s.yaw * noise[2] * (v.abs() + w.abs());
            let body = &mut self.world.bodies[self.rover];
            let rot = *body.rotation();
            body.set_linvel(rot.transform_vector(Vector::new(forward, lateral)), true);
            body.set_angvel(turn, true);
            self.physics_step(dt);
            self.time += dt;
            contact = self.contact();
            if contact.is_some() {
                break;
            }
        }
        SimStep { obs: self.observe(), contact, slip }
    }

    /// Stops the rover at once (the drive's state and the body's velocity to zero).
    pub fn stop(&mut self) {
        self.drive = [0.0; 2];
        let body = &mut self.world.bodies[self.rover];
        body.set_linvel(Vector::ZERO, true);
        body.set_angvel(0.0, true);
    }

    /// Ranges of the sensor fan from the rover's centre (the rover's own body excluded).
    pub fn ranges(&self) -> Vec<f32> {
        let s = self.cfg.sensors;
        self.cast_fan(s.rays, s.fov, s.range).into_iter().map(|(_, d)| d).collect()
    }

    /// Casts `rays` rays from the rover's centre over `fov` radians centred on its heading, from the
    /// leftmost; returns each ray's world angle and the distance to its first hit (`range` when none).
    /// A fan of the whole circle (fov 2π) spaces its rays evenly without casting the first one twice.
    pub fn cast_fan(&self, rays: usize, fov: f32, range: f32) -> Vec<(f32, f32)> {
        if rays == 0 {
            return Vec::new();
        }
        let w = &self.world;
        let filter = QueryFilter::default().exclude_rigid_body(self.rover);
        let query = w.broad_phase.as_query_pipeline(w.narrow_phase.query_dispatcher(), &w.bodies, &w.colliders, filter);
        let pose = self.pose();
        let origin = Vector::new(pose.x, pose.y);
        let full = fov >= std::f32::consts::TAU - 1e-4;
        let gaps = if full { rays } else { rays.saturating_sub(1).max(1) };
        (0..rays)
            .map(|i| {
                let t = if rays == 1 { 0.5 } else { i as f32 / gaps as f32 };
                let a = pose.heading + fov * (0.5 - t);
                let ray = Ray::new(origin, Vector::new(a.cos(), a.sin()));
                (a, query.cast_ray(&ray, range, true).map_or(range, |(_, toi)| toi))
            })
            .collect()
    }

    fn physics_step(&mut self, dt: f32) {
        let params = IntegrationParameters { dt, ..self.params };
        let w = &mut self.world;
        self.pipeline.step(
            Vector::ZERO,
            &params,
            &mut w.islands,
            &mut w.broad_phase,
            &mut w.narrow_phase,
            &mut w.bodies,
            &mut w.colliders,
            &mut w.impulse_joints,
            &mut w.multibody_joints,
            &mut w.soft_bodies,
            &mut self.ccd,
            &(),
            &(),
        );
    }

    /// The rover's strongest contact in the last step, if one counts as a collision.
    fn contact(&self) -> Option<Contact> {
        let c = self.cfg.contact;
        let w = &self.world;
        let mut best: Option<Contact> = None;
        for pair in w.narrow_phase.contact_pairs_with(self.rover_collider) {
            if !pair.has_any_active_contact() {
                continue;
            }
            let (other, rover_first) =
                if pair.collider1 == self.rover_collider { (pair.collider2, true) } else { (pair.collider1, false) };
            let impulse = pair.total_impulse_magnitude();
            for m in pair.manifolds() {
                for p in &m.points {
                    if p.dist > c.max_gap && impulse <= c.impulse_threshold {
                        continue;
                    }
                    // The point on the obstacle, in world coordinates.
                    let (handle, local) =
                        if rover_first { (pair.collider2, p.local_p2) } else { (pair.collider1, p.local_p1) };
                    let at = w.colliders[handle].position().transform_point(local);
                    if best.as_ref().is_none_or(|b| p.dist < b.gap) {
                        best = Some(Contact {
                            point: [at.x, at.y],
                            obstacle: source_of(w.colliders[other].user_data),
                            gap: p.dist,
                            impulse,
                            time: self.time,
                        });
                    }
                }
            }
        }
        best
    }

    /// The first obstacle the rover's footprint at `pose` would overlap.
    fn footprint_hit(&self, pose: Pose2d) -> Option<ObstacleSource> {
        let w = &self.world;
        let filter = QueryFilter::default().exclude_rigid_body(self.rover);
        let query = w.broad_phase.as_query_pipeline(w.narrow_phase.query_dispatcher(), &w.bodies, &w.colliders, filter);
        let r = self.cfg.rover;
        let shape = Cuboid::new(Vector::new(r.length / 2.0, r.width / 2.0));
        let at = Pose::new(Vector::new(pose.x, pose.y), pose.heading);
        query.intersect_shape(at, &shape).next().map(|(h, _)| source_of(w.colliders[h].user_data))
    }
}

/// How far outside the field the boundary walls stand, m: the rover's turning sweep beyond half a cell,
/// plus the drive's position tolerance (a move may end that far off the centre), plus 5 cm.
pub fn wall_gap(cfg: &PhysicsConfig, cell_size: f32) -> f32 {
    let r = cfg.rover;
    (0.5 * r.length.hypot(r.width) - 0.5 * cell_size).max(0.0) + cfg.drive.position_tolerance + 0.05
}

/// `from` moved towards `to` by at most `step`.
fn approach(from: f32, to: f32, step: f32) -> f32 {
    from + (to - from).clamp(-step, step)
}

fn source_of(tag: u128) -> ObstacleSource {
    let index = (tag & u64::MAX as u128) as u32;
    match tag >> 64 {
        1 => ObstacleSource::Rock(index),
        2 => ObstacleSource::Crater(index),
        _ => ObstacleSource::Boundary,
    }
}
