//! What training reports as it goes: progress, windows, evaluations, the best policy and the run's state.

use super::curve::WindowStats;
use super::eval::{EpisodeSink, EvalReport};
use super::state::{BestPolicy, TrainState};
use crate::agent::nn::Mlp;
use crate::error::Error;

/// Where training stands, reported after every episode.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Progress {
    /// Episodes done.
    pub episode: u64,
    /// Episodes planned.
    pub episodes: u64,
    /// Environment steps done.
    pub env_steps: u64,
    /// Current ε.
    pub epsilon: f64,
    /// Success rate of the last complete window (of the episodes so far before the first).
    pub window_success: f64,
    /// Seconds since training started.
    pub elapsed_s: f64,
    /// Whether the episode just done reached its goal.
    pub success: bool,
    /// Whether it was a practice episode (not counted in the training figures).
    pub practice: bool,
}

/// Receives training events: progress display, checkpointing, recording.
pub trait TrainObserver {
    /// After every episode.
    fn on_episode(&mut self, _progress: &Progress) {}
    /// After every window of the training curve.
    fn on_window(&mut self, _window: &WindowStats) {}
    /// After every greedy evaluation (periodic and final), with the networks evaluated (level 0 first).
    fn on_eval(&mut self, _episode: u64, _report: &EvalReport, _nets: &[Mlp]) -> Result<(), Error> {
        Ok(())
    }
    /// After an evaluation that beats every one before it, and once as a resumed run starts (with the
    /// best of the run so far, which an evaluation after the saved state may have displaced).
    fn on_best(&mut self, _best: &BestPolicy) -> Result<(), Error> {
        Ok(())
    }
    /// Asked as training episode `episode` (1-based) starts: where to report its moves, if anywhere.
    fn train_sink(&mut self, _episode: u64) -> Option<&mut dyn EpisodeSink> {
        None
    }
    /// Asked as the evaluation after `episode` training episodes starts: where to report its episodes.
    fn eval_sink(&mut self, _episode: u64) -> Option<&mut dyn EpisodeSink> {
        None
    }
    /// After every periodic evaluation and when stopped early: the whole state of the run, from which
    /// [`train_from`](super::train_from) continues exactly.
    fn on_state(&mut self, _state: &TrainState) -> Result<(), Error> {
        Ok(())
    }
}

/// An observer that ignores everything.
pub struct Quiet;
impl TrainObserver for Quiet {}
