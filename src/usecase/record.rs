//! Recording a saved policy's greedy episodes for the Rerun viewer: what `marsnav record` does.

use std::path::Path;

use re_sdk::RecordingStream;

use super::eval::{EvalSpec, load_for};
use super::run::make_env;
use crate::agent::planner::Planner;
use crate::error::Error;
use crate::output::recording::{EpisodeLogger, log_terrain};
use crate::train::{EvalReport, evaluate_with};
use crate::world::Cell;
use crate::world::env::ObsEncoding;
use crate::world::env::Task;
use crate::world::env::draw_goals;
use crate::world::sensing::SensingConfig;

/// Which goals [`record_policy`] runs.
#[derive(Clone, Debug)]
pub struct RecordSpec {
    /// Where and in which world ([`EvalSpec`]).
    pub eval: EvalSpec,
    /// Episodes: goals drawn from the goal set as the transfer check draws them (`None`: every goal).
    pub episodes: Option<usize>,
    /// Seed of that draw.
    pub seed: u64,
    /// Goals named one by one, recorded in this order instead of a draw (empty: `episodes` draws
    /// them): the goal of an episode an evaluation reported, to watch what happened on it. Each must
    /// be in the field's goal set.
    pub goals: Vec<Cell>,
}

impl RecordSpec {
    /// The goals to record on `task`: the named ones, each checked ([`Task::check_goal`]), or the
    /// draw of `episodes`.
    pub fn goals_on(&self, task: &Task) -> Result<Vec<Cell>, Error> {
        if self.goals.is_empty() {
            return draw_goals(&task.goals, self.episodes, self.seed);
        }
        if self.episodes.is_some() {
            return Err(Error::Config("name goals or a number of episodes to draw, not both".into()));
        }
        self.goals.iter().map(|&g| task.check_goal(g)).collect()
    }
}

/// Records greedy episodes of the saved policy `policy` into `rec` (`marsnav record`); returns their
/// evaluation.
pub fn record_policy(policy: &Path, spec: &RecordSpec, rec: &RecordingStream) -> Result<EvalReport, Error> {
    let (ckpt, mut env) = load_for(policy, &spec.eval)?;
    // Named goals are checked before anything reaches the recording (or a viewer).
    let goals = spec.goals_on(env.task())?;
    let terrain = env.task().terrain.clone();
    let physics = &spec.eval.physics;
    log_terrain(rec, &terrain, physics.raster.hazard_height)?;
    let prefix = env.kind().name();
    let mut logger = EpisodeLogger::new(rec.clone(), prefix, terrain.cell_size, physics.rover)
        .numbered()
        .with_values(Task::new(terrain.clone())?, ckpt.meta.obs);
    logger.set_value_net(&ckpt.net);
    let mut greedy = ckpt.policy(terrain.grid.len());
    evaluate_with(&mut *env, greedy.as_mut(), Some(&goals), Some(&mut logger))
}

/// Records greedy episodes of `planner` (sensing as `sensing` says) on `spec.eval`'s terrain into `rec`:
/// beside the truth, the belief map as it grows, the sensor's range and the plan after every move.
pub fn record_planner(
    planner: Planner,
    sensing: &SensingConfig,
    spec: &RecordSpec,
    rec: &RecordingStream,
) -> Result<EvalReport, Error> {
    let terrain = spec.eval.terrain.clone().ok_or_else(|| Error::Config("a planner needs --terrain".into()))?;
    let physics = &spec.eval.physics;
    let mut env = make_env(spec.eval.env, terrain.clone(), physics, ObsEncoding::default(), sensing, 0)?;
    let goals = spec.goals_on(env.task())?;
    log_terrain(rec, &terrain, physics.raster.hazard_height)?;
    let prefix = env.kind().name();
    let mut logger = EpisodeLogger::new(rec.clone(), prefix, terrain.cell_size, physics.rover).numbered();
    evaluate_with(&mut *env, planner.policy().as_mut(), Some(&goals), Some(&mut logger))
}
