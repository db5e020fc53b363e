//! Many grid worlds stepped in one call, the GIL released: Gymnasium's vector env in Rust.
//!
//! A world whose episode ended resets either on the step after (Gymnasium's default `next-step`
//! autoreset: that step ignores its action and returns the new episode's first observation with reward
//! 0, neither terminated nor truncated) or at once (`same-step`, as Stable-Baselines3's vector envs do:
//! the step returns the new episode's first observation, and the ended one's last as `final_*`). Under a
//! non-local encoding the worlds keep no belief map ([`GridEnv::without_belief`]), which nothing then
//! reads.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::{PyList, PyString};

use crate::value_error;
use crate::world::{goal_dim, world_settings};
use marsnav::usecase::grid_env;
use marsnav::world::Cell;
use marsnav::world::env::{Collision, Env, GridEnv, ObsEncoding, Observation, Outcome, ResetOptions};

/// Most worlds in one vector env.
const MAX_WORLDS: usize = 1 << 16;

/// When a world whose episode ended resets.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Autoreset {
    NextStep,
    SameStep,
}

/// One call's results, before they become arrays.
struct Batch {
    obs: Vec<f32>,
    achieved: Vec<f32>,
    desired: Vec<f32>,
    reward: Vec<f32>,
    terminated: Vec<bool>,
    truncated: Vec<bool>,
    steps: Vec<u32>,
    /// 0 none, 1 an obstacle, 2 the border.
    collision: Vec<u8>,
    /// The obstacle cell a move ran into (−1, −1 without one).
    obstacle: Vec<i32>,
    /// 0 under way, 1 success, 2 collision, 3 timeout.
    outcome: Vec<u8>,
    /// The ended episodes' last observations (same-step autoreset; other rows repeat `obs`).
    final_obs: Vec<f32>,
    final_achieved: Vec<f32>,
    final_desired: Vec<f32>,
}

impl Batch {
    fn with_capacity(n: usize, dim: usize, finals: bool) -> Self {
        let f = if finals { n } else { 0 };
        Self {
            obs: Vec::with_capacity(n * dim),
            achieved: Vec::with_capacity(2 * n),
            desired: Vec::with_capacity(2 * n),
            reward: Vec::with_capacity(n),
            terminated: Vec::with_capacity(n),
            truncated: Vec::with_capacity(n),
            steps: Vec::with_capacity(n),
            collision: Vec::with_capacity(n),
            obstacle: Vec::with_capacity(2 * n),
            outcome: Vec::with_capacity(n),
            final_obs: Vec::with_capacity(f * dim),
            final_achieved: Vec::with_capacity(2 * f),
            final_desired: Vec::with_capacity(2 * f),
        }
    }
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
    autoreset: Autoreset,
}

impl VectorCore {
    /// The goal-free input and the two cells of observation `o` of world `i`, appended to the three
    /// columns.
    fn push_obs(&mut self, i: usize, o: Observation, out: (&mut Vec<f32>, &mut Vec<f32>, &mut Vec<f32>)) {
        self.envs[i].encode(&o, &mut self.input);
        out.0.extend_from_slice(&self.input[..self.agent_dim]);
        out.1.extend_from_slice(&[o.agent.x as f32, o.agent.y as f32]);
        out.2.extend_from_slice(&[o.goal.x as f32, o.goal.y as f32]);
    }

    fn arrays<'py>(&self, py: Python<'py>, obs: Vec<f32>, a: Vec<f32>, d: Vec<f32>) -> PyResult<Observations<'py>> {
        let n = self.envs.len();
        let shaped = |v: Vec<f32>, dim: usize| Array2::from_shape_vec((n, dim), v).map_err(value_error);
        Ok((
            shaped(obs, self.agent_dim)?.into_pyarray(py),
            shaped(a, 2)?.into_pyarray(py),
            shaped(d, 2)?.into_pyarray(py),
        ))
    }

    /// Resets world `i` with `options`.
    fn reset_world(&mut self, i: usize, options: ResetOptions) -> Result<(), marsnav::Error> {
        self.obs[i] = self.envs[i].reset(options)?;
        self.pending_reset[i] = false;
        Ok(())
    }
}

