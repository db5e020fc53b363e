//! A training run as `marsnav train` asks for it: its flags as one value, from which the command line,
//! the Python package and sweeps all build the same [`RunSpec`].

use std::path::{Path, PathBuf};

use super::fields::{SPEC_SEPARATOR, expand_specs, field_set};
use super::run::{RunSpec, default_out_dir};
use crate::agent::hierarchy::Levels;
use crate::error::Error;
use crate::settings::{Assignment, set_values};
use crate::train::{Algo, EnvKind, TrainConfig};
use crate::world::env::ObsEncoding;
use crate::world::terrain::{DEFAULT_TERRAIN, GenSpec, Terrain};

/// What a training run is asked to be; every `None` keeps the configuration file's value (or the
/// default). It reads from any serde format by these names (the Python package passes a dict), every
/// other key a setting, dotted (`"dqn.gamma": 0.9`) or nested (`"dqn": {"gamma": 0.9}`).
#[derive(Clone, Debug, Default, PartialEq, serde::Deserialize)]
#[serde(default)]
pub struct TrainRequest {
    /// A TOML configuration file the settings start from.
    pub config: Option<PathBuf>,
    /// The observation, applied first: it chooses the defaults ([`TrainConfig::defaults_for`]) the file
    /// and the other settings are written over.
    pub obs: Option<ObsEncoding>,
    /// The learner.
    pub algo: Option<Algo>,
    /// Levels of the hierarchy.
    pub levels: Option<Levels>,
    /// The world trained in.
    pub env: Option<EnvKind>,
    /// Training episodes.
    pub episodes: Option<u64>,
    /// The seed of every random stream.
    pub seed: Option<u64>,
    /// `key=value` assignments over the configuration ([`TrainConfig::set`]), in order.
    pub set: Vec<String>,
    /// Whether to write a recording (`record.enabled`).
    pub record: Option<bool>,
    /// Record every n-th training episode (`record.every`).
    pub record_every: Option<u64>,
    /// Terrain files, bundled names, generator specs or pool files (one string or a list); several, a
    /// spec with a seed range, or a pool file train on a pool of all their fields ([`DEFAULT_TERRAIN`]
    /// when empty).
    #[serde(deserialize_with = "crate::settings::one_or_many")]
    pub terrain: Vec<String>,
    /// The run folder (a fresh one under the runs root when `None`, [`default_out_dir`]).
    pub out: Option<PathBuf>,
    /// Whether a run already in `out` is replaced; without it such a folder is refused.
    pub overwrite: bool,
    /// Settings by name beside the flags, applied after `set` ([`Assignment::leaves`]).
    #[serde(flatten)]
    pub settings: toml::Table,
}

impl TrainRequest {
    /// The configuration the request asks for, as given (checked when the run resolves it).
    pub fn config(&self) -> Result<TrainConfig, Error> {
        let mut cfg = match (self.obs, &self.config) {
            (Some(obs), Some(path)) => TrainConfig::from_file_over(&TrainConfig::defaults_for(obs), path)?,
            (Some(obs), None) => TrainConfig::defaults_for(obs),
            (None, Some(path)) => TrainConfig::from_file(path)?,
            (None, None) => TrainConfig::default(),
        };
        if let Some(algo) = self.algo {
            cfg.algo = algo;
        }
        if let Some(levels) = self.levels {
            cfg.hier.levels = levels;
        }
        if let Some(env) = self.env {
            cfg.env = env;
        }
        if let Some(n) = self.episodes {
            cfg.episodes = n;
        }
        if let Some(s) = self.seed {
            cfg.seed = s;
        }
        let mut assignments = self.set.iter().map(|a| a.parse()).collect::<Result<Vec<Assignment>, _>>()?;
        Assignment::leaves("", &self.settings, &mut assignments);
        cfg = set_values(&cfg, &assignments)?;
        if let Some(on) = self.record {
            cfg.record.enabled = on;
        }
        if let Some(n) = self.record_every {
            cfg.record.every = n;
        }
        Ok(cfg)
    }

    /// The run: configuration, terrain (the first field of a pool that has goals) and folder, with run
    /// folders made under `runs_root` when the request names none. The folder is checked, not touched: it
    /// must be new, empty, or a run of marsnav's to overwrite ([`super::folder::check`]).
    pub fn spec(&self, runs_root: &Path) -> Result<RunSpec, Error> {
        let spec = self.plan(runs_root)?;
        super::folder::check(&spec.out, self.overwrite)?;
        Ok(spec)
    }

