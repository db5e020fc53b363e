//! The physics world as an [`Env`]: the discrete-action wrapper over [`RoverSim`].
//!
//! A move drives the rover to the centre of the neighbouring cell ([`drive_to`]); the observation is the
//! cell the rover's centre is in, as in the grid world, and the goal is reached when that cell is the
//! goal at the end of a move. A collision is a real contact with an obstacle collider (or the boundary
//! walls: [`Collision::Border`]), never a grid lookup; it ends the episode with −1. The task (goal set,
//! step limit, shortest paths) is the grid's, so one policy runs in both worlds. `info.physics` carries
//! the continuous pose, the simulated time, the slip and the contact.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::contract::{Action, Collision, Env, GoalReward, PhysicsInfo, ResetOptions, Step, StepInfo};
use super::kind::EnvKind;
use super::task::{ObsEncoding, Observation, Task};
use crate::error::Error;
use crate::world::physics::{MoveEnd, PhysicsConfig, Pose2d, RoverSim, drive_to};
use crate::world::sensing::{Belief, SensingConfig, View, sense_rays};
use crate::world::terrain::cell_centre;
use crate::world::terrain::{ObstacleSource, Terrain};
use crate::world::{Cell, Move};

/// Mixed into the env's seed for the simulator's slip noise, so that it does not repeat the goal draws.
const SLIP_STREAM: u64 = 0x5eed_5119;

/// The physics world behind the grid env's contract.
pub struct PhysicsEnv {
    task: Task,
    encoding: ObsEncoding,
    sensing: SensingConfig,
    belief: Belief,
    /// The rasteriser's margin: a ray's hit blocks the cells the rock blocks on the grid.
    margin: f32,
    sim: RoverSim,
    rng: ChaCha8Rng,
    agent: Cell,
    goal: Cell,
    steps: u32,
    heading: f32,
}

#[derive(Serialize, Deserialize)]
struct RandomState {
    goals: ChaCha8Rng,
    slip: ChaCha8Rng,
}

impl PhysicsEnv {
    /// A physics env on `terrain`'s continuous field (an ASCII map's built by [`Terrain::field`]), goal
    /// draws and slip seeded by `seed`, observations one-hot encoded.
    pub fn new(terrain: Terrain, cfg: &PhysicsConfig, seed: u64) -> Result<Self, Error> {
        let field = terrain.field().into_owned();
        if field.cells() != (terrain.grid.width(), terrain.grid.height()) {
            return Err(Error::Terrain {
                name: terrain.name.clone(),
                reason: "the continuous field and the grid differ in size".into(),
            });
        }
        let sim = RoverSim::new(&field, cfg, seed ^ SLIP_STREAM)?;
        let task = Task::new(terrain)?;
        let start = task.terrain.start;
        let goal = task.goals[0];
        let heading = field.start.heading;
        let belief = Belief::new(task.terrain.grid.width(), task.terrain.grid.height());
        let mut env = Self {
            task,
            encoding: ObsEncoding::default(),
            sensing: SensingConfig::default(),
            belief,
            margin: cfg.raster.margin,
            sim,
            rng: ChaCha8Rng::seed_from_u64(seed),
            agent: start,
            goal,
            steps: 0,
            heading,
        };
        env.place(start)?;
        Ok(env)
    }

    /// The same env with observations encoded as `encoding`.
    pub fn with_encoding(mut self, encoding: ObsEncoding) -> Self {
        self.encoding = encoding;
        self
    }

    /// The same env with the ray fan and window `sensing` (checked).
    pub fn with_sensing(mut self, sensing: SensingConfig) -> Result<Self, Error> {
        sensing.validate()?;
        let t = &self.task.terrain;
        sensing.check_map(t.grid.width(), t.grid.height(), &t.name)?;
        self.sensing = sensing;
        Ok(self)
    }

    /// The simulator under the wrapper.
    pub fn sim(&self) -> &RoverSim {
        &self.sim
    }

    /// The current observation.
    pub fn observation(&self) -> Observation {
        let view = match self.encoding {
            ObsEncoding::Local => View::capture(&self.belief, self.agent, self.sensing.layout()),
            _ => View::default(),
        };
        Observation { agent: self.agent, goal: self.goal, view }
    }

