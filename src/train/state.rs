//! A run between two episodes, as saved in `state.bin`: the learners, the replay buffers, the random
//! streams, the counters and the curves so far, and the best evaluation with its networks.

use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::config::TrainConfig;
use super::curve::{WindowAcc, WindowStats};
use super::eval::EvalStats;
use crate::agent::DqnState;
use crate::agent::hierarchy::{OptionTransition, PathStep};
use crate::agent::nn::Mlp;
use crate::agent::replay::ReplayBuffer;
use crate::error::{Error, io_error};

/// A training run between two episodes: everything needed to continue it as if it had not stopped.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrainState {
    /// The configuration it runs with.
    pub config: TrainConfig,
    /// The learners, level 0 first.
    pub agents: Vec<DqnState>,
    /// The env's random streams ([`Env::random_state`](crate::world::env::Env::random_state)).
    pub env_random: Vec<u8>,
    /// Wall-clock seconds so far.
    pub elapsed_s: f64,
    /// Replay, random stream, counters and curves.
    pub run: RunLog,
}

/// What the training loop advances besides the learner: the replay buffer, the learner's random stream,
/// the counters and the curves so far.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunLog {
    /// The low level's replay buffer.
    pub buffer: ReplayBuffer,
    /// The replay buffers of the levels above, level 1 first.
    pub option_buffers: Vec<ReplayBuffer<OptionTransition>>,
    /// The episodes' paths, for the high levels' virtual options (GDH-DQN).
    pub paths: ReplayBuffer<PathStep>,
    /// Decisions taken by each level above the low one (level 1 first).
    pub decisions: Vec<u64>,
    /// The learner's random stream (exploration, replay sampling).
    pub rng: ChaCha8Rng,
    /// Episodes done.
    pub episodes: u64,
    /// Environment steps done.
    pub env_steps: u64,
    /// Episodes of the task (not practice episodes) that reached the goal.
    pub successes: u64,
    /// The curve so far.
    pub windows: Vec<WindowStats>,
    /// The periodic evaluations so far.
    pub evals: Vec<(u64, EvalStats)>,
    /// Per cell: the training moves that ended on it (novelty-weighted exploration).
    pub visits: Vec<u32>,
    /// Per cell: the running success estimate of the episodes with that goal (practice episodes).
    pub goal_success: Vec<f32>,
    /// Episodes that were practice episodes ([`PracticeConfig`](super::PracticeConfig)); the others follow the task.
    pub practice_episodes: u64,
    /// The best evaluation so far, with its networks.
    pub best: Option<BestPolicy>,
    pub(super) window: WindowAcc,
}

/// The best greedy evaluation of a run and the networks evaluated: the evaluation with the highest
/// success over every reachable goal, the shortest paths among equals ([`EvalStats::beats`]), the
/// earliest among ties. An evaluation covers every reachable goal, so its figures are the policy's own
/// and choosing by them needs no held-out check.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BestPolicy {
    /// Training episodes done when it was evaluated.
    pub episode: u64,
    /// Its figures.
    pub stats: EvalStats,
    /// Its networks, level 0 first.
    pub nets: Vec<Mlp>,
}

impl RunLog {
    /// Records the evaluation of `nets` after the episodes done, and keeps them as the best when they
    /// beat every evaluation before (copying them only then); returns the new best then.
    pub(super) fn note_eval(&mut self, stats: EvalStats, nets: &[Mlp]) -> Option<&BestPolicy> {
        self.evals.push((self.episodes, stats));
        if self.best.as_ref().is_none_or(|b| stats.beats(&b.stats)) {
            self.best = Some(BestPolicy { episode: self.episodes, stats, nets: nets.to_vec() });
            return self.best.as_ref();
        }
        None
    }
}

/// What a training state file begins with: the encoding is not self-describing, so a state written by a
/// release with other fields would otherwise decode into nonsense or fail with a bare decoding error.
const STATE_MAGIC: &[u8; 8] = b"MNSTATE\0";

impl TrainState {
    /// The layout of the state file this release writes and reads; raised whenever any type inside
    /// [`TrainState`] changes its fields. Files from before the header (format 1) have no magic.
    pub const FORMAT: u32 = 7;

    /// What a state file begins with, by which a folder holding one is known as a run.
    pub const MAGIC: &'static [u8] = STATE_MAGIC;

    /// Writes the state to `path`: a header (magic and [`TrainState::FORMAT`]), then a compact binary
    /// encoding.
    pub fn save(&self, path: &std::path::Path) -> Result<(), Error> {
        let mut bytes = STATE_MAGIC.to_vec();
        bytes.extend_from_slice(&Self::FORMAT.to_le_bytes());
        postcard::to_extend(self, bytes)
            .map_err(|e| Error::Checkpoint { path: path.into(), reason: e.to_string() })
            .and_then(|bytes| crate::durable::write(path, &bytes))
    }

    /// Reads a state written by [`TrainState::save`] of a release with the same [`TrainState::FORMAT`].
    pub fn load(path: &std::path::Path) -> Result<Self, Error> {
        let bytes = std::fs::read(path).map_err(|e| io_error(path, e))?;
        Self::from_bytes(&bytes, path)
    }

    /// Reads the bytes of a state file (`path` names it in errors).
    pub fn from_bytes(bytes: &[u8], path: &std::path::Path) -> Result<Self, Error> {
        let bad = |reason: String| Error::Checkpoint { path: path.into(), reason };
        let Some(rest) = bytes.strip_prefix(STATE_MAGIC) else {
            return Err(bad("not a training state of this release (an earlier release's, or another file)".into()));
        };
        let (format, body) = rest.split_first_chunk::<4>().ok_or_else(|| bad("truncated header".into()))?;
        match u32::from_le_bytes(*format) {
            Self::FORMAT => postcard::from_bytes(body).map_err(|e| bad(format!("not a training state: {e}"))),
            other => Err(bad(format!(
                "training state format {other}, this release reads format {}: resume it with the release that wrote it",
                Self::FORMAT
            ))),
        }
    }
}
