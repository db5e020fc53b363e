//! The navigation task on a terrain, and how an observation becomes a network input.

use serde::{Deserialize, Serialize};

use crate::error::Error;
use crate::names::named;
use crate::world::sensing::{SensingConfig, View, write_local};
use crate::world::terrain::Terrain;
use crate::world::{Cell, DistanceField};

/// What the agent observes: its own cell (the achieved goal), the goal cell and, under the local
/// encoding, the window of its belief map it saw from there.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Observation {
    /// The agent's cell; also the achieved goal.
    pub agent: Cell,
    /// The desired goal.
    pub goal: Cell,
    /// The belief's window around `agent` when the agent was there (empty unless the encoding is
    /// [`ObsEncoding::Local`]). It does not depend on the goal, so relabelling a goal keeps it.
    pub view: View,
}

impl Observation {
    /// The agent at `agent` with goal `goal`, no window.
    pub fn at(agent: Cell, goal: Cell) -> Self {
        Self { agent, goal, view: View::default() }
    }

    /// The same observation for another goal.
    pub fn with_goal(self, goal: Cell) -> Self {
        Self { goal, ..self }
    }
}

named! {
    /// How an observation becomes the network's input. `coords` and `one-hot` carry exactly the two
    /// cells (and so are bound to one map size); `local` carries what the rover sensed around it and
    /// where the goal lies from it, the same size on every map.
    #[derive(Default)]
    pub enum ObsEncoding ("observation") {
        /// The paper's: agent x, y and goal x, y, each scaled to [−1, 1] (4 inputs).
        Coords = "coords",
        /// Agent column, agent row, goal column and goal row, each one-hot (2·(width + height) inputs):
        /// the network no longer has to carve cell boundaries out of a continuous coordinate, and learns
        /// the obstacles' effect on values several times faster (see docs/results.md).
        #[default]
        OneHot = "one-hot",
        /// The belief's window of radius r around the rover (blocked, unknown per cell) and the goal
        /// relative to it (see [`crate::world::sensing::write_local`]): `2·(2r + 1)² + 5` inputs on any
        /// map.
        Local = "local",
    }
}

impl ObsEncoding {
    /// Whether the network input depends on the map's size (a policy then runs only on maps of the
    /// size it was trained on).
    pub fn is_map_bound(self) -> bool {
        self != ObsEncoding::Local
    }
}

/// The navigation task on a terrain: the start, the reachable goal set, the step limit and the
/// shortest-path lengths from the start (for SPL).
#[derive(Clone, Debug)]
pub struct Task {
    /// The terrain.
    pub terrain: Terrain,
    /// Free cells reachable from the start, the start excluded: the goal set.
    pub goals: Vec<Cell>,
    /// Free cells that cannot be reached from the start; left out of the goal set.
    pub unreachable: Vec<Cell>,
    /// Steps per episode: length + width of the map.
    pub step_limit: u32,
    from_start: DistanceField,
}

impl Task {
    /// The task on `terrain`; fails when no free cell besides the start can be reached.
    pub fn new(terrain: Terrain) -> Result<Self, Error> {
        let from_start = terrain.grid.distances_from(terrain.start);
        let goals: Vec<Cell> = from_start.reachable().filter(|&c| c != terrain.start).collect();
        let g = &terrain.grid;
        let unreachable =
            (0..g.len()).map(|i| g.cell(i)).filter(|&c| !g.is_blocked(c) && from_start.get(c).is_none()).collect();
        if goals.is_empty() {
            return Err(Error::NoGoals { name: terrain.name.clone() });
        }
        let step_limit = terrain.step_limit();
        Ok(Self { terrain, goals, unreachable, step_limit, from_start })
    }

    /// The goal of an episode: `fixed` when given (it must be in the goal set), else one drawn uniformly
    /// from the goal set with `rng`.
    pub fn choose_goal(&self, fixed: Option<Cell>, rng: &mut impl rand::Rng) -> Result<Cell, Error> {
        use rand::RngExt;
        match fixed {
            Some(g) => self.check_goal(g),
            None => Ok(self.goals[rng.random_range(0..self.goals.len())]),
        }
    }

    /// `goal` when it is in the goal set, else the error that says why not: off the field, a blocked
    /// cell, the start, or a free cell the start cannot reach.
    pub fn check_goal(&self, goal: Cell) -> Result<Cell, Error> {
        let g = &self.terrain.grid;
        let why = if !g.contains(goal) {
            format!("goal {goal} lies off the {}×{} field", g.width(), g.height())
        } else if g.is_blocked(goal) {
            format!("goal {goal} is a blocked cell")
        } else if goal == self.terrain.start {
            format!("goal {goal} is the start")
        } else if self.shortest_path(goal).is_none() {
            format!("goal {goal} is a free cell the start cannot reach")
        } else {
            return Ok(goal);
        };
        Err(Error::Terrain { name: self.terrain.name.clone(), reason: why })
    }