#[pymethods]
impl VectorCore {
    /// `n` grid worlds on `terrain`, observed as `obs`; world `i`'s goal draws seeded by `seed + i`;
    /// `autoreset` is `next-step` or `same-step`.
    #[new]
    #[pyo3(signature = (terrain, n, obs = "one-hot", seed = 0, physics = None, sensing = None, autoreset = "next-step"))]
    fn new(
        terrain: &str,
        n: usize,
        obs: &str,
        seed: u64,
        physics: Option<&str>,
        sensing: Option<&str>,
        autoreset: &str,
    ) -> PyResult<Self> {
        // Each world holds its own copy of the task (its distances among them): a bound keeps the memory
        // of a mistyped count from taking the machine.
        if n == 0 || n > MAX_WORLDS {
            return Err(value_error(format!("num_envs must be 1 to {MAX_WORLDS}, got {n}")));
        }
        let autoreset = match autoreset {
            "next-step" => Autoreset::NextStep,
            "same-step" => Autoreset::SameStep,
            other => return Err(value_error(format!("autoreset '{other}': expected next-step or same-step"))),
        };
        let (terrain, encoding, _, sensing) = world_settings(terrain, obs, physics, sensing)?;
        let (w, h) = (terrain.grid.width(), terrain.grid.height());
        let first = grid_env(terrain, encoding, &sensing, seed).map_err(value_error)?;
        let first = if encoding == ObsEncoding::Local { first } else { first.without_belief() };
        let dim = first.obs_dim();
        let mut core = Self {
            obs: vec![first.observation(); n],
            envs: vec![first; n],
            pending_reset: vec![false; n],
            input: vec![0.0; dim],
            agent_dim: dim - goal_dim(encoding, w, h),
            autoreset,
        };
        for i in 0..n {
            core.reset_world(i, ResetOptions { seed: Some(seed + i as u64), ..Default::default() })
                .map_err(value_error)?;
        }
        Ok(core)
    }

