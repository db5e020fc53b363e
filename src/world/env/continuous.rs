//! The continuous-control world as episodes: the rover driven by forward-speed and turn-rate commands,
//! one control period a step, towards the centre of a goal cell drawn from the grid task's goal set.
//!
//! The goal is reached when the rover's centre comes within [`ContinuousConfig::goal_radius`] of the
//! goal's centre (+1, the end); a contact with a rock, a crater or the boundary ends the episode with −1;
//! the time limit is the grid task's step limit in moves times [`ContinuousConfig::periods_per_move`]
//! control periods. The achieved goal is the rover's position, so that hindsight relabelling works on
//! positions in metres ([`continuous_reward`] is the rule, as a function of both).

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::contract::ResetOptions;
use super::task::Task;
use crate::error::Error;
use crate::world::Cell;
use crate::world::physics::{Command, Contact, PhysicsConfig, Pose2d, RoverSim, SimObservation};
use crate::world::terrain::{Point, Terrain, cell_centre};

/// Mixed into the env's seed for the simulator's slip noise, so that it does not repeat the goal draws.
const SLIP_STREAM: u64 = 0x5eed_5119;

/// The continuous task's own settings (the rover, its drive and its sensors are the [`PhysicsConfig`]'s).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ContinuousConfig {
    /// Distance from the goal cell's centre within which the goal counts as reached, m (half a 3 m cell).
    pub goal_radius: f32,
    /// Control periods per move of the grid task's step limit: the time limit is
    /// `step_limit × periods_per_move` periods. 30 periods of 0.1 s are about a quarter turn (1.05 s at
    /// the default top turn rate) and a 3 m drive (2 s at the top speed); the step limit itself, about
    /// twice a shortest path, is the time to spare.
    pub periods_per_move: u32,
}

impl Default for ContinuousConfig {
    fn default() -> Self {
        Self { goal_radius: 1.5, periods_per_move: 30 }
    }
}

impl ContinuousConfig {
    /// Checks ranges; the error names the setting.
    pub fn validate(&self) -> Result<(), Error> {
        if !(self.goal_radius.is_finite() && self.goal_radius > 0.0) {
            return Err(Error::Config(format!(
                "goal_radius must be a positive distance in m, got {}",
                self.goal_radius
            )));
        }
        if self.periods_per_move == 0 || self.periods_per_move > 10_000 {
            return Err(Error::Config(format!(
                "periods_per_move must be between 1 and 10000, got {}",
                self.periods_per_move
            )));
        }
        Ok(())
    }
}

/// The reward of the continuous world, as a function of (achieved position, desired position, whether
/// the step ended on a contact): −1 on a contact, +1 within `radius` of the goal, 0 otherwise.
pub fn continuous_reward(achieved: Point, desired: Point, contact: bool, radius: f32) -> f32 {
    if contact {
        -1.0
    } else if reached(achieved, desired, radius) {
        1.0
    } else {
        0.0
    }
}

/// Whether `achieved` lies within `radius` of `desired`.
pub fn reached(achieved: Point, desired: Point, radius: f32) -> bool {
    let (dx, dy) = (achieved[0] - desired[0], achieved[1] - desired[1]);
    dx * dx + dy * dy <= radius * radius
}

/// One control period of [`ContinuousEnv::step`].
#[derive(Clone, Debug, PartialEq)]
pub struct ContinuousStep {
    /// What the rover observes at the end of the period.
    pub obs: SimObservation,
    /// [`continuous_reward`] of the period.
    pub reward: f32,
    /// A terminal state: goal reached or contact.
    pub terminated: bool,
    /// The time limit ran out in a non-terminal state.
    pub truncated: bool,
    /// The contact that ended the period, if any.
    pub contact: Option<Contact>,
    /// Control periods in the episode so far, this one included.
    pub steps: u32,
    /// The slip level under the rover during the period.
    pub slip: f32,
}

impl ContinuousStep {
    /// Whether the episode is over.
    pub fn done(&self) -> bool {
        self.terminated || self.truncated
    }
}

/// The continuous-control world: [`RoverSim`] with goals, rewards and a time limit.
pub struct ContinuousEnv {
    task: Task,
    cfg: ContinuousConfig,
    sim: RoverSim,
    rng: ChaCha8Rng,
    goal: Cell,
    heading: f32,
    steps: u32,
}

impl ContinuousEnv {
    /// The continuous world on `terrain`'s field (an ASCII map's built by [`Terrain::field`]), goal draws
    /// and slip seeded by `seed`.
    pub fn new(terrain: Terrain, physics: &PhysicsConfig, cfg: ContinuousConfig, seed: u64) -> Result<Self, Error> {
        cfg.validate()?;
        let field = terrain.field().into_owned();
        let sim = RoverSim::new(&field, physics, seed ^ SLIP_STREAM)?;
        let task = Task::new(terrain)?;
        let goal = task.goals[0];
        let mut env =
            Self { task, cfg, sim, rng: ChaCha8Rng::seed_from_u64(seed), goal, heading: field.start.heading, steps: 0 };
        env.reset(ResetOptions { goal: Some(goal), ..ResetOptions::default() })?;
        Ok(env)
    }

    /// The task: terrain, goal set, step limit in moves.
    pub fn task(&self) -> &Task {
        &self.task
    }

    /// The settings.
    pub fn config(&self) -> &ContinuousConfig {
        &self.cfg
    }

    /// The simulator.
    pub fn sim(&self) -> &RoverSim {
        &self.sim
    }

