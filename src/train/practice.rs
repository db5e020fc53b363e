//! Practice episodes: a curriculum over the goals, and exploring starts.

use rand::RngExt;
use serde::{Deserialize, Serialize};

use crate::error::Error;
use crate::world::{Cell, CellFrame};

/// Practice episodes: a share of the training episodes draws its goal towards the goals the run reaches
/// least often, instead of uniformly from the task's goal set (a curriculum over goals), and may start
/// anywhere (exploring starts). They train every level like any other episode; the training curve and
/// its rates count the task's episodes only, so that they stay comparable with runs without practice.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PracticeConfig {
    /// Share of the episodes that practise (0: none, every goal uniform as in the paper).
    pub fraction: f64,
    /// Step of each goal's running success estimate towards an episode's outcome on it.
    pub rate: f32,
    /// Lowest weight of a goal in the practice draw (a goal estimated as always reached keeps this).
    pub floor: f32,
    /// Whether a practice episode starts from a cell drawn uniformly among the reachable ones (the task's
    /// start included, its goal not) instead of the task's start: experience around the far goals from
    /// every side, where episodes from the start seldom get. Such episodes leave the goals' success
    /// estimates alone, which are the task's. Without practice episodes (`fraction` 0) it changes nothing.
    pub random_start: bool,
}

impl Default for PracticeConfig {
    fn default() -> Self {
        Self { fraction: 0.0, rate: 0.2, floor: 0.02, random_start: false }
    }
}

impl PracticeConfig {
    /// Checks ranges.
    pub fn validate(&self) -> Result<(), Error> {
        if !(0.0..1.0).contains(&self.fraction) {
            return Err(Error::Config(format!(
                "practice.fraction must lie in [0, 1) (some episodes must follow the task), got {}",
                self.fraction
            )));
        }
        if !(self.rate > 0.0 && self.rate <= 1.0) {
            return Err(Error::Config(format!("practice.rate must lie in (0, 1], got {}", self.rate)));
        }
        if !(self.floor > 0.0 && self.floor <= 1.0) {
            return Err(Error::Config(format!("practice.floor must lie in (0, 1], got {}", self.floor)));
        }
        Ok(())
    }

    /// A practice goal among `goals`: drawn with weight `1 − s` (at least [`floor`](Self::floor)), `s`
    /// the goal's running success estimate in `estimate` (per slot of `frame`; 0 for a goal never tried).
    pub fn goal(&self, goals: &[Cell], frame: &CellFrame, estimate: &[f32], rng: &mut impl rand::Rng) -> Cell {
        let weight = |c: &Cell| (1.0f32 - estimate[frame.index(*c)]).max(self.floor) as f64;
        let total: f64 = goals.iter().map(weight).sum();
        let mut r = rng.random_range(0.0..total);
        for c in goals {
            let w = weight(c);
            if r < w {
                return *c;
            }
            r -= w;
        }
        *goals.last().expect("a task has goals")
    }

    /// A practice start for an episode towards `goal`: uniform among `goals` and `start` (the task's
    /// goal set and its start), other than `goal`.
    pub fn start(&self, goals: &[Cell], start: Cell, goal: Cell, rng: &mut impl rand::Rng) -> Cell {
        // `goals` holds every reachable cell but the start: index `goals.len()` stands for the start.
        loop {
            let i = rng.random_range(0..=goals.len());
            let cell = goals.get(i).copied().unwrap_or(start);
            if cell != goal {
                return cell;
            }
        }
    }

    /// Moves `goal`'s estimate in `estimate` (per slot of `frame`) towards an episode's outcome on it.
    pub fn update(&self, estimate: &mut [f32], frame: &CellFrame, goal: Cell, success: bool) {
        let s = &mut estimate[frame.index(goal)];
        *s += self.rate * (success as u8 as f32 - *s);
    }
}
