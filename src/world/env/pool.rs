//! A pool of fields as one [`Env`]: training draws a new field for every batch of episodes, so that a
//! policy meets many fields rather than one. The fields may differ in size and start; they must agree on
//! what the learner sees and does (observation length, actions), which a local observation always does
//! and a map-bound one only on fields of one size.
//!
//! Each field is its own world (grid or physics); the pool forwards every call to the current one. A
//! reset without a fixed goal counts an episode and, every `episodes_per_field` of them, moves to a field
//! drawn at random from the pool's seeded stream; a reset with a fixed goal (an evaluation) stays on the
//! current field. What the learner sees does not say which field it is on: with the position-only
//! observation it learns one policy for the pool's average field (see docs/generated-fields.md).

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::contract::{Action, Env, GoalReward, ResetOptions, Step, StepInfo};
use super::kind::EnvKind;
use super::task::{Observation, Task};
use crate::error::Error;
use crate::world::Cell;
use crate::world::sensing::{Belief, SensingConfig};

/// Several fields behind one env.
pub struct PoolEnv {
    envs: Vec<Box<dyn Env>>,
    current: usize,
    episodes_per_field: u64,
    episodes: u64,
    rng: ChaCha8Rng,
}

#[derive(Serialize, Deserialize)]
struct PoolState {
    rng: ChaCha8Rng,
    current: usize,
    episodes: u64,
    envs: Vec<Vec<u8>>,
}

impl PoolEnv {
    /// A pool of `envs` (at least one, all with one observation length and action count), a new field
    /// every `episodes_per_field` training episodes, drawn by `seed`.
    pub fn new(envs: Vec<Box<dyn Env>>, episodes_per_field: u64, seed: u64) -> Result<Self, Error> {
        let first = envs.first().ok_or_else(|| Error::Config("a pool needs at least one field".into()))?;
        let (t, dim, actions) = (&first.task().terrain, first.obs_dim(), first.n_actions());
        for e in &envs[1..] {
            if (e.obs_dim(), e.n_actions()) != (dim, actions) {
                let u = &e.task().terrain;
                return Err(Error::Terrain {
                    name: u.name.clone(),
                    reason: format!(
                        "its observation has {} values and {} actions, {} has {dim} and {actions}: a map-bound \
                         observation needs fields of one size (use --obs local for a pool of several sizes)",
                        e.obs_dim(),
                        e.n_actions(),
                        t.name
                    ),
                });
            }
        }
        if episodes_per_field == 0 {
            return Err(Error::Config("pool.episodes_per_field must be at least 1".into()));
        }
        Ok(Self { envs, current: 0, episodes_per_field, episodes: 0, rng: draw_stream(seed) })
    }

    /// Fields in the pool.
    pub fn len(&self) -> usize {
        self.envs.len()
    }

    /// Whether the pool is empty (never: [`PoolEnv::new`] refuses that).
    pub fn is_empty(&self) -> bool {
        self.envs.is_empty()
    }

    /// The training episodes each of a pool's `fields` held over its first `episodes` (resets without
    /// a fixed goal), the draw of a pool made with `episodes_per_field` and `seed` replayed: which fields
    /// a run met, and for how long. A resumed run restores the draw's state, so the replay holds for it.
    pub fn episodes_per_field_met(fields: usize, episodes_per_field: u64, seed: u64, episodes: u64) -> Vec<u64> {
        let mut met = vec![0; fields];
        if fields == 0 || episodes_per_field == 0 {
            return met;
        }
        let (mut rng, mut current) = (draw_stream(seed), 0);
        for episode in 0..episodes {
            current = next_field(&mut rng, current, fields, episodes_per_field, episode);
            met[current] += 1;
        }
        met
    }
}

/// The pool's seeded stream of field draws.
fn draw_stream(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed ^ 0x9001)
}

/// The field of training episode `episode` (counted from 0), `current` the field of the one before: the
/// first field until `episodes_per_field` episodes have run, then a new draw every that many.
fn next_field(rng: &mut ChaCha8Rng, current: usize, fields: usize, episodes_per_field: u64, episode: u64) -> usize {
    if episode > 0 && episode.is_multiple_of(episodes_per_field) { rng.random_range(0..fields) } else { current }
}

impl GoalReward for PoolEnv {
    fn compute_reward(&self, achieved: Cell, desired: Cell, info: &StepInfo) -> f32 {
        self.envs[self.current].compute_reward(achieved, desired, info)
    }

    fn compute_terminated(&self, achieved: Cell, desired: Cell, info: &StepInfo) -> bool {
        self.envs[self.current].compute_terminated(achieved, desired, info)
    }
}

impl Env for PoolEnv {
    fn kind(&self) -> EnvKind {
        self.envs[self.current].kind()
    }

    fn task(&self) -> &Task {
        self.envs[self.current].task()
    }

    fn n_actions(&self) -> usize {
        self.envs[self.current].n_actions()
    }

    fn obs_dim(&self) -> usize {
        self.envs[self.current].obs_dim()
    }

    fn encode(&self, obs: &Observation, out: &mut [f32]) {
        self.envs[self.current].encode(obs, out);
    }

    fn belief(&self) -> Option<&Belief> {
        self.envs[self.current].belief()
    }

    fn sensing(&self) -> Option<&SensingConfig> {
        self.envs[self.current].sensing()
    }

    fn pose(&self) -> Option<crate::world::physics::Pose2d> {
        self.envs[self.current].pose()
    }

    fn fields(&self) -> usize {
        self.envs.len()
    }

    fn field(&self) -> usize {
        self.current
    }

    fn field_task(&self, i: usize) -> &Task {
        self.envs[i].task()
    }

    fn select_field(&mut self, i: usize) {
        assert!(i < self.envs.len(), "field {i} of a pool of {}", self.envs.len());
        self.current = i;
    }

    fn reset(&mut self, options: ResetOptions) -> Result<Observation, Error> {
        if options.goal.is_none() {
            let (fields, every) = (self.envs.len(), self.episodes_per_field);
            self.current = next_field(&mut self.rng, self.current, fields, every, self.episodes);
            self.episodes += 1;
        }
        self.envs[self.current].reset(options)
    }

    fn step(&mut self, action: Action) -> Step {
        self.envs[self.current].step(action)
    }

    fn random_state(&self) -> Vec<u8> {
        let state = PoolState {
            rng: self.rng.clone(),
            current: self.current,
            episodes: self.episodes,
            envs: self.envs.iter().map(|e| e.random_state()).collect(),
        };
        postcard::to_allocvec(&state).expect("a pool's state serialises")
    }

    fn set_random_state(&mut self, state: &[u8]) -> Result<(), Error> {
        let s: PoolState =
            postcard::from_bytes(state).map_err(|e| Error::Config(format!("bad random state of the pool: {e}")))?;
        if s.envs.len() != self.envs.len() || s.current >= self.envs.len() {
            return Err(Error::Config("the saved pool holds another number of fields".into()));
        }
        for (e, st) in self.envs.iter_mut().zip(&s.envs) {
            e.set_random_state(st)?;
        }
        (self.rng, self.current, self.episodes) = (s.rng, s.current, s.episodes);
        Ok(())
    }
}
