//! The continuous-control world: speed and turn-rate commands, the rover's position as the achieved goal.
//!
//! `observation` is `[x, y, cos θ, sin θ, v, ω, r₁ … rₙ]`: the position scaled to [−1, 1] over the
//! field, the heading as a unit vector, forward speed and turn rate as fractions of their limits, and
//! the ray-cast ranges as fractions of the sensor's range. The goals are positions in metres.

use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::replay::Replay;
use crate::value_error;
use crate::world::{Arrays, StepTuple, grid_array, rewards_of, settings};
use marsnav::world::Cell;
use marsnav::world::env::{ContinuousConfig, ContinuousEnv, ContinuousStep, ResetOptions, continuous_reward};
use marsnav::world::physics::{Command, PhysicsConfig, SimObservation};
use marsnav::world::terrain::{ObstacleSource, Terrain};

/// The continuous world with goals, rewards and a time limit.
#[pyclass(module = "marsnav._native")]
pub struct ContinuousCore {
    env: ContinuousEnv,
    physics: PhysicsConfig,
    last: SimObservation,
    done: bool,
    /// The episode so far, for pickling.
    replay: Replay<(f32, f32)>,
}

impl ContinuousCore {
    /// Starts an episode with `options`, keeping what a replay needs.
    fn begin(&mut self, options: ResetOptions) -> PyResult<()> {
        self.replay.begin(self.env.random_state(), &options);
        self.last = self.env.reset(options).map_err(value_error)?;
        self.done = false;
        Ok(())
    }

    /// The cell holding the point `(x, y)`, m; refused outside the field.
    fn cell_at(&self, (x, y): (f32, f32)) -> PyResult<Cell> {
        let t = &self.env.task().terrain;
        let (s, w, h) = (t.cell_size, t.grid.width(), t.grid.height());
        let inside = |v: f32, n: u16| v.is_finite() && v >= 0.0 && v < n as f32 * s;
        if !(inside(x, w) && inside(y, h)) {
            return Err(value_error(format!(
                "goal ({x}, {y}) m lies outside the {} m × {} m field",
                w as f32 * s,
                h as f32 * s
            )));
        }
        Ok(Cell::new((x / s) as u16, (y / s) as u16))
    }

    fn arrays<'py>(&self, py: Python<'py>) -> Arrays<'py> {
        let o = &self.last;
        let f = self.env.sim().field();
        let (w, h) = (f.size[0].max(1e-3), f.size[1].max(1e-3));
        let d = self.physics.drive;
        let range = self.physics.sensors.range.max(1e-6);
        let mut v = Vec::with_capacity(6 + o.ranges.len());
        v.extend_from_slice(&[
            2.0 * o.pose.x / w - 1.0,
            2.0 * o.pose.y / h - 1.0,
            o.pose.heading.cos(),
            o.pose.heading.sin(),
            o.velocity[0] / d.max_speed,
            o.velocity[1] / d.max_turn_rate,
        ]);
        v.extend(o.ranges.iter().map(|r| r / range));
        (v.into_pyarray(py), PyArray1::from_slice(py, &[o.pose.x, o.pose.y]), PyArray1::from_slice(py, &o.goal))
    }

    fn info<'py>(&self, py: Python<'py>, s: &ContinuousStep) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("steps", s.steps)?;
        d.set_item("slip", s.slip)?;
        d.set_item("pose", (s.obs.pose.x, s.obs.pose.y, s.obs.pose.heading))?;
        match &s.contact {
            None => d.set_item("contact", py.None())?,
            Some(c) => {
                let what = match c.obstacle {
                    ObstacleSource::Rock(_) => "rock",
                    ObstacleSource::Crater(_) => "crater",
                    ObstacleSource::Boundary => "boundary",
                };
                d.set_item("contact", what)?;
                d.set_item("contact_point", (c.point[0], c.point[1]))?;
            }
        }
        let success = s.terminated && s.contact.is_none();
        d.set_item("is_success", success)?;
        let outcome = if success {
            Some("success")
        } else if s.terminated {
            Some("collision")
        } else if s.truncated {
            Some("timeout")
        } else {
            None
        };
        d.set_item("outcome", outcome)?;
        Ok(d)
    }
}

#[pymethods]
impl ContinuousCore {
    /// The continuous world on `terrain`; `physics` and `task` are JSON objects of settings (the
    /// `[physics]` section of a configuration file; `goal_radius`, `periods_per_move`).
    #[new]
    #[pyo3(signature = (terrain, seed = 0, physics = None, task = None))]
    fn new(terrain: &str, seed: u64, physics: Option<&str>, task: Option<&str>) -> PyResult<Self> {
        let physics: PhysicsConfig = settings(physics, "physics")?;
        let cfg: ContinuousConfig = settings(task, "task")?;
        let terrain = Terrain::resolve(terrain, &physics.raster).map_err(value_error)?;
        let mut env = ContinuousEnv::new(terrain, &physics, cfg, seed).map_err(value_error)?;
        let options = ResetOptions { seed: Some(seed), ..Default::default() };
        let mut replay = Replay::default();
        replay.begin(env.random_state(), &options);
        let last = env.reset(options).map_err(value_error)?;
        Ok(Self { env, physics, last, done: false, replay })
    }

