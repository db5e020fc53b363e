//! Training and evaluation: every algorithm of marsnav on any [`Env`](crate::world::env::Env), and the
//! greedy evaluation of what it learned.
//!
//! [`TrainConfig`] holds every hyper-parameter with its default; [`train`] runs the loop of
//! `training.rs` top to bottom, the per-move work of the learners is in `trainer.rs`; a [`TrainObserver`]
//! sees progress, windows of the [curve](WindowStats), evaluations and the run's [state](TrainState),
//! from which [`train_from`] continues exactly. [`evaluate`] runs a [`Policy`](crate::agent::Policy)
//! greedily over a set of goals.

mod config;
mod curve;
mod eval;
mod observer;
mod practice;
mod state;
mod trainer;
mod training;

pub use config::{Algo, EnvKind, PoolConfig, RecordConfig, TrainConfig, merge_toml, set_key};
pub use curve::WindowStats;
pub use eval::{EpisodeResult, EpisodeSink, EvalReport, EvalStats, evaluate, evaluate_with};
pub use observer::{Progress, Quiet, TrainObserver};
pub use practice::PracticeConfig;
pub use state::{BestPolicy, RunLog, TrainState};
pub use training::{TrainRun, hierarchy_of, train, train_from};
