//! The grid world and the physics world behind one core, with goal-conditioned observations.
//!
//! An observation reaches Python as three arrays: `observation`, the part of the network input that does
//! not depend on the goal (the agent's coordinates, its one-hot column and row, or the sensed window),
//! and `achieved_goal` / `desired_goal`, the agent's cell and the goal cell as `[x, y]`. Relabelling a
//! goal then changes only `desired_goal`, and the reward of any pair comes from the library's
//! [`sparse_reward`].

use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2, ndarray::Array2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::replay::Replay;
use crate::value_error;
use marsnav::usecase::make_env;
use marsnav::world::env::{Collision, Env, EnvKind, ObsEncoding, Observation, ResetOptions, Step};
use marsnav::world::env::{StepInfo, sparse_reward};
use marsnav::world::physics::PhysicsConfig;
use marsnav::world::sensing::{GOAL_FEATURES, Knowledge, LocalLayout, SensingConfig, View};
use marsnav::world::terrain::Terrain;
use marsnav::world::{Cell, Grid, WorldSettings};

/// An observation as Python receives it: `(observation, achieved_goal, desired_goal)`.
pub(crate) type Arrays<'py> = (Bound<'py, PyArray1<f32>>, Bound<'py, PyArray1<f32>>, Bound<'py, PyArray1<f32>>);

/// A step as Python receives it: the observation's arrays, reward, terminated, truncated, info.
pub(crate) type StepTuple<'py> = (
    Bound<'py, PyArray1<f32>>,
    Bound<'py, PyArray1<f32>>,
    Bound<'py, PyArray1<f32>>,
    f32,
    bool,
    bool,
    Bound<'py, PyDict>,
);

/// Parses a JSON object of settings (`None`: the defaults); the error names what was wrong.
pub(crate) fn settings<T: serde::de::DeserializeOwned + Default>(json: Option<&str>, what: &str) -> PyResult<T> {
    match json {
        None => Ok(T::default()),
        Some(text) => serde_json::from_str(text).map_err(|e| value_error(format!("{what} settings: {e}"))),
    }
}

/// What every discrete world is made of, read from the constructor's arguments: the terrain, the
/// encoding (by its name), the physics and the sensing settings, checked as the command line checks
/// them ([`WorldSettings`]).
pub(crate) fn world_settings(
    terrain: &str,
    obs: &str,
    physics: Option<&str>,
    sensing: Option<&str>,
) -> PyResult<(Terrain, ObsEncoding, PhysicsConfig, SensingConfig)> {
    let encoding: ObsEncoding = obs.parse().map_err(value_error)?;
    let settings = WorldSettings { physics: settings(physics, "physics")?, sensing: settings(sensing, "sensing")? };
    settings.validate().map_err(value_error)?;
    let terrain = Terrain::resolve(terrain, &settings.physics.raster).map_err(value_error)?;
    Ok((terrain, encoding, settings.physics, settings.sensing))
}

/// Length of the goal part at the end of `encoding`'s network input on a `width` × `height` map.
pub(crate) fn goal_dim(encoding: ObsEncoding, width: u16, height: u16) -> usize {
    match encoding {
        ObsEncoding::Coords => 2,
        ObsEncoding::OneHot => width as usize + height as usize,
        ObsEncoding::Local => GOAL_FEATURES,
    }
}

/// A cell from an `[x, y]` pair of floats (rounded), checked against the map.
pub(crate) fn cell_of(xy: &[f32], width: u16, height: u16) -> PyResult<Cell> {
    let ok = |v: f32, n: u16| v.is_finite() && v > -0.5 && v < n as f32 - 0.5;
    match xy {
        [x, y] if ok(*x, width) && ok(*y, height) => Ok(Cell::new(x.round() as u16, y.round() as u16)),
        _ => Err(value_error(format!("{xy:?} is not a cell [x, y] of the {width}×{height} map"))),
    }
}

/// The observation of `obs` as `(observation, achieved_goal, desired_goal)` (the goal-free part of the
/// network input written into `input`).
pub(crate) fn split<'py>(
    py: Python<'py>,
    env: &dyn Env,
    obs: &Observation,
    input: &mut [f32],
    agent_dim: usize,
) -> Arrays<'py> {
    env.encode(obs, input);
    (
        PyArray1::from_slice(py, &input[..agent_dim]),
        PyArray1::from_slice(py, &[obs.agent.x as f32, obs.agent.y as f32]),
        PyArray1::from_slice(py, &[obs.goal.x as f32, obs.goal.y as f32]),
    )
}

