//! marsnav: training and checking map-less navigation policies for a Mars rover.
//!
//! The modules follow the data flow, each importing only those before it:
//!
//! | module | what it holds |
//! |---|---|
//! | [`world`] | the grid of 3 m cells, [terrains](world::terrain) (files, bundled maps, generated Mars-like fields), the rapier2d [physics](world::physics) rover, and the [`env`](world::env) contract both worlds keep |
//! | [`agent`] | the learners: the Q-network ([`agent::nn`]), replay with hindsight ([`agent::replay`]), the DQN learner, the [hierarchy](agent::hierarchy) above it, saved policies |
//! | [`train`] | every hyper-parameter ([`train::TrainConfig`]), the training loop ([`train::train`]) and greedy evaluation ([`train::evaluate`]) |
//! | [`output`] | results as files and pictures: `summary.json`, curves, tables, plots, Rerun recordings |
//! | [`usecase`] | what a user asks for: a run folder, several seeds, a saved policy's evaluation, the transfer check, the paper's tables, a recording of a policy |
//!
//! [`error`] is shared by all, and [`durable`] writes every file that a later command reads, whole or
//! not at all. The `marsnav` binary is a thin command line over [`usecase`] and
//! [`output`]. Train DQN-HER on the bundled 10×10 map and evaluate the policy greedily on every
//! reachable goal:
//!
//! ```
//! use std::sync::atomic::AtomicBool;
//! use marsnav::train::{Algo, Quiet, TrainConfig, train};
//! use marsnav::world::{env::GridEnv, terrain::Terrain};
//!
//! let terrain = Terrain::bundled("paper-10x10")?;
//! let mut env = GridEnv::new(terrain, 0)?;
//! let cfg = TrainConfig { algo: Algo::DqnHer, episodes: 300, eval_every: 0, ..TrainConfig::default() };
//! let run = train(&mut env, &cfg, &mut Quiet, &AtomicBool::new(false))?;
//! let eval = &run.final_eval.stats;
//! assert_eq!(eval.goals, 75);
//! println!("greedy success {:.2}, SPL {:.3}", eval.success_rate, eval.spl);
//! # Ok::<(), marsnav::Error>(())
//! ```

pub mod agent;
pub mod durable;
pub mod error;
pub mod names;
pub mod output;
pub mod settings;
pub mod train;
pub mod usecase;
pub mod world;

pub use error::{Error, Result};
