//! A saved policy from Python: greedy actions on the observations of a world core, and its weights.

use std::collections::HashMap;
use std::path::PathBuf;

use numpy::ndarray::{Array1, Array2};
use numpy::{IntoPyArray, PyArray1, PyArrayDyn, PyReadonlyArray1};
use pyo3::prelude::*;

use crate::value_error;
use crate::world::{WorldCore, observation_of};
use marsnav::agent::symmetric::{ActionFrame, SymmetricValues};
use marsnav::agent::{Checkpoint, Policy, PolicyMeta};
use marsnav::train::EnvKind;
use marsnav::usecase::{make_env, policy_terrain};
use marsnav::world::env::{Env, ObsEncoding};
use marsnav::world::sensing::GoalDistance;

/// A policy folder (or a run folder holding `policy/`), loaded.
#[pyclass(module = "marsnav._native", unsendable)]
pub struct PolicyCore {
    ckpt: Checkpoint,
    policy: Box<dyn Policy>,
    /// The grid world on the policy's own terrain: what it encodes observations with (and, for a
    /// hierarchy, judges subgoals on) when no world is given.
    home: Box<dyn Env>,
    dir: PathBuf,
}

#[pymethods]
impl PolicyCore {
    /// Loads the policy in `dir`.
    #[new]
    fn new(dir: PathBuf) -> PyResult<Self> {
        let ckpt = Checkpoint::load(&dir).map_err(value_error)?;
        let terrain = policy_terrain(&dir).map_err(value_error)?;
        let m = &ckpt.meta;
        let home =
            make_env(EnvKind::Grid, terrain, &Default::default(), m.obs, &m.sensing(), m.seed).map_err(value_error)?;
        ckpt.check_fits(home.task(), home.obs_dim(), home.n_actions(), &dir).map_err(value_error)?;
        let policy = ckpt.policy(home.task().terrain.grid.len());
        Ok(Self { ckpt, policy, home, dir })
    }

    /// Forgets the episode so far (a hierarchy's subgoals under way): call it at every episode start.
    fn reset(&mut self) {
        self.policy.reset();
    }

    /// The greedy action for the observation `(observation, achieved_goal, desired_goal)`, in `world`
    /// (a core of the world it acts in; by default the grid world on the policy's own terrain).
    #[pyo3(signature = (observation, achieved_goal, desired_goal, world = None))]
    fn act(
        &mut self,
        observation: PyReadonlyArray1<'_, f32>,
        achieved_goal: PyReadonlyArray1<'_, f32>,
        desired_goal: PyReadonlyArray1<'_, f32>,
        world: Option<PyRef<'_, WorldCore>>,
    ) -> PyResult<usize> {
        let m = &self.ckpt.meta;
        let env: &dyn Env = match &world {
            Some(w) => {
                if w.encoding != m.obs {
                    return Err(value_error(format!(
                        "the policy observes {}; this env encodes {}: make the env with obs=\"{}\"",
                        m.obs, w.encoding, m.obs
                    )));
                }
                let env = w.env.as_ref();
                self.ckpt.check_fits(env.task(), env.obs_dim(), env.n_actions(), &self.dir).map_err(value_error)?;
                check_encodes_alike(m, env)?;
                env
            }
            None => self.home.as_ref(),
        };
        let g = &env.task().terrain.grid;
        let obs = observation_of(
            m.obs,
            m.sensing().layout(),
            observation.as_slice().map_err(value_error)?,
            achieved_goal.as_slice().map_err(value_error)?,
            desired_goal.as_slice().map_err(value_error)?,
            (g.width(), g.height()),
        )?;
        Ok(self.policy.act(env, &obs))
    }