/// The step's info as a dict: `steps`, `collision` (`None`, `"obstacle"` or `"border"`), `is_success`,
/// `outcome`, and in the physics world `pose`, `sim_time`, `slip` and `arrived`.
pub(crate) fn info_dict<'py>(py: Python<'py>, step: &Step) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("steps", step.info.steps)?;
    match step.info.collision {
        None => d.set_item("collision", py.None())?,
        Some(Collision::Border) => d.set_item("collision", "border")?,
        Some(Collision::Obstacle(c)) => {
            d.set_item("collision", "obstacle")?;
            d.set_item("obstacle", (c.x, c.y))?;
        }
    }
    let outcome = step.outcome();
    d.set_item("is_success", outcome == Some(marsnav::world::env::Outcome::Success))?;
    d.set_item("outcome", outcome.map(|o| o.name()))?;
    if let Some(p) = step.info.physics {
        d.set_item("pose", (p.pose.x, p.pose.y, p.pose.heading))?;
        d.set_item("sim_time", p.sim_time)?;
        d.set_item("slip", p.slip)?;
        d.set_item("arrived", p.arrived)?;
    }
    Ok(d)
}

/// A grid as a `(height, width)` array, row `y` holding the cells of that row.
pub(crate) fn grid_array(grid: &Grid, value: impl Fn(Cell) -> u8) -> Array2<u8> {
    let (w, h) = (grid.width() as usize, grid.height() as usize);
    Array2::from_shape_fn((h, w), |(y, x)| value(Cell::new(x as u16, y as u16)))
}

/// The discrete task in the grid world or the physics world.
#[pyclass(module = "marsnav._native")]
pub struct WorldCore {
    pub(crate) env: Box<dyn Env + Send + Sync>,
    pub(crate) obs: Observation,
    input: Vec<f32>,
    agent_dim: usize,
    pub(crate) encoding: ObsEncoding,
    window: u16,
    done: bool,
    /// The episode so far, for pickling.
    replay: Replay<u8>,
}

impl WorldCore {
    /// Starts an episode with `options`, keeping what a replay needs.
    fn begin(&mut self, options: ResetOptions) -> PyResult<()> {
        self.replay.begin(self.env.random_state(), &options);
        self.obs = self.env.reset(options).map_err(value_error)?;
        self.done = false;
        Ok(())
    }

    fn checked_action(action: i64) -> PyResult<usize> {
        if (0..4).contains(&action) {
            Ok(action as usize)
        } else {
            Err(value_error(format!("action {action} is not a move: 0 up, 1 down, 2 left, 3 right")))
        }
    }
}

#[pymethods]
impl WorldCore {
    /// The task on `terrain` (a file, a bundled name or a `gen:` spec) in `world` (`grid` or
    /// `physics`), observed as `obs` (`coords`, `one-hot`, `local`); `physics` and `sensing` are JSON
    /// objects of settings (the `[physics]` and `[sensing]` sections of a configuration file).
    #[new]
    #[pyo3(signature = (terrain, world = "grid", obs = "one-hot", seed = 0, physics = None, sensing = None))]
    fn new(
        terrain: &str,
        world: &str,
        obs: &str,
        seed: u64,
        physics: Option<&str>,
        sensing: Option<&str>,
    ) -> PyResult<Self> {
        let (terrain, encoding, physics, sensing) = world_settings(terrain, obs, physics, sensing)?;
        let kind: EnvKind = world.parse().map_err(value_error)?;
        let (w, h) = (terrain.grid.width(), terrain.grid.height());
        let env = make_env(kind, terrain, &physics, encoding, &sensing, seed).map_err(value_error)?;
        let dim = env.obs_dim();
        let mut core = Self {
            env,
            obs: Observation::at(Cell::new(0, 0), Cell::new(0, 0)),
            input: vec![0.0; dim],
            agent_dim: dim - goal_dim(encoding, w, h),
            encoding,
            window: sensing.window,
            done: false,
            replay: Replay::default(),
        };
        core.begin(ResetOptions { seed: Some(seed), ..Default::default() })?;
        Ok(core)
    }

