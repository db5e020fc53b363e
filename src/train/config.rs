//! The training configuration: every hyper-parameter in one struct, defaults beside them, read from TOML
//! and overridden from the command line with `key=value` pairs (`dqn.gamma=0.9`, `her.strategy="final"`).

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::practice::PracticeConfig;
use crate::agent::hierarchy::HierConfig;
use crate::agent::replay::HerConfig;
use crate::agent::{Algo, DqnConfig, LocalConfig, ShapeConfig};
use crate::error::{Error, io_error};
use crate::settings::{merge, migrate, set_key};
use crate::world::env::{EnvKind, ObsEncoding};
use crate::world::physics::PhysicsConfig;
use crate::world::sensing::SensingConfig;

/// What a training run records for the Rerun viewer (`recording.rrd` in the run folder; see
/// [`crate::output::recording`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RecordConfig {
    /// Write a recording at all.
    pub enabled: bool,
    /// Record every this many training episodes' moves (0: none; the metrics are always recorded).
    pub every: u64,
    /// Record the moves of every evaluation episode.
    pub evals: bool,
    /// Stop recording episodes once this many megabytes (estimated) have been logged; the metrics and
    /// the text log go on.
    pub max_mb: u64,
}

impl Default for RecordConfig {
    fn default() -> Self {
        Self { enabled: true, every: 100, evals: true, max_mb: 256 }
    }
}

/// A pool of generated fields to train on (see [`crate::world::env::PoolEnv`]), and the fields its
/// evaluations run on.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PoolConfig {
    /// The pool's fields: generator specs (a seed range `gen:PRESET:WxH:A-B` gives a field per seed),
    /// terrain files and bundled names, their fields together; empty: train on the terrain alone. One
    /// string is read as a list of one.
    #[serde(deserialize_with = "crate::settings::one_or_many")]
    pub fields: Vec<String>,
    /// Training episodes on one field before the next is drawn.
    pub episodes_per_field: u64,
    /// Fields every evaluation runs on: the pool's first this many (0: every field of the pool).
    pub eval_fields: u64,
    /// Goals per field of an evaluation, drawn without repeats by seed 0 + the field's index (0: every
    /// reachable goal).
    pub eval_goals: u64,
}

impl Default for PoolConfig {
    fn default() -> Self {
        Self { fields: Vec::new(), episodes_per_field: 100, eval_fields: 20, eval_goals: 50 }
    }
}

impl PoolConfig {
    /// How many of a pool's `n` fields an evaluation runs on.
    pub fn eval_field_count(&self, n: usize) -> usize {
        if self.eval_fields == 0 { n } else { n.min(self.eval_fields as usize) }
    }

    /// Goals per field of an evaluation (`None`: every reachable goal).
    pub fn eval_goal_count(&self) -> Option<usize> {
        (self.eval_goals > 0).then_some(self.eval_goals as usize)
    }
}

/// Training episodes of the local observation's defaults.
pub const LOCAL_EPISODES: u64 = 4_000;

/// Everything a training run needs besides the terrain.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrainConfig {
    /// The learner.
    pub algo: Algo,
    /// The world trained in.
    pub env: EnvKind,
    /// Training episodes.
    pub episodes: u64,
    /// Seed of every random stream (weights, exploration, goals, replay sampling).
    pub seed: u64,
    /// Episodes per window of the training curve (the paper: 100).
    pub window: u64,
    /// Episodes between greedy evaluations over every reachable goal (0: only at the end).
    pub eval_every: u64,
    /// How observations become network inputs.
    pub obs: ObsEncoding,
    /// The rover's sensor and the local window (read by `obs = "local"`; the belief map is kept in
    /// every world either way).
    pub sensing: SensingConfig,
    /// How a local learner uses the grid's symmetries and its memory of moves (read by
    /// `obs = "local"`).
    pub local: LocalConfig,
    /// The DQN learner of the low level (moves): the only level of the flat algorithms.
    pub dqn: DqnConfig,
    /// Hindsight relabelling of the low level (used by `dqn-her` and `gdh-dqn`).
    pub her: HerConfig,
    /// The hierarchy (used by `h-dqn` and `gdh-dqn`).
    pub hier: HierConfig,
    /// The DQN learner of every level above the low one (subgoals).
    pub high: DqnConfig,
    /// Reward shaping (used by `dqn-shape`).
    pub shape: ShapeConfig,
    /// The physics world (used with `env = "physics"`; its `raster` section also makes the grid of a
    /// continuous field in either world).
    pub physics: PhysicsConfig,
    /// A pool of generated fields, drawn from batch by batch (the terrain is then the pool's first field).
    pub pool: PoolConfig,
    /// Practice episodes: a curriculum over the goals, beside the task's uniform ones.
    pub practice: PracticeConfig,
    /// The Rerun recording.
    pub record: RecordConfig,
}

