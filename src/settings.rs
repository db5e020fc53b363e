//! Settings as TOML trees, for every settings struct alike: `--set KEY=VALUE` assignments by dotted
//! key, a file merged over defaults section by section, and the keys of earlier releases moved to where
//! they live now.

use serde::Serialize;

use crate::error::Error;

/// One setting assigned by its dotted key: `--set KEY=VALUE` once parsed, or a value given by name (a
/// Python dict's).
#[derive(Clone, Debug, PartialEq)]
pub struct Assignment {
    /// The dotted key, e.g. `dqn.gamma`.
    pub key: String,
    /// The value, as TOML reads it.
    pub value: toml::Value,
}

impl std::str::FromStr for Assignment {
    type Err = Error;
    /// `KEY=VALUE`, the value read as TOML (a bare word that is not TOML taken as a string, so that
    /// `her.strategy=final` works).
    fn from_str(assignment: &str) -> Result<Self, Error> {
        let (key, raw) = assignment
            .split_once('=')
            .ok_or_else(|| Error::Config(format!("'{assignment}': expected KEY=VALUE, e.g. dqn.gamma=0.9")))?;
        let raw = raw.trim();
        let value = toml::from_str::<toml::Table>(&format!("v = {raw}"))
            .ok()
            .and_then(|mut t| t.remove("v"))
            .unwrap_or_else(|| toml::Value::String(raw.to_string()));
        Ok(Self { key: key.trim().to_string(), value })
    }
}

impl std::fmt::Display for Assignment {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}={}", self.key, self.value)
    }
}

impl Assignment {
    /// The leaves of `table` as assignments, nested tables flattened into dotted keys under `prefix`
    /// (`{"dqn": {"gamma": 0.9}}` and `{"dqn.gamma": 0.9}` alike give `dqn.gamma = 0.9`).
    pub fn leaves(prefix: &str, table: &toml::Table, out: &mut Vec<Assignment>) {
        for (k, v) in table {
            let key = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
            match v {
                toml::Value::Table(t) => Self::leaves(&key, t, out),
                v => out.push(Assignment { key, value: v.clone() }),
            }
        }
    }
}

/// `cfg` with the `KEY=VALUE` assignments applied in order ([`Assignment`]): the `--set` of every
/// command, for any settings struct ([`set_values`]).
pub fn set_keys<T: Serialize + serde::de::DeserializeOwned>(cfg: &T, assignments: &[String]) -> Result<T, Error> {
    let parsed = assignments.iter().map(|a| a.parse()).collect::<Result<Vec<Assignment>, _>>()?;
    set_values(cfg, &parsed)
}

/// `cfg` with `assignments` applied in order: the settings become one tree once, every value is written
/// at its key (an unknown key is refused at once, naming where it moved if it did), and the tree is read
/// back once; a value that does not fit its key is named with its assignment.
pub fn set_values<T: Serialize + serde::de::DeserializeOwned>(cfg: &T, assignments: &[Assignment]) -> Result<T, Error> {
    let base = toml::Value::try_from(cfg).expect("configuration serialises");
    let mut root = base.clone();
    for a in assignments {
        assign(&mut root, a)?;
    }
    root.try_into().map_err(|e: toml::de::Error| {
        // Which assignment does not fit: the first that fails alone (on this error path only).
        let alone = |a: &Assignment| {
            let mut one = base.clone();
            assign(&mut one, a).ok()?;
            one.try_into::<T>().err().map(|e| Error::Config(format!("'{a}': {}", e.message())))
        };
        assignments.iter().find_map(alone).unwrap_or_else(|| Error::Config(e.message().to_string()))
    })
}

/// `cfg` with one value set by its dotted path ([`set_keys`] of one assignment).
pub fn set_key<T: Serialize + serde::de::DeserializeOwned>(cfg: &T, assignment: &str) -> Result<T, Error> {
    set_keys(cfg, &[assignment.to_string()])
}