    /// Where an episode towards `goal` starts: the task's start, or `fixed` when it is a free cell
    /// reachable from there other than `goal`.
    pub fn choose_start(&self, fixed: Option<Cell>, goal: Cell) -> Result<Cell, Error> {
        match fixed {
            None => Ok(self.terrain.start),
            // The start is its own shortest path, of length 0.
            Some(s) if s != goal && self.shortest_path(s).is_some() => Ok(s),
            Some(s) => Err(Error::Terrain {
                name: self.terrain.name.clone(),
                reason: format!(
                    "start {s} is not a free cell reachable from the task's start, other than the goal {goal}"
                ),
            }),
        }
    }

    /// Moves along a shortest path from the start to `goal`; `None` when unreachable.
    pub fn shortest_path(&self, goal: Cell) -> Option<u32> {
        self.from_start.get(goal)
    }

    /// Length of the network input of `encoding` on this task's map (the local encoding's depends on
    /// `sensing.window`).
    pub fn obs_dim(&self, encoding: ObsEncoding, sensing: &SensingConfig) -> usize {
        let g = &self.terrain.grid;
        match encoding {
            ObsEncoding::Coords => 4,
            ObsEncoding::OneHot => 2 * (g.width() as usize + g.height() as usize),
            ObsEncoding::Local => sensing.layout().dim(),
        }
    }

    /// Writes the network input of `obs` under `encoding` into `out` (`obs_dim` values; the local
    /// encoding reads the observation's window, and `sensing.goal_distance`).
    pub fn encode(&self, encoding: ObsEncoding, sensing: &SensingConfig, obs: &Observation, out: &mut [f32]) {
        match encoding {
            ObsEncoding::Local => write_local(&obs.view, obs.agent, obs.goal, sensing.goal_distance, out),
            ObsEncoding::Coords => self.encode_coords(obs, out),
            ObsEncoding::OneHot => {
                let w = self.terrain.grid.width() as usize;
                let h = self.terrain.grid.height() as usize;
                out.fill(0.0);
                out[obs.agent.x as usize] = 1.0;
                out[w + obs.agent.y as usize] = 1.0;
                out[w + h + obs.goal.x as usize] = 1.0;
                out[2 * w + h + obs.goal.y as usize] = 1.0;
            }
        }
    }

    /// The paper's observation vector: agent and goal cell, each coordinate scaled to [−1, 1].
    fn encode_coords(&self, obs: &Observation, out: &mut [f32]) {
        let sx = 2.0 / (self.terrain.grid.width().max(2) - 1) as f32;
        let sy = 2.0 / (self.terrain.grid.height().max(2) - 1) as f32;
        out[0] = obs.agent.x as f32 * sx - 1.0;
        out[1] = obs.agent.y as f32 * sy - 1.0;
        out[2] = obs.goal.x as f32 * sx - 1.0;
        out[3] = obs.goal.y as f32 * sy - 1.0;
    }
}

#[cfg(test)]
mod tests {
    use rand::SeedableRng;

    use super::*;
    use crate::world::terrain::parse_ascii;

    /// A named goal is taken when it is in the goal set, and otherwise refused with the reason.
    #[test]
    fn a_named_goal_is_checked_with_its_reason() {
        // North row first: (1, 1) is blocked, and (3, 2) is free but walled off by (2, 2) and (3, 1).
        let terrain = parse_ascii("..#.\n.#.#\nS..#\n", "t").unwrap();
        let task = Task::new(terrain).unwrap();
        assert_eq!(task.check_goal(Cell::new(0, 2)).unwrap(), Cell::new(0, 2));
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
        assert_eq!(task.choose_goal(Some(Cell::new(2, 0)), &mut rng).unwrap(), Cell::new(2, 0));
        for (goal, why) in [
            (Cell::new(4, 0), "lies off the 4×3 field"),
            (Cell::new(1, 1), "is a blocked cell"),
            (Cell::new(0, 0), "is the start"),
            (Cell::new(3, 2), "is a free cell the start cannot reach"),
        ] {
            let e = task.check_goal(goal).unwrap_err().to_string();
            assert!(e.contains(&format!("goal {goal} {why}")), "{goal}: {e}");
            assert!(task.choose_goal(Some(goal), &mut rng).is_err());
        }
    }
}
