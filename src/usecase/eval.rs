//! Evaluating a saved policy: the policy folder, the world it runs in, and what `marsnav eval` reports.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::run::{make_env, read_terrain};
use crate::agent::checkpoint_dir;
use crate::agent::{Checkpoint, PolicyMeta};
use crate::error::Error;
use crate::train::EnvKind;
use crate::train::{EvalReport, EvalStats, evaluate};
use crate::world::env::Env;
use crate::world::physics::PhysicsConfig;
use crate::world::terrain::Terrain;

/// What `marsnav eval` reports.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EvalSummary {
    /// The policy folder.
    pub policy: PathBuf,
    /// The algorithm that trained it.
    pub algo: String,
    /// The terrain evaluated on.
    pub terrain: String,
    /// The world evaluated in.
    pub env: String,
    /// The figures.
    pub eval: EvalStats,
}

/// The terrain a policy was trained on (the copy in its folder).
pub fn policy_terrain(policy: &Path) -> Result<Terrain, Error> {
    terrain_of(policy, PolicyMeta::load(policy)?.terrain)
}

/// The terrain copy in a policy folder, under its name at training time.
fn terrain_of(policy: &Path, name: String) -> Result<Terrain, Error> {
    read_terrain(&checkpoint_dir(policy), name)
}

/// Where and how [`eval_policy`] evaluates.
#[derive(Clone, Debug, Default)]
pub struct EvalSpec {
    /// The terrain (by default the one the policy was trained on).
    pub terrain: Option<Terrain>,
    /// The world.
    pub env: EnvKind,
    /// The physics world's settings (with `env` physics).
    pub physics: PhysicsConfig,
}

/// A saved policy and the world it is to run in, checked to fit each other.
pub(crate) fn load_for(policy: &Path, spec: &EvalSpec) -> Result<(Checkpoint, Box<dyn Env>), Error> {
    let ckpt = Checkpoint::load(policy)?;
    let terrain = match &spec.terrain {
        Some(t) => t.clone(),
        None => terrain_of(policy, ckpt.meta.terrain.clone())?,
    };
    let env = make_env(spec.env, terrain, &spec.physics, ckpt.meta.obs, ckpt.meta.seed)?;
    ckpt.check_fits(env.task(), env.obs_dim(), env.n_actions(), policy)?;
    Ok((ckpt, env))
}

/// Evaluates the policy in folder `policy` greedily on every reachable goal, in the world and on the
/// terrain `spec` says.
pub fn eval_policy(policy: &Path, spec: &EvalSpec) -> Result<(EvalSummary, EvalReport), Error> {
    let (ckpt, mut env) = load_for(policy, spec)?;
    let mut greedy = ckpt.policy(env.task().terrain.grid.len());
    let report = evaluate(&mut *env, greedy.as_mut(), None)?;
    let summary = EvalSummary {
        policy: checkpoint_dir(policy),
        algo: ckpt.meta.algo,
        terrain: env.task().terrain.name.clone(),
        env: env.kind().to_string(),
        eval: report.stats,
    };
    Ok((summary, report))
}
