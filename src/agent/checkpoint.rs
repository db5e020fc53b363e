//! A saved policy: a folder with `model.safetensors` (the low level's Q-network), `level-1.safetensors`,
//! `level-2.safetensors`, … for a hierarchy's higher levels, and `policy.json` (what the networks are and
//! what they were trained on). Loading checks that files and metadata agree and that the policy fits the
//! terrain it is run on.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::algo::Algo;
use super::hierarchy::{HierSpec, greedy_policy};
use super::local::LocalConfig;
use super::nn::{EncoderSpec, Mlp, load_safetensors, save_safetensors};
use super::policy::Acting;
use super::policy::Policy;
use crate::error::{Error, io_error};
use crate::world::Cell;
use crate::world::env::{EnvKind, EvalSet, ObsEncoding, Task};
use crate::world::sensing::SensingConfig;

/// Version of the checkpoint layout written by this build.
pub const CHECKPOINT_FORMAT: u32 = 1;

/// File names inside a policy folder.
const META_FILE: &str = "policy.json";
const WEIGHTS_FILE: &str = "model.safetensors";

/// The folder of a run's last policy inside its run folder.
pub const POLICY_DIR: &str = "policy";

/// The folder of a run's best policy (its best greedy evaluation) inside its run folder.
pub const BEST_POLICY_DIR: &str = "policy-best";

/// What `policy.json` holds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PolicyMeta {
    /// Layout version ([`CHECKPOINT_FORMAT`]).
    pub format: u32,
    /// The algorithm that trained it.
    pub algo: Algo,
    /// Layer widths of the Q-network, input first.
    pub sizes: Vec<usize>,
    /// How observations become its inputs.
    pub obs: ObsEncoding,
    /// The terrain it was trained on, as given: a file, a bundled name, or a generator spec (with a seed
    /// range: a pool, whose first field the folder's `terrain.txt` holds).
    pub terrain: String,
    /// Fields trained on: 1, or the pool's (absent before it was recorded: 1).
    #[serde(default = "one")]
    pub fields: usize,
    /// The world it was trained in (absent before it was recorded: the grid).
    #[serde(default)]
    pub env: EnvKind,
    /// The fields and goals of its training's evaluations, which `marsnav eval` runs when given no
    /// terrain (absent before it was recorded: every goal of the terrain).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub eval_set: Option<EvalSet>,
    /// Columns of that terrain.
    pub width: u16,
    /// Rows of that terrain.
    pub height: u16,
    /// Start cell of that terrain.
    pub start: Cell,
    /// Training episodes behind the weights.
    pub episodes: u64,
    /// The training seed.
    pub seed: u64,
    /// The hierarchy, for `h-dqn` and `gdh-dqn`: levels, budget, action spaces.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hierarchy: Option<HierSpec>,
    /// Layer widths of the higher levels' Q-networks, level 1 first.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub high_sizes: Vec<Vec<usize>>,
    /// The sensor and window a local policy saw through (`obs = "local"`), its goal distance resolved; it
    /// runs with the same.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensing: Option<SensingConfig>,
    /// How it acts (resolved when it was trained; read from the sensing settings of policies saved
    /// before it was recorded).
    #[serde(default)]
    pub acting: Acting,
}

impl PolicyMeta {
    /// The sensing a policy runs with: what it recorded (the defaults for a map-bound policy), its goal
    /// distance resolved for its learner.
    pub fn sensing(&self) -> SensingConfig {
        self.sensing.unwrap_or_default().resolved(self.hierarchy.is_some())
    }

    /// How the policy acts ([`PolicyMeta::acting`]).
    pub fn acting(&self) -> Acting {
        self.acting
    }

    /// Reads and checks the metadata of a policy folder (`dir`, or `dir/policy`), without the weights.
    pub fn load(dir: &Path) -> Result<Self, Error> {
        let dir = checkpoint_dir(dir);
        let meta_path = dir.join(META_FILE);
        let text = std::fs::read_to_string(&meta_path).map_err(|e| match e.kind() {
            std::io::ErrorKind::NotFound => Error::Checkpoint {
                path: dir.clone(),
                reason: format!("no {META_FILE}: not a policy folder nor a run folder with policy/"),
            },
            _ => io_error(&meta_path, e),
        })?;
        Self::from_json(&text, &meta_path)
    }