    /// Starts an episode, its goal the cell holding the point `goal` (metres) when given: the goal is
    /// then that cell's centre; returns `(observation, achieved_goal, desired_goal)`.
    #[pyo3(signature = (seed = None, goal = None))]
    fn reset<'py>(&mut self, py: Python<'py>, seed: Option<u64>, goal: Option<(f32, f32)>) -> PyResult<Arrays<'py>> {
        let goal = goal.map(|g| self.cell_at(g)).transpose()?;
        self.begin(ResetOptions { seed, goal, start: None })?;
        Ok(self.arrays(py))
    }

    /// The episode so far as bytes, from which [`ContinuousCore::restore`] rebuilds it exactly.
    fn state(&self) -> Vec<u8> {
        self.replay.to_bytes()
    }

    /// Rebuilds what [`ContinuousCore::state`] saved, on a core made with the same arguments.
    fn restore(&mut self, state: &[u8]) -> PyResult<()> {
        let replay = Replay::<(f32, f32)>::from_bytes(state)?;
        self.env.set_random_state(&replay.before_reset).map_err(value_error)?;
        self.begin(replay.options())?;
        for &(forward, turn) in &replay.actions {
            let s = self.env.step(Command { forward, turn });
            self.replay.actions.push((forward, turn));
            self.done = s.done();
            self.last = s.obs;
        }
        Ok(())
    }

    /// Holds `(forward speed m/s, turn rate rad/s)` for one control period; returns
    /// `(observation, achieved_goal, desired_goal, reward, terminated, truncated, info)`.
    fn step<'py>(&mut self, py: Python<'py>, action: PyReadonlyArray1<'py, f32>) -> PyResult<StepTuple<'py>> {
        let a = action.as_slice().map_err(value_error)?;
        let [forward, turn] = a else {
            return Err(value_error(format!("an action is [forward speed, turn rate]; got {} values", a.len())));
        };
        if !(forward.is_finite() && turn.is_finite()) {
            return Err(value_error(format!("the action [{forward}, {turn}] is not finite")));
        }
        if self.done {
            return Err(value_error("the episode is over: call reset() before stepping again"));
        }
        let s = self.env.step(Command { forward: *forward, turn: *turn });
        self.replay.actions.push((*forward, *turn));
        self.done = s.done();
        self.last = s.obs.clone();
        let (o, ach, des) = self.arrays(py);
        Ok((o, ach, des, s.reward, s.terminated, s.truncated, self.info(py, &s)?))
    }

    /// Number of range rays.
    #[getter]
    fn rays(&self) -> usize {
        self.physics.sensors.rays
    }

    /// Top forward speed, m/s.
    #[getter]
    fn max_speed(&self) -> f32 {
        self.physics.drive.max_speed
    }

    /// Top turn rate, rad/s.
    #[getter]
    fn max_turn_rate(&self) -> f32 {
        self.physics.drive.max_turn_rate
    }

    /// Distance within which the goal counts as reached, m.
    #[getter]
    fn goal_radius(&self) -> f32 {
        self.env.config().goal_radius
    }

    /// Control periods per episode.
    #[getter]
    fn time_limit(&self) -> u32 {
        self.env.time_limit()
    }

    /// Field size `(width, height)`, m.
    #[getter]
    fn size_m(&self) -> (f32, f32) {
        let f = self.env.sim().field();
        (f.size[0], f.size[1])
    }

    /// Cell side, m.
    #[getter]
    fn cell_size(&self) -> f32 {
        self.env.task().terrain.cell_size
    }

    /// The terrain's name.
    #[getter]
    fn name(&self) -> String {
        self.env.task().terrain.name.clone()
    }

    /// The rover's pose `(x, y, heading)`.
    #[getter]
    fn pose(&self) -> (f32, f32, f32) {
        let p = self.last.pose;
        (p.x, p.y, p.heading)
    }

    /// The goal position, m.
    #[getter]
    fn goal(&self) -> (f32, f32) {
        (self.last.goal[0], self.last.goal[1])
    }

    /// The latest ranges, m.
    fn ranges(&self) -> Vec<f32> {
        self.last.ranges.clone()
    }

    /// The obstacle map of the grid under the field, as [`crate::world::WorldCore::grid`] gives it.
    fn grid<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray2<u8>> {
        let g = &self.env.task().terrain.grid;
        grid_array(g, |c| g.is_blocked(c) as u8).into_pyarray(py)
    }
}

/// The library's continuous reward for each row of `achieved` and `desired` positions (`(n, 2)`, m),
/// with `contact` marking the steps that ended on a contact.
#[pyfunction]
pub fn continuous_rewards<'py>(
    py: Python<'py>,
    achieved: PyReadonlyArray2<'py, f32>,
    desired: PyReadonlyArray2<'py, f32>,
    contact: PyReadonlyArray1<'py, bool>,
    radius: f32,
) -> PyResult<Bound<'py, PyArray1<f32>>> {
    rewards_of(py, achieved, desired, contact, "contact", |a, d, c| continuous_reward(a, d, c, radius))
}