    /// Starts an episode: the goal drawn from the reachable goal set (or `goal`), the stream reseeded by
    /// `seed` when given; returns `(observation, achieved_goal, desired_goal)`.
    #[pyo3(signature = (seed = None, goal = None, start = None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<u64>,
        goal: Option<(u16, u16)>,
        start: Option<(u16, u16)>,
    ) -> PyResult<Arrays<'py>> {
        let cell = |(x, y): (u16, u16)| Cell::new(x, y);
        let options = ResetOptions { seed, goal: goal.map(cell), start: start.map(cell) };
        if options.goal.is_some() && options.goal == Some(self.env.task().terrain.start) && options.start.is_none() {
            return Err(value_error(format!(
                "goal {:?} is the start cell: a goal is a free cell reachable from the start, other than it",
                goal.unwrap_or_default()
            )));
        }
        self.begin(options)?;
        Ok(split(py, self.env.as_ref(), &self.obs, &mut self.input, self.agent_dim))
    }

    /// One move; returns `(observation, achieved_goal, desired_goal, reward, terminated, truncated, info)`.
    fn step<'py>(&mut self, py: Python<'py>, action: i64) -> PyResult<StepTuple<'py>> {
        let action = Self::checked_action(action)?;
        if self.done {
            return Err(value_error("the episode is over: call reset() before stepping again"));
        }
        let step = self.env.step(action);
        self.replay.actions.push(action as u8);
        self.obs = step.obs;
        self.done = step.done();
        let (o, a, d) = split(py, self.env.as_ref(), &self.obs, &mut self.input, self.agent_dim);
        Ok((o, a, d, step.reward, step.terminated, step.truncated, info_dict(py, &step)?))
    }

    /// The episode so far as bytes (the random state before its reset, the reset, the moves since), from
    /// which [`WorldCore::restore`] rebuilds it exactly: what pickling an env saves.
    fn state(&self) -> Vec<u8> {
        self.replay.to_bytes()
    }

    /// Rebuilds the episode [`WorldCore::state`] saved, on a core made with the same arguments.
    fn restore(&mut self, state: &[u8]) -> PyResult<()> {
        let replay = Replay::<u8>::from_bytes(state)?;
        self.env.set_random_state(&replay.before_reset).map_err(value_error)?;
        self.begin(replay.options())?;
        for &a in &replay.actions {
            if self.done {
                return Err(value_error("the saved state steps past the end of its episode"));
            }
            let step = self.env.step(a as usize);
            self.replay.actions.push(a);
            self.obs = step.obs;
            self.done = step.done();
        }
        Ok(())
    }

    /// The whole network input of the current observation (the policy's input).
    fn network_input<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        self.env.encode(&self.obs, &mut self.input);
        PyArray1::from_slice(py, &self.input)
    }

    /// The terrain's name.
    #[getter]
    fn name(&self) -> String {
        self.env.task().terrain.name.clone()
    }

    /// `grid` or `physics`.
    #[getter]
    fn world(&self) -> &'static str {
        self.env.kind().name()
    }

    /// The observation's encoding.
    #[getter]
    fn encoding(&self) -> &'static str {
        self.encoding.name()
    }

    /// The local window's radius (read by the `local` encoding).
    #[getter]
    fn window(&self) -> u16 {
        self.window
    }

    /// Length of `observation`.
    #[getter]
    fn obs_dim(&self) -> usize {
        self.agent_dim
    }

    /// Length of the whole network input.
    #[getter]
    fn input_dim(&self) -> usize {
        self.input.len()
    }

    /// Map width in cells.
    #[getter]
    fn width(&self) -> u16 {
        self.env.task().terrain.grid.width()
    }

    /// Map height in cells.
    #[getter]
    fn height(&self) -> u16 {
        self.env.task().terrain.grid.height()
    }

    /// Cell side, m.
    #[getter]
    fn cell_size(&self) -> f32 {
        self.env.task().terrain.cell_size
    }

    /// Moves per episode.
    #[getter]
    fn step_limit(&self) -> u32 {
        self.env.task().step_limit
    }

    /// The start cell.
    #[getter]
    fn start(&self) -> (u16, u16) {
        let s = self.env.task().terrain.start;
        (s.x, s.y)
    }

    /// The agent's cell.
    #[getter]
    fn agent(&self) -> (u16, u16) {
        (self.obs.agent.x, self.obs.agent.y)
    }

    /// The goal cell.
    #[getter]
    fn goal(&self) -> (u16, u16) {
        (self.obs.goal.x, self.obs.goal.y)
    }

    /// The rover's pose `(x, y, heading)` in m and rad (physics world), else `None`.
    #[getter]
    fn pose(&self) -> Option<(f32, f32, f32)> {
        self.env.pose().map(|p| (p.x, p.y, p.heading))
    }

    /// The reachable goal set.
    fn goals(&self) -> Vec<(u16, u16)> {
        self.env.task().goals.iter().map(|c| (c.x, c.y)).collect()
    }

    /// Moves on a shortest path from the start to `goal` (`None` when unreachable).
    fn shortest_path(&self, goal: (u16, u16)) -> Option<u32> {
        self.env.task().shortest_path(Cell::new(goal.0, goal.1))
    }

    /// The obstacle map as a `(height, width)` array of 0 (free) and 1 (blocked); row `y` is the map's
    /// row `y` (north up means row 0 at the bottom).
    fn grid<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<u8>> {
        let g = &self.env.task().terrain.grid;
        grid_array(g, |c| g.is_blocked(c) as u8).into_pyarray(py)
    }

    /// What the rover has sensed this episode, as the obstacle map's array: 0 free, 1 blocked, 2 unknown.
    fn belief<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<u8>>> {
        let b = self.env.belief()?;
        let g = &self.env.task().terrain.grid;
        Some(
            grid_array(g, |c| match b.get(c) {
                Knowledge::Free => 0,
                Knowledge::Blocked => 1,
                Knowledge::Unknown => 2,
            })
            .into_pyarray(py),
        )
    }
}

