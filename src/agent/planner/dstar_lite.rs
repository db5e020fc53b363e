//! D* Lite on the rover's belief map: unknown cells are taken as free, and after every move the cells
//! the sensor newly found blocked repair the plan instead of a search from scratch.
//!
//! The search runs backwards, from the goal, so that the values `g` (moves to the goal) stay valid as
//! the rover (the search's goal) moves; `km` grows by the heuristic distance of each move to keep the
//! queue's keys comparable. Moves are unit-cost between free cells of the 4-connected grid, and the
//! heuristic is the Manhattan distance.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use super::astar::move_between;
use crate::agent::Policy;
use crate::world::env::{Action, Env, Observation};
use crate::world::sensing::{Belief, Knowledge};
use crate::world::{Cell, Move};

const INF: u32 = u32::MAX / 4;

type Key = (u32, u32);

/// D* Lite over a belief map (see the module documentation).
#[derive(Clone, Debug, Default)]
pub struct DStarLite {
    width: u16,
    height: u16,
    /// The map as planned on: blocked cells.
    blocked: Vec<bool>,
    g: Vec<u32>,
    rhs: Vec<u32>,
    /// The key a cell is queued under, if it is.
    queued: Vec<Option<Key>>,
    open: BinaryHeap<Reverse<(Key, u32)>>,
    km: u32,
    start: Cell,
    last: Cell,
    goal: Cell,
    ready: bool,
}

impl DStarLite {
    fn idx(&self, c: Cell) -> usize {
        c.y as usize * self.width as usize + c.x as usize
    }

    /// The cells next to `c` on the map, as a copy (the callers update the search while walking them;
    /// no allocation per expansion).
    fn neighbours(&self, c: Cell) -> impl Iterator<Item = Cell> + use<> {
        let (w, h) = (self.width as i32, self.height as i32);
        Move::ALL.into_iter().filter_map(move |m| {
            let (dx, dy) = m.delta();
            let (x, y) = (c.x as i32 + dx, c.y as i32 + dy);
            (x >= 0 && y >= 0 && x < w && y < h).then(|| Cell::new(x as u16, y as u16))
        })
    }

    /// A move's cost: 1 between cells not known blocked.
    fn cost(&self, a: Cell, b: Cell) -> u32 {
        if self.blocked[self.idx(a)] || self.blocked[self.idx(b)] { INF } else { 1 }
    }

    fn key(&self, c: Cell) -> Key {
        let i = self.idx(c);
        let m = self.g[i].min(self.rhs[i]);
        ((m + self.start.manhattan(c) + self.km).min(INF), m)
    }

    fn queue(&mut self, c: Cell) {
        let i = self.idx(c);
        if self.g[i] != self.rhs[i] {
            let k = self.key(c);
            self.queued[i] = Some(k);
            self.open.push(Reverse((k, i as u32)));
        } else {
            self.queued[i] = None;
        }
    }

    fn update_vertex(&mut self, c: Cell) {
        let i = self.idx(c);
        if c != self.goal {
            let best = self.neighbours(c).map(|n| self.cost(c, n).saturating_add(self.g[self.idx(n)])).min();
            self.rhs[i] = best.unwrap_or(INF).min(INF);
        }
        self.queue(c);
    }

    /// The top of the queue, skipping entries a later update replaced.
    fn top(&mut self) -> Option<(Key, Cell)> {
        while let Some(&Reverse((k, i))) = self.open.peek() {
            if self.queued[i as usize] == Some(k) {
                let c = Cell::new((i % self.width as u32) as u16, (i / self.width as u32) as u16);
                return Some((k, c));
            }
            self.open.pop();
        }
        None
    }

    fn compute_shortest_path(&mut self) {
        while let Some((k_old, u)) = self.top() {
            let s = self.idx(self.start);
            if !(k_old < self.key(self.start) || self.rhs[s] != self.g[s]) {
                break;
            }
            let i = self.idx(u);
            let k_new = self.key(u);
            if k_old < k_new {
                self.queue(u);
            } else if self.g[i] > self.rhs[i] {
                self.g[i] = self.rhs[i];
                self.open.pop();
                self.queued[i] = None;
                for n in self.neighbours(u) {
                    self.update_vertex(n);
                }
            } else {
                self.g[i] = INF;
                for n in self.neighbours(u).chain(std::iter::once(u)) {
                    self.update_vertex(n);
                }
            }
        }
    }