impl Default for TrainConfig {
    fn default() -> Self {
        Self {
            algo: Algo::GdhDqn,
            episodes: 10_000,
            seed: 0,
            window: 100,
            eval_every: 1_000,
            obs: ObsEncoding::default(),
            sensing: SensingConfig::default(),
            local: LocalConfig::default(),
            dqn: DqnConfig::default(),
            her: HerConfig::default(),
            hier: HierConfig::default(),
            high: DqnConfig::high_level(),
            shape: ShapeConfig::default(),
            physics: PhysicsConfig::default(),
            env: EnvKind::default(),
            pool: PoolConfig::default(),
            practice: PracticeConfig::default(),
            record: RecordConfig::default(),
        }
    }
}

impl TrainConfig {
    /// The defaults of a run observing through `obs`: [`TrainConfig::default`], and for the local
    /// observation the settings of the documented held-out figures (docs/perception.md): two levels
    /// with window subgoals inside the sensed window, and the episode budget those figures trained with.
    pub fn defaults_for(obs: ObsEncoding) -> Self {
        let mut cfg = Self { obs, ..Self::default() };
        if obs == ObsEncoding::Local {
            cfg.episodes = LOCAL_EPISODES;
            cfg.hier.levels = crate::agent::hierarchy::Levels::Fixed(2);
            cfg.hier.action_space = crate::agent::hierarchy::ActionSpace::Window;
            cfg.hier.window_radius = cfg.sensing.window;
        }
        cfg
    }

    /// Parses TOML text; `source` names it in errors. Missing keys keep their defaults (those of the
    /// file's `obs`, see [`TrainConfig::defaults_for`]); unknown keys are errors (a typo must not
    /// silently train with a default).
    pub fn from_toml(text: &str, source: &str) -> Result<Self, Error> {
        let obs = toml::from_str::<toml::Table>(text)
            .ok()
            .and_then(|t| t.get("obs").and_then(|v| v.as_str()).and_then(|o| o.parse().ok()))
            .unwrap_or_default();
        Self::from_toml_over(&Self::defaults_for(obs), text, source)
    }

    /// Parses TOML text over `base`: missing keys keep `base`'s values.
    pub fn from_toml_over(base: &Self, text: &str, source: &str) -> Result<Self, Error> {
        let migrated = migrate(text);
        let text = migrated.as_deref().unwrap_or(text);
        // Parsed once as typed to report unknown keys and bad values with their position, then merged
        // over the defaults as a tree: a section given in part keeps its own defaults for the rest
        // (`[high]` with only `gamma` keeps the high level's widths, not the low level's).
        toml::from_str::<Self>(text).map_err(|e| {
            // A migrated text's positions are not the file's: they are left out.
            let span = e.span().filter(|_| migrated.is_none());
            let at = span.map_or(" ".to_string(), |span| {
                let before = &text[..span.start.min(text.len())];
                let line = before.matches('\n').count() + 1;
                let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
                format!("{line}:{column}: ")
            });
            Error::Config(format!("{source}:{at}{}", e.message().trim_end()))
        })?;
        let given: toml::Table = toml::from_str(text).map_err(|e| Error::Config(format!("{source}: {e}")))?;
        let mut root = toml::Value::try_from(base).expect("configuration serialises");
        merge(&mut root, toml::Value::Table(given));
        let cfg: Self =
            root.try_into().map_err(|e: toml::de::Error| Error::Config(format!("{source}: {}", e.message())))?;
        cfg.validate()?;
        Ok(cfg)
    }

