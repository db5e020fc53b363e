//! Recordings for the Rerun viewer: the terrain, episodes on the grid and in physics, the value map, the
//! training metrics and a text log, under stable entity paths.
//!
//! Entity paths (all in metres, x east, y north; `world` carries a static transform that flips y, since
//! Rerun's 2-D views draw +y downwards):
//!
//! | path | what | when |
//! |---|---|---|
//! | `world/terrain/boundary` | the field's edge | static |
//! | `world/terrain/rocks/obstacle`, `world/terrain/rocks/low` | rock outlines: obstacles, and rocks driven over | static |
//! | `world/terrain/craters` | crater discs (impassable interior) and rims | static |
//! | `world/terrain/sand` | sand patch outlines, labelled with their slip | static |
//! | `world/terrain/blocked` | the grid's blocked cells | static |
//! | `world/terrain/start` | the start | static |
//! | `world/values` | the low level's max-Q for the episode's goal, one disc per free cell | each recorded training episode |
//! | `world/{train,eval,grid,physics}/goal` | the episode's goal | per episode |
//! | `world/{…}/rover` | the rover's footprint (rotated), labelled with the move and its outcome | per move |
//! | `world/{…}/path` | the cells' centres (grid) or poses (physics) so far | per move |
//! | `world/{…}/subgoals` | the subgoals under way, labelled with the level that chose them | per move |
//! | `world/{…}/contacts` | contact points (physics) | per contact |
//! | `metrics/train/{success,collision,timeout,epsilon,loss,subgoal}` | per window of training episodes (`subgoal`: the hierarchies' share of level 1's subgoals reached) | per window |
//! | `metrics/eval/{success,spl}` | greedy evaluations | per evaluation |
//! | `log` | one line per recorded episode: where it went and how it ended | per episode |
//!
//! Timelines: `episode` (the training episode; for evaluation episodes, the training episode after which
//! the evaluation ran), `eval_episode` (running number of evaluation episodes), `step` (moves within an
//! episode) and `sim_time` (simulated seconds, physics). The recording opens with a map view beside the
//! metric plots and the log (its default blueprint).

mod episode;
mod run;
mod stream;
mod terrain;

pub use episode::EpisodeLogger;
pub use run::{RecordSetup, RunRecorder};
pub use stream::{APP_ID, Layout, Viewer, check_viewer_url, open};
pub use terrain::log_terrain;
