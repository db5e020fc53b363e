//! Which goals an evaluation runs: draws from a task's goal set, and a named set of fields with the
//! goals drawn on each, as `marsnav eval` takes them.

use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::error::Error;
use crate::world::Cell;

/// Most episodes one draw of goals makes (per field): more would not run in any reasonable time, and a
/// mistyped count must not take the machine's memory first.
pub const MAX_EPISODES: usize = 10_000_000;

/// `n` goals from `all`: shuffled by `seed`, repeated as often as `n` needs (`None`: `all` as it is);
/// more than [`MAX_EPISODES`] are refused.
pub fn draw_goals(all: &[Cell], n: Option<usize>, seed: u64) -> Result<Vec<Cell>, Error> {
    let Some(n) = n else { return Ok(all.to_vec()) };
    if n > MAX_EPISODES {
        return Err(Error::Config(format!("{n} episodes: at most {MAX_EPISODES} per field")));
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::with_capacity(n);
    while out.len() < n && !all.is_empty() {
        let mut round = all.to_vec();
        round.shuffle(&mut rng);
        out.extend(round.into_iter().take(n - out.len()));
    }
    Ok(out)
}

/// The fields and goals a set of evaluations covers, named as `marsnav eval --terrain T --goals N
/// --seed S` takes them: field `i` of `terrain` runs `goals` goals drawn without repeats with seed
/// `seed + i` (every reachable goal when `None`, or when a field has fewer).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct EvalSet {
    /// The fields: a terrain, a generator spec with a seed range, or several such joined by
    /// [`SPEC_SEPARATOR`].
    pub terrain: String,
    /// How many fields that names (those without a reachable goal left out).
    pub fields: usize,
    /// Goals per field (`None`: every reachable goal).
    #[serde(default)]
    pub goals: Option<usize>,
    /// Seed of the goal draws.
    #[serde(default)]
    pub seed: u64,
}

/// How the specs of a set of fields are joined when a run, a policy or a report names it.
pub const SPEC_SEPARATOR: &str = " + ";

impl EvalSet {
    /// The specs [`EvalSet::terrain`] names, in order.
    pub fn specs(&self) -> Vec<String> {
        self.terrain.split(SPEC_SEPARATOR).map(str::to_string).collect()
    }

    /// The goals of field `i` of the set, whose goal set is `all`.
    pub fn goals_of(&self, i: usize, all: &[Cell]) -> Result<Option<Vec<Cell>>, Error> {
        self.goals.map(|n| draw_goals(all, Some(n.min(all.len())), self.seed.wrapping_add(i as u64))).transpose()
    }

    /// The set as it reads in a table: `gen:gusev:30x30:0-19, 50 goals a field`.
    pub fn describe(&self) -> String {
        let goals = match self.goals {
            Some(n) => format!("{n} goals a field (seed {})", self.seed),
            None => "every reachable goal".to_string(),
        };
        let fields = if self.fields == 1 { "1 field".to_string() } else { format!("{} fields", self.fields) };
        format!("{} ({fields}, {goals})", self.terrain)
    }
}