    /// Reads a TOML file.
    pub fn from_file(path: &Path) -> Result<Self, Error> {
        let text = std::fs::read_to_string(path).map_err(|e| io_error(path, e))?;
        Self::from_toml(&text, &path.display().to_string())
    }

    /// Reads a TOML file over `base`.
    pub fn from_file_over(base: &Self, path: &Path) -> Result<Self, Error> {
        let text = std::fs::read_to_string(path).map_err(|e| io_error(path, e))?;
        Self::from_toml_over(base, &text, &path.display().to_string())
    }

    /// The configuration as TOML (what a run writes beside its results).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("configuration serialises")
    }

    /// Sets one value by its dotted path, e.g. `dqn.adam.lr=3e-4`; the value is read as TOML (a bare
    /// word that is not valid TOML is taken as a string, so `her.strategy=final` works).
    pub fn set(&mut self, assignment: &str) -> Result<(), Error> {
        let cfg: Self = set_key(&*self, assignment)?;
        cfg.validate()?;
        *self = cfg;
        Ok(())
    }

    /// Checks ranges; the error names the setting.
    pub fn validate(&self) -> Result<(), Error> {
        if self.episodes == 0 {
            return Err(Error::Config("episodes must be at least 1".into()));
        }
        if self.window == 0 {
            return Err(Error::Config("window must be at least 1".into()));
        }
        if !(self.shape.scale.is_finite() && self.shape.scale >= 0.0) {
            return Err(Error::Config(format!("shape.scale must be non-negative, got {}", self.shape.scale)));
        }
        self.hier.validate()?;
        if self.algo.is_hierarchical()
            && self.hier.action_space == crate::agent::hierarchy::ActionSpace::Rings
            && (self.obs != ObsEncoding::Local || self.sensing.scales == 0)
        {
            return Err(Error::Config(format!(
                "hier.action_space = \"rings\" names the blocks of the local observation's coarse rings as \
                 subgoals: train with --obs local and --set sensing.scales=1 (to 3); this run has obs {} and \
                 sensing.scales {}",
                self.obs, self.sensing.scales
            )));
        }
        for (name, on) in [("dqn", self.dqn.propagation.enabled), ("high", self.high.propagation.enabled)] {
            let high = name == "high";
            let on = on && (!high || self.algo.is_hierarchical());
            if on && (self.obs != ObsEncoding::Local || self.sensing.scales == 0) {
                return Err(Error::Config(format!(
                    "{name}.propagation reads the local observation's coarse rings: train with --obs local \
                     and --set sensing.scales=1 (to 3); this run has obs {} and sensing.scales {}",
                    self.obs, self.sensing.scales
                )));
            }
            if on && high && self.hier.action_space == crate::agent::hierarchy::ActionSpace::Map {
                return Err(Error::Config(
                    "high.propagation aims subgoals in the rover's frame: set hier.action_space to \
                     \"window\" or \"rings\", not \"map\""
                        .into(),
                ));
            }
        }
        if self.dqn.teacher > 0.0 && self.obs != ObsEncoding::Local {
            return Err(Error::Config(format!(
                "dqn.teacher labels moves from the rover's belief: train with --obs local; this run has obs {}",
                self.obs
            )));
        }
        if self.high.teacher != 0.0 {
            return Err(Error::Config(format!(
                "high.teacher: the belief planner labels the moves only (dqn.teacher); got high.teacher = {}",
                self.high.teacher
            )));
        }
        self.practice.validate()?;
        self.sensing.validate()?;
        self.physics.raster.validate(crate::world::terrain::CELL_SIZE_M)?;
        self.high.validate_as("high")?;
        self.dqn.validate()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn toml_round_trips_and_overrides_apply() {
        let mut cfg = TrainConfig::default();
        cfg.set("dqn.adam.lr=3e-4").unwrap();
        cfg.set("her.strategy=final").unwrap();
        cfg.set("algo=\"dqn-shape\"").unwrap();
        cfg.set("episodes = 123").unwrap();
        assert_eq!(cfg.dqn.adam.lr, 3e-4);
        assert_eq!(cfg.her.strategy, crate::agent::replay::GoalStrategy::Final);
        assert_eq!((cfg.algo, cfg.episodes), (Algo::DqnShape, 123));
        assert_eq!(TrainConfig::from_toml(&cfg.to_toml(), "x").unwrap(), cfg);
    }

    #[test]
    fn bad_settings_are_named() {
        let mut cfg = TrainConfig::default();
        assert!(cfg.set("dqn.gama=0.9").unwrap_err().to_string().contains("unknown setting 'dqn.gama'"));
        assert!(cfg.set("dqn.gamma=2").unwrap_err().to_string().contains("dqn.gamma"));
        assert!(cfg.set("dqn.batch_size=lots").is_err());
        assert!(cfg.set("episodes").unwrap_err().to_string().contains("KEY=VALUE"));
        let err = TrainConfig::from_toml("[dqn]\nlearning_rate = 0.1\n", "c.toml").unwrap_err().to_string();
        assert!(err.contains("c.toml") && err.contains("learning_rate"), "{err}");
        assert!("ppo".parse::<Algo>().unwrap_err().to_string().contains("gdh-dqn, h-dqn, dqn-her, dqn, dqn-shape"));
        assert!(cfg.set("hier.levels=0").unwrap_err().to_string().contains("hier.levels"));
        assert!(cfg.set("high.gamma=3").unwrap_err().to_string().contains("high.gamma"));
        assert!(cfg.set("hier.explore_novelty=-1").unwrap_err().to_string().contains("hier.explore_novelty"));
        let err = cfg.set("hier.far_cell=middle").unwrap_err().to_string();
        assert!(err.contains("far_cell") && err.contains("goal") && err.contains("centre"), "{err}");
        cfg.set("hier.far_cell=centre").unwrap();
        assert_eq!(cfg.hier.far_cell, crate::agent::hierarchy::FarCell::Centre);
        let err = cfg.set("hier.move_hindsight=all").unwrap_err().to_string();
        assert!(err.contains("move_hindsight") && err.contains("option") && err.contains("episode"), "{err}");
        assert!(cfg.set("hier.interrupt_margin=2").unwrap_err().to_string().contains("hier.interrupt_margin"));
        let err = cfg.set("hier.far_reached=near").unwrap_err().to_string();
        assert!(err.contains("far_reached") && err.contains("cell") && err.contains("block"), "{err}");
        let err = cfg.set("dqn.propagation.enabled=true").unwrap_err().to_string();
        assert!(err.contains("dqn.propagation") && err.contains("sensing.scales"), "{err}");
        let err = TrainConfig::default().set("dqn.teacher=1").unwrap_err().to_string();
        assert!(err.contains("dqn.teacher") && err.contains("--obs local"), "{err}");
        let err = cfg.set("high.teacher=1").unwrap_err().to_string();
        assert!(err.contains("high.teacher"), "{err}");
        let err = cfg.set("dqn.teacher=-1").unwrap_err().to_string();
        assert!(err.contains("dqn.teacher"), "{err}");
        let err = cfg.set("high.propagation.readout=nan").unwrap_err().to_string();
        assert!(err.contains("high.propagation"), "{err}");
        cfg.set("hier.move_hindsight=episode").unwrap();
        assert_eq!(cfg.hier.move_hindsight, crate::agent::hierarchy::MoveHindsight::Episode);
    }

    #[test]
    fn the_local_observation_brings_its_own_defaults_under_a_file_and_flags() {
        use crate::agent::hierarchy::{ActionSpace, Levels};
        let cfg = TrainConfig::from_toml("obs = \"local\"\n[dqn]\ngamma = 0.9\n", "c.toml").unwrap();
        assert_eq!((cfg.obs, cfg.episodes, cfg.hier.levels), (ObsEncoding::Local, LOCAL_EPISODES, Levels::Fixed(2)));
        assert_eq!((cfg.hier.action_space, cfg.hier.window_radius), (ActionSpace::Window, cfg.sensing.window));
        assert_eq!(cfg.dqn.gamma, 0.9, "the file is written over the local defaults");
        let over = TrainConfig::from_toml_over(&TrainConfig::defaults_for(ObsEncoding::Local), "episodes = 7\n", "c");
        assert_eq!(over.unwrap().hier.levels, Levels::Fixed(2));
        assert_eq!(TrainConfig::from_toml("", "c").unwrap(), TrainConfig::default(), "one-hot keeps the defaults");
        // The goal distance resolves by learner.
        use crate::world::sensing::GoalDistance;
        let flat = TrainConfig { algo: Algo::DqnHer, ..cfg.clone() };
        assert_eq!(flat.resolve().unwrap().sensing.goal_distance, GoalDistance::Capped);
        assert_eq!(cfg.resolve().unwrap().sensing.goal_distance, GoalDistance::Clipped);
    }

    #[test]
    fn a_partial_section_keeps_its_own_defaults() {
        let cfg = TrainConfig::from_toml("[high]\ngamma = 0.8\n[hier]\nlevels = 3\n", "c.toml").unwrap();
        assert_eq!(cfg.high.gamma, 0.8);
        assert_eq!(cfg.high.hidden, DqnConfig::high_level().hidden, "not the low level's widths");
        assert_eq!(cfg.hier.levels, crate::agent::hierarchy::Levels::Fixed(3));
        let auto = TrainConfig::from_toml("[hier]\nlevels = \"auto\"\n", "c.toml").unwrap();
        assert_eq!(auto.hier.levels, crate::agent::hierarchy::Levels::Auto);
        assert!(TrainConfig::from_toml("[hier]\nlevels = \"many\"\n", "c.toml").is_err());
        let mut set = TrainConfig::default();
        set.set("hier.levels=2").unwrap();
        set.set("hier.action_space=window").unwrap();
        assert_eq!(set.hier.levels, crate::agent::hierarchy::Levels::Fixed(2));
        assert_eq!(set.hier.action_space, crate::agent::hierarchy::ActionSpace::Window);
    }

    #[test]
    fn an_earlier_releases_clipping_key_is_read_as_the_high_levels() {
        let old = TrainConfig::from_toml("[hier]\nclip_targets = false\nlevels = 3\n", "c.toml").unwrap();
        assert!(!old.high.clip_targets && !old.dqn.clip_targets);
        assert_eq!(old.hier.levels, crate::agent::hierarchy::Levels::Fixed(3));
        assert_eq!(old.high.hidden, DqnConfig::high_level().hidden);
        // Today's key wins over the old one; neither changes the moves' clipping.
        let both = "[hier]\nclip_targets = false\n[high]\nclip_targets = true\n";
        assert!(TrainConfig::from_toml(both, "c.toml").unwrap().high.clip_targets);
        assert!(TrainConfig::default().high.clip_targets && !TrainConfig::default().dqn.clip_targets);
        let err = TrainConfig::from_toml("[hier]\nclip_targets = 1\n", "c.toml").unwrap_err().to_string();
        assert!(err.starts_with("configuration: c.toml: invalid type"), "no position of another text: {err}");
        assert!(TrainConfig::default().set("hier.clip_targets=false").is_err(), "only files are migrated");
    }

    #[test]
    fn the_shipped_paper_recipe_is_the_readmes() {
        let file = TrainConfig::from_toml(include_str!("../../configs/paper-moves.toml"), "paper-moves.toml").unwrap();
        let mut set = TrainConfig::default();
        for s in [
            "obs=coords",
            "dqn.safe_exploration=false",
            "dqn.epsilon_end=0.05",
            "dqn.lr_final_fraction=1",
            "dqn.hidden=[256,64]",
        ] {
            set.set(s).unwrap();
        }
        assert_eq!(file, set);
    }
}