    /// Reads and checks `policy.json`'s text (`meta_path` names it in errors). A file saved before its
    /// acting rules were recorded holds them among its sensing settings, or not at all when they did not
    /// exist yet: such a policy acts as it did then.
    pub fn from_json(text: &str, meta_path: &Path) -> Result<Self, Error> {
        let meta_path = meta_path.to_path_buf();
        let unreadable = |e: serde_json::Error| Error::Checkpoint {
            path: meta_path.clone(),
            reason: format!("unreadable metadata: {e}"),
        };
        let mut value: serde_json::Value = serde_json::from_str(text).map_err(unreadable)?;
        let legacy = value.get_mut("sensing").and_then(|s| s.as_object_mut()).map(|s| {
            let mut flag = |key: &str| s.remove(key).and_then(|v| v.as_bool()).unwrap_or(false);
            let local = LocalConfig {
                turned_replay: flag("turned_replay"),
                symmetric_acting: flag("symmetric_acting"),
                mask_repeats: flag("mask_repeats"),
            };
            let window = s.get("window").and_then(|w| w.as_u64()).unwrap_or(4) as u16;
            (local, crate::world::sensing::LocalLayout::window(window))
        });
        let recorded = value.get("acting").is_some();
        let mut meta: PolicyMeta = serde_json::from_value(value).map_err(unreadable)?;
        if !recorded && let Some((local, window)) = legacy {
            meta.acting = local.acting(meta.obs, window);
        }
        if let Some(s) = meta.sensing.as_mut() {
            *s = s.resolved(meta.hierarchy.is_some());
        }
        if meta.format != CHECKPOINT_FORMAT {
            return Err(Error::Checkpoint {
                path: meta_path,
                reason: format!("layout version {}, this build reads {CHECKPOINT_FORMAT}", meta.format),
            });
        }
        if std::iter::once(&meta.sizes).chain(&meta.high_sizes).any(|s| s.len() < 2 || s.contains(&0)) {
            return Err(Error::Checkpoint { path: meta_path, reason: format!("bad layer sizes {:?}", meta.sizes) });
        }
        let levels = meta.hierarchy.as_ref().map_or(1, |h| h.levels);
        if levels != meta.high_sizes.len() + 1 || meta.hierarchy.as_ref().is_some_and(|h| h.spaces.len() + 1 != levels)
        {
            return Err(Error::Checkpoint {
                path: meta_path,
                reason: format!("{levels} levels but {} networks", meta.high_sizes.len() + 1),
            });
        }
        Ok(meta)
    }
}

fn one() -> usize {
    1
}

/// A policy on disk: metadata and network.
#[derive(Clone, Debug)]
pub struct Checkpoint {
    /// What the network is and where it comes from.
    pub meta: PolicyMeta,
    /// The low level's online Q-network.
    pub net: Mlp,
    /// The higher levels' online Q-networks, level 1 first.
    pub high: Vec<Mlp>,
}

/// File name of level `level`'s weights.
fn weights_file(level: usize) -> String {
    if level == 0 { WEIGHTS_FILE.to_string() } else { format!("level-{level}.safetensors") }
}

impl Checkpoint {
    /// Writes the policy as folder `dir`, replacing any folder there as a unit
    /// ([`crate::durable::replace_dir`]): a reader sees the old policy or the new one, never weights of
    /// one with the metadata of the other.
    pub fn save(&self, dir: &Path) -> Result<(), Error> {
        crate::durable::replace_dir(dir, |at| self.write_into(at))
    }

    /// Writes the policy's files into the existing folder `dir` (for a caller that adds files of its own
    /// to the folder before it replaces the old one).
    pub fn write_into(&self, dir: &Path) -> Result<(), Error> {
        for (level, net) in std::iter::once(&self.net).chain(&self.high).enumerate() {
            save_safetensors(net, &dir.join(weights_file(level)))?;
        }
        let json = serde_json::to_string_pretty(&self.meta).expect("metadata serialises");
        crate::durable::write(&dir.join(META_FILE), (json + "\n").as_bytes())
    }

    /// Reads a policy folder: `dir` itself, or a run folder holding it as `policy/`.
    pub fn load(dir: &Path) -> Result<Self, Error> {
        let meta = PolicyMeta::load(dir)?;
        let dir = checkpoint_dir(dir);
        let levels = meta.high_sizes.len() + 1;
        let load = |level: usize, sizes: &[usize]| {
            let path = dir.join(weights_file(level));
            if !path.exists() {
                return Err(Error::Checkpoint {
                    path: path.clone(),
                    reason: format!(
                        "missing: {META_FILE} names {levels} level(s), and this is level {level}'s weights"
                    ),
                });
            }
            load_safetensors(&path, sizes)
        };
        let net = load(0, &meta.sizes)?;
        let high: Vec<Mlp> =
            (meta.high_sizes.iter().enumerate()).map(|(i, sizes)| load(i + 1, sizes)).collect::<Result<_, _>>()?;
        // A level's encoder reads the crop the policy's observation holds, or there is none.
        let layout = meta.sensing.filter(|_| meta.obs == ObsEncoding::Local).map(|s| s.layout());
        let want = layout.and_then(EncoderSpec::of).map(|e| (e.side, e.channels, e.offset));
        for (level, n) in std::iter::once(&net).chain(&high).enumerate() {
            let got = n.encoder().map(|e| (e.spec().side, e.spec().channels, e.spec().offset));
            if got != want {
                let says = |s: Option<(usize, usize, usize)>| match s {
                    Some((side, ch, at)) => format!("a {side} × {side} crop of {ch} channels at input {at}"),
                    None => "no crop".to_string(),
                };
                return Err(Error::Checkpoint {
                    path: dir.join(weights_file(level)),
                    reason: format!(
                        "its encoder reads {}, but {META_FILE}'s observation has {}",
                        says(got),
                        says(want)
                    ),
                });
            }
        }
        Ok(Self { meta, net, high })
    }