/// Writes `a`'s value into the settings tree `root` at its dotted key.
fn assign(root: &mut toml::Value, a: &Assignment) -> Result<(), Error> {
    let key = a.key.as_str();
    let unknown = || match moved_key(key) {
        Some(now) => Error::Config(format!("unknown setting '{key}': it is '{now}' now")),
        None => Error::Config(format!("unknown setting '{key}'")),
    };
    let parts: Vec<&str> = key.split('.').collect();
    let (last, sections) = parts.split_last().expect("split yields one part");
    let mut node = root;
    for (i, part) in sections.iter().enumerate() {
        node = node.as_table_mut().and_then(|t| t.get_mut(*part)).ok_or_else(unknown)?;
        if !node.is_table() {
            return Err(Error::Config(format!("'{key}': {} is not a section", parts[..=i].join("."))));
        }
    }
    let table = node.as_table_mut().expect("a section");
    match table.get_mut(*last) {
        Some(slot) => {
            *slot = a.value.clone();
            Ok(())
        }
        None => Err(unknown()),
    }
}

/// Keys of earlier releases and where they live now: `hier.clip_targets`, which clipped the high
/// levels' targets, is `high.clip_targets` (beside `dqn.clip_targets` for the moves); the local
/// learner's switches moved from the sensor's section to their own.
const MOVED: [(&str, &str, &str); 4] = [
    ("hier", "clip_targets", "high"),
    ("sensing", "turned_replay", "local"),
    ("sensing", "symmetric_acting", "local"),
    ("sensing", "mask_repeats", "local"),
];

/// A configuration written by an earlier release, rewritten with today's keys (`None` if it needs
/// nothing; the moved keys are listed in this module's source); a key already at its new place wins.
pub fn migrate(text: &str) -> Option<String> {
    let mut root: toml::Table = toml::from_str(text).ok()?;
    let mut moved = false;
    for (from, key, to) in MOVED {
        let Some(value) = root.get_mut(from).and_then(|t| t.as_table_mut()).and_then(|t| t.remove(key)) else {
            continue;
        };
        let section = root.entry(to).or_insert_with(|| toml::Value::Table(toml::Table::new()));
        section.as_table_mut()?.entry(key).or_insert(value);
        moved = true;
    }
    moved.then(|| toml::to_string(&root).expect("a parsed table serialises"))
}

/// Where an earlier release's `--set` key lives now, if it moved.
pub fn moved_key(key: &str) -> Option<String> {
    let (from, name) = key.split_once('.')?;
    MOVED.iter().find(|(f, k, _)| *f == from && *k == name).map(|(_, k, to)| format!("{to}.{k}"))
}

/// `base` with the TOML `text` written over it (`source` names it in errors): keys it does not give keep
/// `base`'s values; unknown keys are errors with their position.
pub fn merge_toml<T: Serialize + serde::de::DeserializeOwned>(base: &T, text: &str, source: &str) -> Result<T, Error> {
    let given: toml::Table =
        toml::from_str(text).map_err(|e| Error::Config(format!("{source}: {}", e.message().trim_end())))?;
    let mut root = toml::Value::try_from(base).expect("configuration serialises");
    merge(&mut root, toml::Value::Table(given));
    root.try_into().map_err(|e: toml::de::Error| Error::Config(format!("{source}: {}", e.message().trim_end())))
}

/// Writes `over` into `base`, table by table.
pub fn merge(base: &mut toml::Value, over: toml::Value) {
    match (base, over) {
        (toml::Value::Table(b), toml::Value::Table(o)) => {
            for (k, v) in o {
                match b.get_mut(&k) {
                    Some(slot) => merge(slot, v),
                    None => {
                        b.insert(k, v);
                    }
                }
            }
        }
        (slot, v) => *slot = v,
    }
}

/// A list of strings that a setting or a request may give as one string (as settings that took one
/// value in earlier releases did) or as a list: `#[serde(deserialize_with = "one_or_many")]`. A binary
/// encoding (the training state) is not self-describing and holds the list as written.
pub(crate) fn one_or_many<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<String>, D::Error> {
    if !d.is_human_readable() {
        return <Vec<String> as serde::Deserialize>::deserialize(d);
    }
    #[derive(serde::Deserialize)]
    #[serde(untagged)]
    enum OneOrMany {
        One(String),
        Many(Vec<String>),
    }
    Ok(match <OneOrMany as serde::Deserialize>::deserialize(d)? {
        OneOrMany::One(s) if s.is_empty() => Vec::new(),
        OneOrMany::One(s) => vec![s],
        OneOrMany::Many(v) => v,
    })
}