/// The observation a policy acts on from the three arrays of a [`WorldCore`]'s observation (the window
/// read back from `observation` under the local encoding).
pub(crate) fn observation_of(
    encoding: ObsEncoding,
    layout: LocalLayout,
    observation: &[f32],
    achieved: &[f32],
    desired: &[f32],
    size: (u16, u16),
) -> PyResult<Observation> {
    let agent = cell_of(achieved, size.0, size.1)?;
    let goal = cell_of(desired, size.0, size.1)?;
    let view = match encoding {
        ObsEncoding::Local => View::from_inputs(layout, observation).ok_or_else(|| {
            value_error(format!(
                "the observation holds {} values; a local observation of window radius {}{}{}{} needs {}",
                observation.len(),
                layout.window,
                if layout.scales > 0 { format!(", {} coarse rings", layout.scales) } else { String::new() },
                if layout.crop > 0 { format!(", a crop of radius {}", layout.crop) } else { String::new() },
                if layout.trace { " and the trace" } else { "" },
                layout.dim()
            ))
        })?,
        _ => View::default(),
    };
    Ok(Observation { agent, goal, view })
}

/// `rule(achieved, desired, flag)` for each row of `achieved` and `desired` (`(n, 2)`) and its flag in
/// `flags` (`(n,)`, named `flag_name` in the error when the shapes disagree).
pub(crate) fn rewards_of<'py>(
    py: Python<'py>,
    achieved: PyReadonlyArray2<'py, f32>,
    desired: PyReadonlyArray2<'py, f32>,
    flags: PyReadonlyArray1<'py, bool>,
    flag_name: &str,
    rule: impl Fn([f32; 2], [f32; 2], bool) -> f32,
) -> PyResult<Bound<'py, PyArray1<f32>>> {
    let (a, d, f) = (achieved.as_array(), desired.as_array(), flags.as_array());
    if a.shape() != d.shape() || a.ncols() != 2 || f.len() != a.nrows() {
        return Err(value_error(format!(
            "achieved {:?}, desired {:?} and {flag_name} {:?} must be (n, 2), (n, 2) and (n,)",
            a.shape(),
            d.shape(),
            f.shape()
        )));
    }
    let out: Vec<f32> = (0..a.nrows()).map(|i| rule([a[[i, 0]], a[[i, 1]]], [d[[i, 0]], d[[i, 1]]], f[i])).collect();
    Ok(out.into_pyarray(py))
}

/// The library's reward for each row of `achieved` and `desired` cells (`(n, 2)`), with `collision`
/// marking the steps that ended on a collision.
#[pyfunction]
pub fn sparse_rewards<'py>(
    py: Python<'py>,
    achieved: PyReadonlyArray2<'py, f32>,
    desired: PyReadonlyArray2<'py, f32>,
    collision: PyReadonlyArray1<'py, bool>,
) -> PyResult<Bound<'py, PyArray1<f32>>> {
    let cell = |xy: [f32; 2]| Cell::new(xy[0].round() as u16, xy[1].round() as u16);
    rewards_of(py, achieved, desired, collision, "collision", |a, d, collided| {
        let info = StepInfo { collision: collided.then_some(Collision::Border), ..StepInfo::default() };
        sparse_reward(cell(a), cell(d), &info)
    })
}

/// The goals `marsnav eval --goals n --seed seed` runs on `terrain` (the first field of a set; field `i`
/// of a set draws with `seed + i`): every reachable goal once when `n` is `None`.
#[pyfunction]
#[pyo3(signature = (terrain, n = None, seed = 0, physics = None))]
pub fn eval_goals(terrain: &str, n: Option<usize>, seed: u64, physics: Option<&str>) -> PyResult<Vec<(u16, u16)>> {
    let physics: PhysicsConfig = settings(physics, "physics")?;
    let terrain = Terrain::resolve(terrain, &physics.raster).map_err(value_error)?;
    let task = marsnav::world::env::Task::new(terrain).map_err(value_error)?;
    // As `marsnav eval` draws them: without repeats, at most every goal once.
    let n = n.map(|n| n.min(task.goals.len()));
    let goals = marsnav::usecase::draw_goals(&task.goals, n, seed).map_err(value_error)?;
    Ok(goals.into_iter().map(|c| (c.x, c.y)).collect())
}