    /// The run the request asks for, as [`TrainRequest::spec`] gives it but without looking at its
    /// folder (for [`continue_run`](super::continue_run), which takes up what the folder holds).
    pub fn plan(&self, runs_root: &Path) -> Result<RunSpec, Error> {
        let mut config = self.config()?;
        let named = if self.terrain.is_empty() { vec![DEFAULT_TERRAIN.to_string()] } else { self.terrain.clone() };
        let specs = expand_specs(&named)?;
        let pool = match specs.as_slice() {
            [one] => named.len() > 1 || one != &named[0] || GenSpec::parse(one)?.is_some_and(|g| g.last_seed.is_some()),
            _ => true,
        };
        let (terrain, trained_on) = if pool {
            let first = field_set(&specs, &config.physics.raster)?.fields.swap_remove(0);
            config.pool.fields = specs;
            (first, config.pool.fields.join(SPEC_SEPARATOR))
        } else {
            let t = Terrain::resolve(&specs[0], &config.physics.raster)?;
            let shown = t.name.clone();
            (t, shown)
        };
        let config = config.resolve()?;
        let out = self.out.clone().unwrap_or_else(|| default_out_dir(runs_root, &config, &trained_on));
        Ok(RunSpec { terrain, config, out })
    }

    /// [`TrainRequest::spec`], with the folder cleared when it holds a run of marsnav's to overwrite (so
    /// that nothing of the old run, such as its recording, stays beside the new one).
    pub fn start(&self, runs_root: &Path) -> Result<RunSpec, Error> {
        let spec = self.spec(runs_root)?;
        super::folder::claim(&spec.out, self.overwrite)?;
        Ok(spec)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settings_apply_in_the_command_lines_order() {
        let r = TrainRequest {
            obs: Some(ObsEncoding::Local),
            algo: Some(Algo::DqnHer),
            episodes: Some(7),
            set: vec!["dqn.adam.lr=0.002".into()],
            terrain: vec!["gen:gusev:30x30:0-3".into()],
            out: Some("x".into()),
            ..TrainRequest::default()
        };
        let spec = r.spec(Path::new("runs")).unwrap();
        assert_eq!(spec.config.obs, ObsEncoding::Local);
        assert_eq!(spec.config.algo, Algo::DqnHer);
        assert_eq!(spec.config.episodes, 7);
        assert_eq!(spec.config.dqn.adam.lr, 0.002);
        assert_eq!(spec.config.pool.fields, ["gen:gusev:30x30:0-3"]);
        assert_eq!(spec.out, PathBuf::from("x"));
        let bad = TrainRequest { set: vec!["dqn.nope=1".into()], ..TrainRequest::default() };
        assert!(bad.config().unwrap_err().to_string().contains("dqn.nope"));
        let out_of_range = TrainRequest { set: vec!["dqn.gamma=2".into()], ..TrainRequest::default() };
        assert!(out_of_range.spec(Path::new("runs")).unwrap_err().to_string().contains("dqn.gamma"));
        // From a dict (as Python gives it): the flags by name, any other key a setting.
        let json = r#"{"algo": "dqn-her", "levels": 2, "episodes": 5, "dqn": {"gamma": 0.9}, "her.k": 2, "set": ["window=50"]}"#;
        let r: TrainRequest = serde_json::from_str(json).unwrap();
        let cfg = r.config().unwrap();
        assert_eq!((cfg.algo, cfg.episodes, cfg.dqn.gamma, cfg.her.k, cfg.window), (Algo::DqnHer, 5, 0.9, 2, 50));
        let bad: TrainRequest = serde_json::from_str(r#"{"resume": true}"#).unwrap();
        assert!(bad.config().unwrap_err().to_string().contains("unknown setting 'resume'"));
        // A folder holding a run is refused, unless told to overwrite it; then it is cleared first.
        let d = tempfile::tempdir().unwrap();
        let out = d.path().join("run");
        std::fs::create_dir_all(out.join("policy")).unwrap();
        super::super::folder::mark(&out, super::super::folder::FolderKind::Run).unwrap();
        std::fs::write(out.join("recording.rrd"), b"old").unwrap();
        let again = TrainRequest { out: Some(out.clone()), ..TrainRequest::default() };
        assert!(matches!(again.spec(Path::new("runs")), Err(Error::RunExists { .. })));
        let replace = TrainRequest { overwrite: true, ..again };
        assert_eq!(replace.start(Path::new("runs")).unwrap().out, out);
        assert_eq!(std::fs::read_dir(&out).unwrap().count(), 0, "the old run is gone, its recording with it");
        // The default folder names the learner, the observation and the pool.
        let pool = TrainRequest {
            obs: Some(ObsEncoding::Local),
            terrain: vec!["gen:gusev:10x10:0-3".into()],
            ..TrainRequest::default()
        };
        let spec = pool.spec(d.path()).unwrap();
        assert_eq!(spec.out, d.path().join("gdh-dqn-local-gusev-10x10-0-3-s0"));
    }
}
