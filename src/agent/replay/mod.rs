//! Experience replay: a ring buffer of whole episodes' transitions ([`ReplayBuffer`]), kept apart from
//! the hindsight relabelling that samples from it ([`sample_her`]).
//!
//! Episodes are committed when they end, so that every stored transition knows where its episode starts
//! and ends (the `future`, `final` and `episode` goal strategies need that). Transitions keep cells, not
//! network inputs: a relabelled goal is a different cell, encoded when the batch is built.

mod buffer;
mod her;

pub use buffer::{ReplayBuffer, Stored, Transition};
pub use her::{GoalStrategy, HerConfig, Sample, goal_index, sample_her};
