//! What an env core saves when it is pickled: the random state it had just before its episode's reset,
//! the reset's options and the actions since. Every world is deterministic given those, so replaying
//! them rebuilds the episode exactly — the physics world's contacts and sand included —, where a rapier
//! world itself could not be serialised.

use serde::{Deserialize, Serialize};

use crate::value_error;
use marsnav::world::Cell;
use marsnav::world::env::ResetOptions;
use pyo3::PyResult;

/// One world's episode as a replay.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub(crate) struct Replay<A> {
    /// The random state just before the reset.
    pub(crate) before_reset: Vec<u8>,
    /// The reset's seed, goal and start.
    pub(crate) seed: Option<u64>,
    pub(crate) goal: Option<(u16, u16)>,
    pub(crate) start: Option<(u16, u16)>,
    /// The actions since, in order.
    pub(crate) actions: Vec<A>,
}

impl<A: Serialize + for<'de> Deserialize<'de>> Replay<A> {
    /// A new episode from `before_reset` with `options`.
    pub(crate) fn begin(&mut self, before_reset: Vec<u8>, options: &ResetOptions) {
        self.before_reset = before_reset;
        self.seed = options.seed;
        self.goal = options.goal.map(|c| (c.x, c.y));
        self.start = options.start.map(|c| (c.x, c.y));
        self.actions.clear();
    }

    /// The reset's options.
    pub(crate) fn options(&self) -> ResetOptions {
        let cell = |(x, y): (u16, u16)| Cell::new(x, y);
        ResetOptions { seed: self.seed, goal: self.goal.map(cell), start: self.start.map(cell) }
    }

    /// As bytes.
    pub(crate) fn to_bytes(&self) -> Vec<u8> {
        postcard::to_allocvec(self).expect("a replay serialises")
    }

    /// From what [`Replay::to_bytes`] gave.
    pub(crate) fn from_bytes(bytes: &[u8]) -> PyResult<Self> {
        postcard::from_bytes(bytes).map_err(|e| value_error(format!("not an env's saved state: {e}")))
    }
}