    /// The greedy policy of the networks, acting as the policy says ([`PolicyMeta::acting`]).
    pub fn policy(&self, cells: usize) -> Box<dyn Policy> {
        let spec = self.meta.hierarchy.clone().unwrap_or_else(HierSpec::flat);
        greedy_policy(&spec, &self.net, &self.high, cells, self.meta.acting())
    }

    /// Checks that the policy can run on `task` with inputs of `obs_dim` and `n_actions` actions.
    pub fn check_fits(&self, task: &Task, obs_dim: usize, n_actions: usize, path: &Path) -> Result<(), Error> {
        let g = &task.terrain.grid;
        let m = &self.meta;
        let bad = |reason: String| Err(Error::Checkpoint { path: path.into(), reason });
        let bound = m.obs.is_map_bound();
        if bound && (m.width, m.height) != (g.width(), g.height()) {
            let bound_to = match m.obs {
                ObsEncoding::OneHot => {
                    format!("its inputs are one-hot columns and rows of a {}×{} map", m.width, m.height)
                }
                _ => "its inputs are coordinates scaled to the map size".to_string(),
            };
            return bad(format!(
                "trained on the {}×{} terrain '{}', but terrain '{}' is {}×{}: {bound_to}",
                m.width,
                m.height,
                m.terrain,
                task.terrain.name,
                g.width(),
                g.height()
            ));
        }
        if m.sizes[0] != obs_dim || *m.sizes.last().expect("sizes") != n_actions {
            return bad(format!(
                "network takes {} inputs and gives {} actions; this environment has {obs_dim} and {n_actions}",
                m.sizes[0],
                m.sizes.last().expect("sizes")
            ));
        }
        for (level, (sizes, space)) in m.high_sizes.iter().zip(m.hierarchy.iter().flat_map(|h| &h.spaces)).enumerate() {
            let level = level + 1;
            let on_this_map = !bound || space.map_size() == (g.width(), g.height());
            if !on_this_map || sizes.last() != Some(&space.n_actions()) {
                return bad(format!(
                    "level {level} picks among {} subgoal actions over a {}×{} map; terrain '{}' is {}×{}",
                    sizes.last().expect("sizes"),
                    space.map_size().0,
                    space.map_size().1,
                    task.terrain.name,
                    g.width(),
                    g.height()
                ));
            }
            if sizes[0] != obs_dim {
                return bad(format!("level {level} takes {} inputs; this environment has {obs_dim}", sizes[0]));
            }
        }
        Ok(())
    }
}

/// The policy folder inside `dir`: `dir/policy` when it exists, else `dir`.
pub fn checkpoint_dir(dir: &Path) -> PathBuf {
    let inner = dir.join(POLICY_DIR);
    if inner.join(META_FILE).exists() { inner } else { dir.to_path_buf() }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn local_meta() -> PolicyMeta {
        PolicyMeta {
            format: CHECKPOINT_FORMAT,
            algo: Algo::DqnHer,
            sizes: vec![crate::world::sensing::local_dim(4), 8, 4],
            obs: ObsEncoding::Local,
            terrain: "gusev-30x30-s0".into(),
            fields: 1,
            env: EnvKind::Grid,
            eval_set: None,
            width: 30,
            height: 30,
            start: Cell::new(0, 0),
            episodes: 10,
            seed: 0,
            hierarchy: None,
            high_sizes: Vec::new(),
            sensing: Some(SensingConfig::default()),
            acting: Acting { symmetric: Some(crate::world::sensing::LocalLayout::window(4)), mask_repeats: true },
        }
    }

    #[test]
    fn a_local_policy_acts_as_recorded_or_as_it_did_when_saved_before_it_was() {
        let path = Path::new("policy.json");
        let json = serde_json::to_string_pretty(&local_meta()).unwrap();
        let acting = Acting { symmetric: Some(crate::world::sensing::LocalLayout::window(4)), mask_repeats: true };
        assert_eq!(PolicyMeta::from_json(&json, path).unwrap().acting(), acting);
        // A file of the release that kept the switches among the sensing settings.
        let mut old: serde_json::Value = serde_json::from_str(&json).unwrap();
        old.as_object_mut().unwrap().remove("acting");
        let sensing = old["sensing"].as_object_mut().unwrap();
        sensing.insert("symmetric_acting".into(), true.into());
        sensing.insert("mask_repeats".into(), false.into());
        sensing.insert("turned_replay".into(), true.into());
        let meta = PolicyMeta::from_json(&old.to_string(), path).unwrap();
        assert_eq!(
            meta.acting(),
            Acting { symmetric: Some(crate::world::sensing::LocalLayout::window(4)), mask_repeats: false }
        );
        // One written before the switches existed names none: it acts as it did, plainly.
        let sensing = old["sensing"].as_object_mut().unwrap();
        for key in ["turned_replay", "symmetric_acting", "mask_repeats"] {
            sensing.remove(key);
        }
        assert_eq!(PolicyMeta::from_json(&old.to_string(), path).unwrap().acting(), Acting::PLAIN);
    }
}
