//! Training and evaluation: every algorithm of marsnav on any [`Env`](crate::world::env::Env), and the
//! greedy evaluation of what it learned.
//!
//! [`TrainConfig`] holds every hyper-parameter with its default; [`train`] runs the loop of
//! `training.rs` top to bottom, the per-move work of the learners is in `trainer.rs`; a [`TrainObserver`]
//! sees progress, windows of the [curve](WindowStats), evaluations and the run's [state](TrainState),
//! from which [`train_from`] continues exactly. [`evaluate`] runs a [`Policy`](crate::agent::Policy)
//! greedily over a set of goals.
//!
//! The flat algorithms (DQN, DQN-SHAPE, DQN-HER) are the low level alone; H-DQN and GDH-DQN put the levels of
//! [`hierarchy`](crate::agent::hierarchy) above it. Per episode: reset with a random reachable goal; at every
//! move, let the [`OptionStack`](crate::agent::hierarchy::OptionStack) end the options that are over and
//! choose new subgoals (ε-greedy over the valid cells), then move ε-greedily towards the current subgoal (the
//! goal itself for the flat algorithms) until the goal, a collision or the step limit. Every level counts its
//! own decisions: after every `train_freq` of them (once `learning_starts` have passed) it draws a batch from
//! its replay buffer (relabelled by HER at the low level for `dqn-her` and `gdh-dqn`, shaped for `dqn-shape`;
//! relabelled in hindsight, [`OptionTransition`](crate::agent::hierarchy::OptionTransition) at the high
//! levels) and takes a gradient step, and every `target_update_interval` it updates its target network. A
//! level's episode (the moves under one subgoal, the subgoals under one subgoal of the level above, or the
//! whole episode) goes into its buffer when it ends. Every `window` episodes the windowed rates are recorded,
//! every `eval_every` episodes the greedy policy is evaluated on every reachable goal, and once more at the
//! end.

mod agreement;
mod config;
mod curve;
mod detour;
mod eval;
mod explore;
mod observer;
mod practice;
mod resolved;
mod state;
mod subgoals;
mod teacher;
mod teacher_moves;
mod trainer;
mod training;
mod updates;

pub use crate::agent::Algo;
pub use crate::settings::{Assignment, merge_toml, set_key, set_keys, set_values};
pub use crate::world::env::EnvKind;
pub use agreement::{Agreement, AgreementCount, AgreementSink};
pub use config::{PoolConfig, RecordConfig, TrainConfig};
pub use curve::WindowStats;
pub use detour::{DETOUR_BANDS, DetourBand, DetourStats, by_detour};
pub use eval::{
    EpisodeResult, EpisodeSink, EvalPlan, EvalReport, EvalStats, Sensed, eval_plan, evaluate, evaluate_plan,
    evaluate_with,
};
pub use observer::{Progress, Quiet, TrainObserver};
pub use practice::PracticeConfig;
pub use resolved::RunConfig;
pub use state::{BestPolicy, RunLog, TrainState};
pub use subgoals::{SubgoalCounts, SubgoalStats};
pub use teacher_moves::{ReplacedMoves, TeacherMoves};
pub use training::{TrainRun, hierarchy_of, train, train_from};