    /// The goal cell.
    pub fn goal(&self) -> Cell {
        self.goal
    }

    /// Control periods per episode.
    pub fn time_limit(&self) -> u32 {
        self.task.step_limit.saturating_mul(self.cfg.periods_per_move)
    }

    /// The state of its random streams (goals, sand slip), so that a caller can take an episode up again
    /// exactly.
    pub fn random_state(&self) -> Vec<u8> {
        postcard::to_allocvec(&(&self.rng, self.sim.rng())).expect("generators serialise")
    }

    /// Restores what [`ContinuousEnv::random_state`] returned.
    pub fn set_random_state(&mut self, state: &[u8]) -> Result<(), Error> {
        let (goals, slip): (ChaCha8Rng, ChaCha8Rng) = postcard::from_bytes(state)
            .map_err(|e| Error::Config(format!("bad random state of the continuous env: {e}")))?;
        self.rng = goals;
        self.sim.set_rng(slip);
        Ok(())
    }

    /// Starts an episode: the rover at rest at the start cell's centre (or `options.start`'s) with the
    /// field's start heading, the goal `options.goal` or one drawn from the goal set.
    pub fn reset(&mut self, options: ResetOptions) -> Result<SimObservation, Error> {
        if let Some(seed) = options.seed {
            self.rng = ChaCha8Rng::seed_from_u64(seed);
            self.sim.reseed(seed ^ SLIP_STREAM);
        }
        self.goal = self.task.choose_goal(options.goal, &mut self.rng)?;
        let start = self.task.choose_start(options.start, self.goal)?;
        let s = self.task.terrain.cell_size;
        let [x, y] = cell_centre(start, s);
        self.steps = 0;
        self.sim.reset(Pose2d { x, y, heading: self.heading }, cell_centre(self.goal, s))
    }

    /// Holds `cmd` for one control period.
    pub fn step(&mut self, cmd: Command) -> ContinuousStep {
        self.steps += 1;
        let step = self.sim.step(cmd);
        let achieved = step.obs.pose.position();
        let contact = step.contact.is_some();
        let reward = continuous_reward(achieved, step.obs.goal, contact, self.cfg.goal_radius);
        let terminated = contact || reached(achieved, step.obs.goal, self.cfg.goal_radius);
        ContinuousStep {
            truncated: !terminated && self.steps >= self.time_limit(),
            obs: step.obs,
            reward,
            terminated,
            contact: step.contact,
            steps: self.steps,
            slip: step.slip,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::physics::SensorConfig;

    /// Turns towards `bearing` (of the rover's position), then drives at 1 m/s, until the episode ends.
    fn drive(env: &mut ContinuousEnv, bearing: impl Fn(&Pose2d) -> f32) -> ContinuousStep {
        for _ in 0..400 {
            let p = env.sim().pose();
            let turn = crate::world::physics::angle_diff(bearing(&p), p.heading);
            let cmd = if turn.abs() > 0.05 {
                Command { forward: 0.0, turn: 3.0 * turn }
            } else {
                Command { forward: 1.0, turn: 0.0 }
            };
            let s = env.step(cmd);
            if s.done() {
                return s;
            }
        }
        panic!("the episode did not end");
    }

    #[test]
    fn driving_at_the_goal_reaches_it_and_into_the_boundary_collides() {
        let terrain = Terrain::bundled("paper-10x10").unwrap();
        let physics =
            PhysicsConfig { sensors: SensorConfig { rays: 5, ..SensorConfig::default() }, ..Default::default() };
        let mut env = ContinuousEnv::new(terrain, &physics, ContinuousConfig::default(), 0).unwrap();
        // The start is (0, 0); its east neighbour is free on the paper's 10×10 map.
        let obs = env.reset(ResetOptions::goal(Cell::new(1, 0))).unwrap();
        assert_eq!(obs.ranges.len(), 5);
        let goal = obs.goal;
        let s = drive(&mut env, |p| (goal[1] - p.y).atan2(goal[0] - p.x));
        assert!(s.terminated && s.reward == 1.0 && s.contact.is_none(), "{s:?}");
        // Straight south from the start leaves the field: the boundary wall is a contact, −1.
        env.reset(ResetOptions::goal(Cell::new(1, 0))).unwrap();
        let s = drive(&mut env, |_| -std::f32::consts::FRAC_PI_2);
        assert!(s.terminated && s.reward == -1.0 && s.contact.is_some(), "{s:?}");
    }

    #[test]
    fn the_time_limit_truncates_and_bad_settings_are_named() {
        let terrain = Terrain::bundled("paper-10x10").unwrap();
        let cfg = ContinuousConfig { periods_per_move: 1, ..ContinuousConfig::default() };
        let mut env = ContinuousEnv::new(terrain.clone(), &PhysicsConfig::default(), cfg, 0).unwrap();
        assert_eq!(env.time_limit(), env.task().step_limit);
        let mut steps = 0;
        loop {
            let s = env.step(Command::default());
            steps += 1;
            if s.done() {
                assert!(s.truncated && !s.terminated);
                break;
            }
        }
        assert_eq!(steps, env.time_limit());
        let bad = ContinuousConfig { goal_radius: -1.0, ..ContinuousConfig::default() };
        let e = ContinuousEnv::new(terrain, &PhysicsConfig::default(), bad, 0).err().unwrap();
        assert!(e.to_string().contains("goal_radius"), "{e}");
    }
}