    fn begin(&mut self, belief: &Belief, start: Cell, goal: Cell) {
        let (w, h) = (belief.width(), belief.height());
        let n = w as usize * h as usize;
        (self.width, self.height, self.start, self.last, self.goal, self.km) = (w, h, start, start, goal, 0);
        self.blocked = belief.cells().iter().map(|&k| k == Knowledge::Blocked).collect();
        self.g = vec![INF; n];
        self.rhs = vec![INF; n];
        self.queued = vec![None; n];
        self.open.clear();
        let gi = self.idx(goal);
        self.rhs[gi] = 0;
        self.queue(goal);
        self.ready = true;
        self.compute_shortest_path();
    }

    /// Takes in the cells within `radius` of `at` that the belief now says are blocked and the plan did
    /// not: the edges around each change cost, and the plan is repaired.
    fn sense(&mut self, belief: &Belief, at: Cell, radius: i32) {
        let mut changed = Vec::new();
        for y in (at.y as i32 - radius).max(0)..=(at.y as i32 + radius).min(self.height as i32 - 1) {
            for x in (at.x as i32 - radius).max(0)..=(at.x as i32 + radius).min(self.width as i32 - 1) {
                let c = Cell::new(x as u16, y as u16);
                let i = self.idx(c);
                if !self.blocked[i] && belief.get(c) == Knowledge::Blocked {
                    self.blocked[i] = true;
                    changed.push(c);
                }
            }
        }
        if changed.is_empty() {
            return;
        }
        self.km += self.last.manhattan(self.start);
        self.last = self.start;
        for c in changed {
            for n in self.neighbours(c).chain(std::iter::once(c)) {
                self.update_vertex(n);
            }
        }
        self.compute_shortest_path();
    }

    /// The best neighbour of `c` to move to: least cost plus value. The rover's own cell counts as free
    /// here (in physics a move can end on a cell the rasteriser blocks, and the rover must leave it).
    fn next_from(&self, c: Cell) -> Option<Cell> {
        self.neighbours(c)
            .map(|n| (if self.blocked[self.idx(n)] { INF } else { 1 }.saturating_add(self.g[self.idx(n)]), n))
            .filter(|(v, _)| *v < INF)
            .min_by_key(|&(v, n)| (v, n.manhattan(self.goal)))
            .map(|(_, n)| n)
    }
}

impl Policy for DStarLite {
    fn reset(&mut self) {
        self.ready = false;
    }

    fn act(&mut self, env: &dyn Env, obs: &Observation) -> Action {
        let Some(belief) = env.belief() else {
            // Every world of marsnav keeps a belief; a world without one gives the planner nothing to
            // plan on.
            return 0;
        };
        let radius = env.sensing().map_or(8, |s| s.range.ceil() as i32 + 1);
        if !self.ready || obs.goal != self.goal || (belief.width(), belief.height()) != (self.width, self.height) {
            self.begin(belief, obs.agent, obs.goal);
        } else {
            self.start = obs.agent;
            self.sense(belief, obs.agent, radius);
        }
        self.start = obs.agent;
        match self.next_from(obs.agent).and_then(|n| move_between(obs.agent, n)) {
            Some(m) => m as usize,
            // No path on what is known: towards the goal, which ends the episode one way or another.
            None => {
                let (dx, dy) = (obs.goal.x as i32 - obs.agent.x as i32, obs.goal.y as i32 - obs.agent.y as i32);
                let m = if dx.abs() >= dy.abs() {
                    if dx > 0 { Move::Right } else { Move::Left }
                } else if dy > 0 {
                    Move::Up
                } else {
                    Move::Down
                };
                m as usize
            }
        }
    }

    fn plan(&self) -> Vec<Cell> {
        let mut path = vec![self.start];
        let mut c = self.start;
        let limit = self.width as usize + self.height as usize;
        while c != self.goal && path.len() <= 4 * limit {
            match self.next_from(c) {
                Some(n) => {
                    path.push(n);
                    c = n;
                }
                None => break,
            }
        }
        path
    }
}
