//! A configuration checked once and resolved into what a run uses: the one gate between settings as a
//! user wrote them and a run.
//!
//! [`TrainConfig::resolve`] checks every range once and fills in what the settings leave to the run —
//! the local observation's goal distance (`auto`: clipped for a hierarchy of window subgoals, capped for
//! a flat learner and for far subgoals)
//! and how its policies act (the `[local]` switches on the sensed window) —, so that nothing downstream
//! validates or derives them again. The resolved values are what `config.toml` and `policy.json` record.

use std::ops::Deref;

use super::config::TrainConfig;
use crate::agent::Acting;
use crate::error::Error;

/// A [`TrainConfig`] checked and resolved ([`TrainConfig::resolve`]); it reads as the configuration.
#[derive(Clone, Debug, PartialEq)]
pub struct RunConfig {
    cfg: TrainConfig,
    acting: Acting,
}

impl TrainConfig {
    /// Checks every setting (the error names it) and resolves what the run leaves open.
    pub fn resolve(&self) -> Result<RunConfig, Error> {
        self.validate()?;
        let mut cfg = self.clone();
        let far_subgoals = cfg.hier.action_space == crate::agent::hierarchy::ActionSpace::Rings;
        cfg.sensing = cfg.sensing.resolved(cfg.algo.is_hierarchical() && !far_subgoals);
        let acting = cfg.local.acting(cfg.obs, cfg.sensing.layout());
        Ok(RunConfig { cfg, acting })
    }
}

impl RunConfig {
    /// The configuration, resolved.
    pub fn config(&self) -> &TrainConfig {
        &self.cfg
    }

    /// How the run's policies act.
    pub fn acting(&self) -> Acting {
        self.acting
    }

    /// The same run for `episodes` episodes (at least one), as a resumed run extends it.
    pub fn with_episodes(&self, episodes: u64) -> Result<Self, Error> {
        TrainConfig { episodes, ..self.cfg.clone() }.resolve()
    }

    /// The same run with seed `seed`.
    pub fn with_seed(&self, seed: u64) -> Self {
        Self { cfg: TrainConfig { seed, ..self.cfg.clone() }, acting: self.acting }
    }
}

impl Deref for RunConfig {
    type Target = TrainConfig;
    fn deref(&self) -> &TrainConfig {
        &self.cfg
    }
}

#[cfg(test)]
mod tests {
    use crate::agent::{Acting, Algo};
    use crate::train::TrainConfig;
    use crate::world::env::ObsEncoding;
    use crate::world::sensing::GoalDistance;

    #[test]
    fn a_run_resolves_its_goal_distance_and_acting_once() {
        let local = TrainConfig::defaults_for(ObsEncoding::Local);
        let hier = local.resolve().unwrap();
        assert_eq!(hier.sensing.goal_distance, GoalDistance::Clipped);
        assert_eq!(
            hier.acting(),
            Acting { symmetric: Some(crate::world::sensing::LocalLayout::window(4)), mask_repeats: true }
        );
        let flat = TrainConfig { algo: Algo::DqnHer, ..local.clone() }.resolve().unwrap();
        assert_eq!(flat.sensing.goal_distance, GoalDistance::Capped);
        // Far subgoals: the high level must tell far goals apart.
        let mut far = local.clone();
        far.set("hier.action_space=rings").unwrap_err();
        far.set("sensing.scales=2").unwrap();
        far.set("hier.action_space=rings").unwrap();
        assert_eq!(far.resolve().unwrap().sensing.goal_distance, GoalDistance::Capped);
        assert_eq!(TrainConfig::default().resolve().unwrap().acting(), Acting::PLAIN);
        // Resolving what was resolved changes nothing: a run's config.toml reads back as the run.
        assert_eq!(hier.config().resolve().unwrap(), hier);
        let bad = TrainConfig { episodes: 0, ..local };
        assert!(bad.resolve().unwrap_err().to_string().contains("episodes"));
    }
}