    /// Casts the belief's ray fan from the rover's pose: only what its rays see becomes known.
    fn sense(&mut self) {
        let s = &self.sensing;
        let cell = self.task.terrain.cell_size;
        let range = s.range * cell;
        let rays = self.sim.cast_fan(s.rays, s.fov, range);
        let p = self.sim.pose();
        sense_rays(&mut self.belief, [p.x, p.y], rays, range, cell, self.margin);
        self.belief.visit(self.agent);
    }

    /// Puts the rover at the start cell's centre with the field's start heading.
    fn place(&mut self, start: Cell) -> Result<(), Error> {
        let s = self.task.terrain.cell_size;
        let [x, y] = cell_centre(start, s);
        let goal = cell_centre(self.goal, s);
        self.sim.reset(Pose2d { x, y, heading: self.heading }, goal)?;
        self.agent = start;
        Ok(())
    }
}

/// The shared sparse reward.
impl GoalReward for PhysicsEnv {}

impl Env for PhysicsEnv {
    fn kind(&self) -> EnvKind {
        EnvKind::Physics
    }

    fn pose(&self) -> Option<Pose2d> {
        Some(self.sim().pose())
    }

    fn task(&self) -> &Task {
        &self.task
    }

    fn obs_dim(&self) -> usize {
        self.task.obs_dim(self.encoding, &self.sensing)
    }

    fn belief(&self) -> Option<&Belief> {
        Some(&self.belief)
    }

    fn sensing(&self) -> Option<&SensingConfig> {
        Some(&self.sensing)
    }

    fn encode(&self, obs: &Observation, out: &mut [f32]) {
        self.task.encode(self.encoding, &self.sensing, obs, out);
    }

    fn reset(&mut self, options: ResetOptions) -> Result<Observation, Error> {
        if let Some(seed) = options.seed {
            self.rng = ChaCha8Rng::seed_from_u64(seed);
            self.sim.reseed(seed ^ SLIP_STREAM);
        }
        self.goal = self.task.choose_goal(options.goal, &mut self.rng)?;
        let start = self.task.choose_start(options.start, self.goal)?;
        self.steps = 0;
        self.place(start)?;
        self.belief.clear();
        self.sense();
        Ok(self.observation())
    }

    fn step(&mut self, action: Action) -> Step {
        self.steps += 1;
        let terrain = &self.task.terrain;
        let (dx, dy) = Move::from_index(action).unwrap_or(Move::Up).delta();
        // The target is the neighbouring cell's centre, even when it lies off the map: the walls then
        // stop the rover, which is the border collision.
        let s = terrain.cell_size;
        let target = [(self.agent.x as f32 + 0.5 + dx as f32) * s, (self.agent.y as f32 + 0.5 + dy as f32) * s];
        let heading = (dy as f32).atan2(dx as f32);
        let report = drive_to(&mut self.sim, target, heading);
        self.agent = self.sim.field().cell_of(report.pose.position());
        let collision = report.contact.map(|c| match c.obstacle {
            ObstacleSource::Boundary => Collision::Border,
            _ => Collision::Obstacle(self.sim.field().cell_of(c.point)),
        });
        debug_assert!(report.end != MoveEnd::Contact || collision.is_some());
        let physics = PhysicsInfo {
            pose: report.pose,
            sim_time: report.sim_time,
            slip: report.slip,
            arrived: report.end == MoveEnd::Arrived,
            contact: report.contact,
        };
        if collision.is_none() {
            self.sense();
        }
        let info = StepInfo { collision, steps: self.steps, physics: Some(physics) };
        let terminated = self.compute_terminated(self.agent, self.goal, &info);
        Step {
            obs: self.observation(),
            reward: self.compute_reward(self.agent, self.goal, &info),
            terminated,
            truncated: !terminated && self.steps >= self.task.step_limit,
            info,
        }
    }

    fn random_state(&self) -> Vec<u8> {
        let state = RandomState { goals: self.rng.clone(), slip: self.sim.rng().clone() };
        postcard::to_allocvec(&state).expect("generators serialise")
    }

    fn set_random_state(&mut self, state: &[u8]) -> Result<(), Error> {
        let s: RandomState = postcard::from_bytes(state)
            .map_err(|e| Error::Config(format!("bad random state of the physics env: {e}")))?;
        self.rng = s.goals;
        self.sim.set_rng(s.slip);
        Ok(())
    }
}