    /// Starts every world's episode (world `i` reseeded by `seed + i` when `seed` is given); returns
    /// `(observation, achieved_goal, desired_goal)`, one row per world.
    #[pyo3(signature = (seed = None))]
    fn reset<'py>(&mut self, py: Python<'py>, seed: Option<u64>) -> PyResult<Observations<'py>> {
        let (mut o, mut a, mut d) = (Vec::new(), Vec::new(), Vec::new());
        for i in 0..self.envs.len() {
            let options = ResetOptions { seed: seed.map(|s| s + i as u64), ..Default::default() };
            self.reset_world(i, options).map_err(value_error)?;
            self.push_obs(i, self.obs[i], (&mut o, &mut a, &mut d));
        }
        self.arrays(py, o, a, d)
    }

    /// One move in every world (`actions`, one per world); returns a list of arrays, one row per world:
    /// `observation`, `achieved_goal`, `desired_goal`, `reward`, `terminated`, `truncated`, then the
    /// info's values as the single env gives them — `steps`, `collision` (`None`, `"obstacle"`,
    /// `"border"`), `obstacle` (the cell, or `None`) with its mask, `is_success`, `outcome` (`None`,
    /// `"success"`, `"collision"`, `"timeout"`) —, and under same-step autoreset the ended episodes' last
    /// `observation`, `achieved_goal` and `desired_goal`.
    fn step<'py>(&mut self, py: Python<'py>, actions: PyReadonlyArray1<'py, i64>) -> PyResult<Bound<'py, PyList>> {
        let n = self.envs.len();
        let actions = actions.as_array();
        if actions.len() != n {
            return Err(value_error(format!("{} actions for {n} worlds", actions.len())));
        }
        if let Some(bad) = actions.iter().find(|a| !(0..4).contains(*a)) {
            return Err(value_error(format!("action {bad} is not a move: 0 up, 1 down, 2 left, 3 right")));
        }
        let actions: Vec<usize> = actions.iter().map(|&a| a as usize).collect();
        let same_step = self.autoreset == Autoreset::SameStep;
        let batch = py.detach(|| -> Result<Batch, marsnav::Error> {
            let mut b = Batch::with_capacity(n, self.agent_dim, same_step);
            for (i, &a) in actions.iter().enumerate() {
                if self.pending_reset[i] {
                    self.reset_world(i, ResetOptions::default())?;
                    b.reward.push(0.0);
                    b.terminated.push(false);
                    b.truncated.push(false);
                    b.steps.push(0);
                    b.collision.push(0);
                    b.obstacle.extend_from_slice(&[-1, -1]);
                    b.outcome.push(0);
                } else {
                    let s = self.envs[i].step(a);
                    self.obs[i] = s.obs;
                    b.reward.push(s.reward);
                    b.terminated.push(s.terminated);
                    b.truncated.push(s.truncated);
                    b.steps.push(s.info.steps);
                    b.collision.push(match s.info.collision {
                        None => 0,
                        Some(Collision::Obstacle(_)) => 1,
                        Some(Collision::Border) => 2,
                    });
                    match s.info.collision {
                        Some(Collision::Obstacle(c)) => b.obstacle.extend_from_slice(&[c.x as i32, c.y as i32]),
                        _ => b.obstacle.extend_from_slice(&[-1, -1]),
                    }
                    b.outcome.push(match s.outcome() {
                        None => 0,
                        Some(Outcome::Success) => 1,
                        Some(Outcome::Collision) => 2,
                        Some(Outcome::Timeout) => 3,
                    });
                    if same_step {
                        let last = s.obs;
                        self.push_obs(i, last, (&mut b.final_obs, &mut b.final_achieved, &mut b.final_desired));
                        if s.done() {
                            self.reset_world(i, ResetOptions::default())?;
                        }
                    } else {
                        self.pending_reset[i] = s.done();
                    }
                }
                if same_step && b.final_achieved.len() < 2 * (i + 1) {
                    let o = self.obs[i];
                    self.push_obs(i, o, (&mut b.final_obs, &mut b.final_achieved, &mut b.final_desired));
                }
                let o = self.obs[i];
                self.push_obs(i, o, (&mut b.obs, &mut b.achieved, &mut b.desired));
            }
            Ok(b)
        });
        let b = batch.map_err(value_error)?;
        // The info's values as the single env gives them, built here: Python's side only names them.
        let none = py.None();
        let names = |table: &[Option<&str>]| -> Vec<Py<PyAny>> {
            let name = |n: &Option<&str>| n.map_or(none.clone_ref(py), |n| PyString::intern(py, n).into_any().unbind());
            table.iter().map(name).collect()
        };
        let (collisions, outcomes) = (
            names(&[None, Some("obstacle"), Some("border")]),
            names(&[None, Some("success"), Some("collision"), Some("timeout")]),
        );
        let named = |codes: &[u8], table: &[Py<PyAny>]| -> Vec<Py<PyAny>> {
            codes.iter().map(|&c| table[c as usize].clone_ref(py)).collect()
        };
        let collision = named(&b.collision, &collisions);
        let outcome = named(&b.outcome, &outcomes);
        let hit: Vec<bool> = b.collision.iter().map(|&c| c == 1).collect();
        let mut obstacle = Vec::with_capacity(n);
        for (&h, cell) in hit.iter().zip(b.obstacle.chunks(2)) {
            obstacle.push(if h {
                (cell[0], cell[1]).into_pyobject(py)?.into_any().unbind()
            } else {
                none.clone_ref(py)
            });
        }
        let success: Vec<bool> = b.outcome.iter().map(|&o| o == 1).collect();
        let (o, a, d) = self.arrays(py, b.obs, b.achieved, b.desired)?;
        let out = PyList::empty(py);
        out.append(o)?;
        out.append(a)?;
        out.append(d)?;
        out.append(b.reward.into_pyarray(py))?;
        out.append(b.terminated.into_pyarray(py))?;
        out.append(b.truncated.into_pyarray(py))?;
        out.append(b.steps.into_pyarray(py))?;
        out.append(PyArray1::from_vec(py, collision))?;
        out.append(PyArray1::from_vec(py, obstacle))?;
        out.append(hit.into_pyarray(py))?;
        out.append(success.into_pyarray(py))?;
        out.append(PyArray1::from_vec(py, outcome))?;
        if same_step {
            let (o, a, d) = self.arrays(py, b.final_obs, b.final_achieved, b.final_desired)?;
            out.append(o)?;
            out.append(a)?;
            out.append(d)?;
        }
        Ok(out)
    }

    /// Every world's episode so far as bytes, from which [`VectorCore::restore`] takes them up again
    /// exactly: what pickling the vector env saves.
    fn state(&self) -> Vec<u8> {
        let parts: Vec<(Vec<u8>, bool)> =
            self.envs.iter().zip(&self.pending_reset).map(|(e, &p)| (e.episode_state(), p)).collect();
        postcard::to_allocvec(&parts).expect("episodes serialise")
    }

    /// Takes up what [`VectorCore::state`] saved, on a core made with the same arguments.
    fn restore(&mut self, state: &[u8]) -> PyResult<()> {
        let parts: Vec<(Vec<u8>, bool)> =
            postcard::from_bytes(state).map_err(|e| value_error(format!("not a vector env's saved state: {e}")))?;
        if parts.len() != self.envs.len() {
            return Err(value_error(format!("a saved state of {} worlds for {}", parts.len(), self.envs.len())));
        }
        for (i, (bytes, pending)) in parts.into_iter().enumerate() {
            self.envs[i].set_episode_state(&bytes).map_err(value_error)?;
            self.obs[i] = self.envs[i].observation();
            self.pending_reset[i] = pending;
        }
        Ok(())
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

    /// The obstacle map, as [`crate::world::WorldCore::grid`] gives it.
    fn grid<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<u8>> {
        let g = &self.envs[0].task().terrain.grid;
        crate::world::grid_array(g, |c| g.is_blocked(c) as u8).into_pyarray(py)
    }
}