    /// The values the low level acts on for a whole network input (flat policies act by their argmax):
    /// the network's Q-values, averaged over the grid's eight symmetries for a policy that acts so.
    fn q_values<'py>(&self, py: Python<'py>, input: PyReadonlyArray1<'py, f32>) -> PyResult<Bound<'py, PyArray1<f32>>> {
        let x = input.as_slice().map_err(value_error)?;
        let net = &self.ckpt.net;
        if x.len() != net.n_inputs() {
            return Err(value_error(format!("the network takes {} inputs, not {}", net.n_inputs(), x.len())));
        }
        let mut buf = net.single_buffer();
        let q = match self.ckpt.meta.acting().symmetric {
            Some(window) => SymmetricValues::new(window, ActionFrame::Moves).q_values(net, &mut buf, x).to_vec(),
            None => net.forward_one(x, &mut buf).to_vec(),
        };
        Ok(Array1::from_vec(q).into_pyarray(py))
    }

    /// Level `level`'s weights (0: the moves), named as in its safetensors file: `2i.weight` as
    /// `(outputs, inputs)` and `2i.bias` for layer `i`, PyTorch's `Linear` layout.
    #[pyo3(signature = (level = 0))]
    fn weights<'py>(&self, py: Python<'py>, level: usize) -> PyResult<HashMap<String, Bound<'py, PyArrayDyn<f32>>>> {
        let net = if level == 0 { Some(&self.ckpt.net) } else { self.ckpt.high.get(level - 1) };
        let net =
            net.ok_or_else(|| value_error(format!("no level {level}: the policy has {}", 1 + self.ckpt.high.len())))?;
        let mut out = HashMap::new();
        for i in 0..net.n_layers() {
            let (w, b) = net.layer(i);
            let (n_in, n_out) = (net.sizes()[i], net.sizes()[i + 1]);
            // Stored [in × out]; PyTorch's layout is [out × in].
            let wt = Array2::from_shape_fn((n_out, n_in), |(o, j)| w[j * n_out + o]);
            out.insert(format!("{}.weight", 2 * i), wt.into_dyn().into_pyarray(py));
            out.insert(format!("{}.bias", 2 * i), Array1::from_vec(b.to_vec()).into_dyn().into_pyarray(py));
        }
        Ok(out)
    }

    /// Levels of the policy (1: flat).
    #[getter]
    fn levels(&self) -> usize {
        1 + self.ckpt.high.len()
    }

    /// `policy.json` as a JSON string.
    #[getter]
    fn meta(&self) -> PyResult<String> {
        serde_json::to_string(&self.ckpt.meta).map_err(value_error)
    }

    /// The observation the policy was trained on.
    #[getter]
    fn encoding(&self) -> &'static str {
        self.ckpt.meta.obs.name()
    }

    /// The policy folder its files were read from.
    #[getter]
    fn folder(&self) -> PathBuf {
        marsnav::agent::checkpoint_dir(&self.dir)
    }

    /// Its terrain's name.
    #[getter]
    fn terrain(&self) -> String {
        self.ckpt.meta.terrain.clone()
    }
}

/// A local policy's inputs are what the env encodes: the env must encode the goal's distance (and the
/// window) as the policy was trained to read them, or the policy acts on inputs it never saw.
fn check_encodes_alike(m: &PolicyMeta, env: &dyn Env) -> PyResult<()> {
    let (Some(env_sensing), ObsEncoding::Local) = (env.sensing(), m.obs) else { return Ok(()) };
    let clipped_when_auto = |d| if d == GoalDistance::Auto { GoalDistance::Clipped } else { d };
    let (want, got) = (m.sensing(), *env_sensing);
    let (wd, gd) = (clipped_when_auto(want.goal_distance), clipped_when_auto(got.goal_distance));
    let name = |d: GoalDistance| format!("{d:?}").to_lowercase();
    if (want.window, wd) != (got.window, gd) {
        return Err(value_error(format!(
            "the env encodes a window of radius {} and the goal distance as {}; the policy was trained on \
             radius {} and {}: make the env with sensing=policy.meta[\"sensing\"]",
            got.window,
            name(gd),
            want.window,
            name(wd)
        )));
    }
    Ok(())
}
