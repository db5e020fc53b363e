//! Many grid worlds stepped in one call, the GIL released: Gymnasium's vector env in Rust.
//!
//! Episodes reset themselves on the step after the one that ended them (Gymnasium's default
//! `next-step` autoreset): that step ignores its action and returns the new episode's first observation
//! with reward 0, neither terminated nor truncated. Under a non-local encoding the worlds keep no belief
//! map ([`GridEnv::without_belief`]), which nothing then reads.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1};
use pyo3::prelude::*;

use crate::value_error;
use crate::world::{goal_dim, world_settings};
use marsnav::world::Cell;
use marsnav::world::env::{Env, GridEnv, ObsEncoding, Observation, ResetOptions};

/// Most worlds in one vector env.
const MAX_WORLDS: usize = 1 << 16;

/// One call's results, before they become arrays.
#[derive(Default)]
struct Batch {
    obs: Vec<f32>,
    achieved: Vec<f32>,
    desired: Vec<f32>,
    reward: Vec<f32>,
    terminated: Vec<bool>,
    truncated: Vec<bool>,
    collision: Vec<bool>,
}

type Observations<'py> = (Bound<'py, PyArray2<f32>>, Bound<'py, PyArray2<f32>>, Bound<'py, PyArray2<f32>>);

/// `n` grid worlds on one terrain.
#[pyclass(module = "marsnav._native")]
pub struct VectorCore {
    envs: Vec<GridEnv>,
    obs: Vec<Observation>,
    pending_reset: Vec<bool>,
    input: Vec<f32>,
    agent_dim: usize,
}

impl VectorCore {
    fn push_obs(&mut self, i: usize, b: &mut Batch) {
        let o = &self.obs[i];
        self.envs[i].encode(o, &mut self.input);
        b.obs.extend_from_slice(&self.input[..self.agent_dim]);
        b.achieved.extend_from_slice(&[o.agent.x as f32, o.agent.y as f32]);
        b.desired.extend_from_slice(&[o.goal.x as f32, o.goal.y as f32]);
    }

    fn arrays<'py>(&self, py: Python<'py>, b: Batch) -> PyResult<Observations<'py>> {
        let n = self.envs.len();
        let shaped = |v: Vec<f32>, d: usize| Array2::from_shape_vec((n, d), v).map_err(value_error);
        Ok((
            shaped(b.obs, self.agent_dim)?.into_pyarray(py),
            shaped(b.achieved, 2)?.into_pyarray(py),
            shaped(b.desired, 2)?.into_pyarray(py),
        ))
    }
}

#[pymethods]
impl VectorCore {
    /// `n` grid worlds on `terrain`, observed as `obs`; world `i`'s goal draws seeded by `seed + i`.
    #[new]
    #[pyo3(signature = (terrain, n, obs = "one-hot", seed = 0, physics = None, sensing = None))]
    fn new(
        terrain: &str,
        n: usize,
        obs: &str,
        seed: u64,
        physics: Option<&str>,
        sensing: Option<&str>,
    ) -> PyResult<Self> {
        // Each world holds its own copy of the task (its distances among them): a bound keeps the memory
        // of a mistyped count from taking the machine.
        if n == 0 || n > MAX_WORLDS {
            return Err(value_error(format!("a vector env holds 1 to {MAX_WORLDS} worlds, not {n}")));
        }
        let (terrain, encoding, _, sensing) = world_settings(terrain, obs, physics, sensing)?;
        let (w, h) = (terrain.grid.width(), terrain.grid.height());
        let first = GridEnv::new(terrain, seed)
            .map_err(value_error)?
            .with_encoding(encoding)
            .with_sensing(sensing)
            .map_err(value_error)?;
        let first = if encoding == ObsEncoding::Local { first } else { first.without_belief() };
        let dim = first.obs_dim();
        let mut envs = vec![first; n];
        let mut obs = Vec::with_capacity(n);
        for (i, e) in envs.iter_mut().enumerate() {
            obs.push(e.reset(ResetOptions { seed: Some(seed + i as u64), ..Default::default() }).map_err(value_error)?);
        }
        Ok(Self {
            envs,
            obs,
            pending_reset: vec![false; n],
            input: vec![0.0; dim],
            agent_dim: dim - goal_dim(encoding, w, h),
        })
    }

