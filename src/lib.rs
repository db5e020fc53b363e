//! marsnav: training and checking map-less navigation policies for a Mars rover.
//!
//! The modules follow the data flow:
//! [`terrain`] (files, bundled maps, continuous fields and their rasterisation) → [`grid`] (cells, moves,
//! shortest paths) and [`physics`] (the rapier2d rover) → [`env`](mod@env) (the episode contract, the grid world
//! and the physics world's discrete-action wrapper) → [`agent`] (the DQN learner and its [`nn`]
//! Q-network, fed by [`replay`] with hindsight relabelling) → [`train`] and [`eval`] → [`report`]
//! (summary, curves, plots), tied together on disk by [`run`], with [`transfer`] comparing one policy in
//! both worlds and [`reproduce`] rerunning the paper's tables; [`config`] holds every hyper-parameter. The
//! `marsnav` binary is a thin command line over these calls.
//!
//! ```no_run
//! use std::sync::atomic::AtomicBool;
//! use marsnav::{config::{Algo, TrainConfig}, env::GridEnv, terrain::Terrain, train::{train, Quiet}};
//!
//! let terrain = Terrain::bundled("paper-10x10")?;
//! let mut env = GridEnv::new(terrain, 0)?;
//! let cfg = TrainConfig { algo: Algo::DqnHer, episodes: 3_000, ..TrainConfig::default() };
//! let run = train(&mut env, &cfg, &mut Quiet, &AtomicBool::new(false))?;
//! println!("greedy success {:.2}", run.final_eval.stats.success_rate);
//! # Ok::<(), marsnav::Error>(())
//! ```

pub mod agent;
pub mod config;
pub mod env;
pub mod error;
pub mod eval;
pub mod grid;
pub mod nn;
pub mod physics;
#[cfg(feature = "rerun")]
pub mod record;
pub mod replay;
pub mod report;
pub mod reproduce;
pub mod run;
pub mod terrain;
pub mod train;
pub mod transfer;

pub use error::{Error, Result};
