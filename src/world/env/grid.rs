//! The paper's grid task as an [`Env`]: four moves between 3 m cells, −1 and the end on an obstacle or
//! the border, +1 and the end on the goal, a time limit of length + width.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::contract::{Action, Collision, Env, GoalReward, ResetOptions, Step, StepInfo};
use super::kind::EnvKind;
use super::task::{ObsEncoding, Observation, Task};
use crate::error::Error;
use crate::world::sensing::{Belief, SensingConfig, View, sense_grid};
use crate::world::terrain::Terrain;
use crate::world::{Cell, Move};

/// The grid world of the paper.
#[derive(Clone, Debug)]
pub struct GridEnv {
    task: Task,
    encoding: ObsEncoding,
    sensing: SensingConfig,
    belief: Belief,
    /// Whether the belief is kept under an encoding that does not read it (for planners and recordings).
    keep_belief: bool,
    rng: ChaCha8Rng,
    agent: Cell,
    goal: Cell,
    steps: u32,
}

impl GridEnv {
    /// A grid env on `terrain`, its goal draws seeded by `seed`, observations one-hot encoded.
    pub fn new(terrain: Terrain, seed: u64) -> Result<Self, Error> {
        let task = Task::new(terrain)?;
        let start = task.terrain.start;
        let goal = task.goals[0];
        let encoding = ObsEncoding::default();
        let belief = Belief::new(task.terrain.grid.width(), task.terrain.grid.height());
        let rng = ChaCha8Rng::seed_from_u64(seed);
        let sensing = SensingConfig::default();
        Ok(Self { task, encoding, sensing, belief, keep_belief: true, rng, agent: start, goal, steps: 0 })
    }

    /// The same env with observations encoded as `encoding`.
    pub fn with_encoding(mut self, encoding: ObsEncoding) -> Self {
        self.encoding = encoding;
        self
    }

    /// The same env with the sensor and window `sensing` (checked).
    pub fn with_sensing(mut self, sensing: SensingConfig) -> Result<Self, Error> {
        sensing.validate()?;
        let t = &self.task.terrain;
        sensing.check_map(t.grid.width(), t.grid.height(), &t.name)?;
        self.sensing = sensing;
        Ok(self)
    }

    /// The same env keeping no belief unless its encoding reads it (the local one): a step then costs no
    /// sensing, for the many-env stepping of the Python vector env. [`Env::belief`] is `None` then.
    pub fn without_belief(mut self) -> Self {
        self.keep_belief = false;
        self
    }

    /// Where the episode under way stands — the agent, the goal, the moves made, what was sensed and the
    /// random stream — as bytes, from which [`GridEnv::set_episode_state`] takes it up again exactly (an
    /// env of the same terrain and settings).
    pub fn episode_state(&self) -> Vec<u8> {
        let state = (&self.rng, self.agent, self.goal, self.steps, &self.belief);
        postcard::to_allocvec(&state).expect("an episode serialises")
    }

    /// Takes up the episode [`GridEnv::episode_state`] saved.
    pub fn set_episode_state(&mut self, state: &[u8]) -> Result<(), Error> {
        let bad = |why: String| Error::Config(format!("not a saved grid episode: {why}"));
        let (rng, agent, goal, steps, belief): (ChaCha8Rng, Cell, Cell, u32, Belief) =
            postcard::from_bytes(state).map_err(|e| bad(e.to_string()))?;
        let g = &self.task.terrain.grid;
        let fits = |c: Cell| c.x < g.width() && c.y < g.height();
        if !(fits(agent) && fits(goal)) || belief.len() != g.len() {
            return Err(bad("it was saved on another map".into()));
        }
        (self.rng, self.agent, self.goal, self.steps, self.belief) = (rng, agent, goal, steps, belief);
        Ok(())
    }

    /// Whether the sensor runs.
    fn senses(&self) -> bool {
        self.keep_belief || self.encoding == ObsEncoding::Local
    }

    /// The current observation.
    pub fn observation(&self) -> Observation {
        let view = match self.encoding {
            ObsEncoding::Local => View::capture(&self.belief, self.agent, self.sensing.layout()),
            _ => View::default(),
        };
        Observation { agent: self.agent, goal: self.goal, view }
    }

    /// Senses from the agent's cell.
    fn sense(&mut self) {
        sense_grid(&self.task.terrain.grid, self.agent, &self.sensing, &mut self.belief);
        self.belief.visit(self.agent);
    }
}

/// The shared sparse reward.
impl GoalReward for GridEnv {}

impl Env for GridEnv {
    fn kind(&self) -> EnvKind {
        EnvKind::Grid
    }

    fn task(&self) -> &Task {
        &self.task
    }

    fn obs_dim(&self) -> usize {
        self.task.obs_dim(self.encoding, &self.sensing)
    }

    fn belief(&self) -> Option<&Belief> {
        self.senses().then_some(&self.belief)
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
        }
        self.goal = self.task.choose_goal(options.goal, &mut self.rng)?;
        self.agent = self.task.choose_start(options.start, self.goal)?;
        self.steps = 0;
        if self.senses() {
            self.belief.clear();
            self.sense();
        }
        Ok(self.observation())
    }

    fn random_state(&self) -> Vec<u8> {
        postcard::to_allocvec(&self.rng).expect("a generator serialises")
    }

    fn set_random_state(&mut self, state: &[u8]) -> Result<(), Error> {
        self.rng =
            postcard::from_bytes(state).map_err(|e| Error::Config(format!("bad random state of the grid env: {e}")))?;
        Ok(())
    }

    fn step(&mut self, action: Action) -> Step {
        self.steps += 1;
        let grid = &self.task.terrain.grid;
        let collision = match Move::from_index(action).and_then(|m| grid.neighbour(self.agent, m)) {
            None => Some(Collision::Border),
            Some(next) if grid.is_blocked(next) => Some(Collision::Obstacle(next)),
            Some(next) => {
                self.agent = next;
                None
            }
        };
        if collision.is_none() && self.senses() {
            self.sense();
        }
        let info = StepInfo { collision, steps: self.steps, physics: None };
        let terminated = self.compute_terminated(self.agent, self.goal, &info);
        Step {
            obs: self.observation(),
            reward: self.compute_reward(self.agent, self.goal, &info),
            terminated,
            truncated: !terminated && self.steps >= self.task.step_limit,
            info,
        }
    }
}