    /// Starts every world's episode (world `i` reseeded by `seed + i` when `seed` is given); returns
    /// `(observation, achieved_goal, desired_goal)`, one row per world.
    #[pyo3(signature = (seed = None))]
    fn reset<'py>(&mut self, py: Python<'py>, seed: Option<u64>) -> PyResult<Observations<'py>> {
        let mut b = Batch::default();
        for i in 0..self.envs.len() {
            let options = ResetOptions { seed: seed.map(|s| s + i as u64), ..Default::default() };
            self.obs[i] = self.envs[i].reset(options).map_err(value_error)?;
            self.pending_reset[i] = false;
            self.push_obs(i, &mut b);
        }
        self.arrays(py, b)
    }

    /// One move in every world (`actions`, one per world); returns `(observation, achieved_goal,
    /// desired_goal, reward, terminated, truncated, collision)`, one row per world.
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArray1<'py, i64>,
    ) -> PyResult<(
        Bound<'py, PyArray2<f32>>,
        Bound<'py, PyArray2<f32>>,
        Bound<'py, PyArray2<f32>>,
        Bound<'py, PyArray1<f32>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray1<bool>>,
    )> {
        let n = self.envs.len();
        let actions = actions.as_array();
        if actions.len() != n {
            return Err(value_error(format!("{} actions for {n} worlds", actions.len())));
        }
        if let Some(bad) = actions.iter().find(|a| !(0..4).contains(*a)) {
            return Err(value_error(format!("action {bad} is not a move: 0 up, 1 down, 2 left, 3 right")));
        }
        let actions: Vec<usize> = actions.iter().map(|&a| a as usize).collect();
        let batch = py.detach(|| -> Result<Batch, marsnav::Error> {
            let mut b = Batch {
                obs: Vec::with_capacity(n * self.agent_dim),
                achieved: Vec::with_capacity(2 * n),
                desired: Vec::with_capacity(2 * n),
                reward: Vec::with_capacity(n),
                terminated: Vec::with_capacity(n),
                truncated: Vec::with_capacity(n),
                collision: Vec::with_capacity(n),
            };
            for (i, &a) in actions.iter().enumerate() {
                if self.pending_reset[i] {
                    self.obs[i] = self.envs[i].reset(ResetOptions::default())?;
                    self.pending_reset[i] = false;
                    b.reward.push(0.0);
                    b.terminated.push(false);
                    b.truncated.push(false);
                    b.collision.push(false);
                } else {
                    let s = self.envs[i].step(a);
                    self.obs[i] = s.obs;
                    self.pending_reset[i] = s.done();
                    b.reward.push(s.reward);
                    b.terminated.push(s.terminated);
                    b.truncated.push(s.truncated);
                    b.collision.push(s.info.collision.is_some());
                }
                self.push_obs(i, &mut b);
            }
            Ok(b)
        });
        let mut b = batch.map_err(value_error)?;
        let (reward, terminated, truncated, collision) = (
            std::mem::take(&mut b.reward),
            std::mem::take(&mut b.terminated),
            std::mem::take(&mut b.truncated),
            std::mem::take(&mut b.collision),
        );
        let (o, a, d) = self.arrays(py, b)?;
        Ok((
            o,
            a,
            d,
            reward.into_pyarray(py),
            terminated.into_pyarray(py),
            truncated.into_pyarray(py),
            collision.into_pyarray(py),
        ))
    }

    /// Number of worlds.
    #[getter]
    fn num_envs(&self) -> usize {
        self.envs.len()
    }

    /// Length of a world's `observation`.
    #[getter]
    fn obs_dim(&self) -> usize {
        self.agent_dim
    }

    /// Map `(width, height)` in cells.
    #[getter]
    fn size(&self) -> (u16, u16) {
        let g = &self.envs[0].task().terrain.grid;
        (g.width(), g.height())
    }

    /// World `i`'s agent and goal cells.
    fn cells(&self, i: usize) -> PyResult<((u16, u16), (u16, u16))> {
        let o = self.obs.get(i).ok_or_else(|| value_error(format!("no world {i} of {}", self.envs.len())))?;
        let c = |c: Cell| (c.x, c.y);
        Ok((c(o.agent), c(o.goal)))
    }
}
