//! A* on the true map: the oracle every other policy is measured against.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use crate::agent::Policy;
use crate::world::env::{Action, Env, Observation};
use crate::world::{Cell, Grid, Move};

/// A shortest 4-connected path from `from` to `to` on `grid` (both ends included) by A* with the
/// Manhattan distance, which never overestimates on a grid of unit moves; `None` when unreachable.
/// Ties go to the larger cost-so-far, so that the search runs straight at the goal on open ground.
pub fn astar_path(grid: &Grid, from: Cell, to: Cell) -> Option<Vec<Cell>> {
    if grid.is_blocked(from) || grid.is_blocked(to) {
        return None;
    }
    let n = grid.len();
    let mut g = vec![u32::MAX; n];
    let mut parent = vec![u32::MAX; n];
    let mut open = BinaryHeap::new();
    g[grid.index(from)] = 0;
    open.push((Reverse(from.manhattan(to)), 0u32, from));
    while let Some((Reverse(_), cost, c)) = open.pop() {
        let i = grid.index(c);
        if cost > g[i] {
            continue;
        }
        if c == to {
            let mut path = vec![to];
            let mut j = i;
            while parent[j] != u32::MAX {
                j = parent[j] as usize;
                path.push(grid.cell(j));
            }
            path.reverse();
            return Some(path);
        }
        for m in Move::ALL {
            let Some(next) = grid.neighbour(c, m).filter(|&x| !grid.is_blocked(x)) else { continue };
            let k = grid.index(next);
            if cost + 1 < g[k] {
                g[k] = cost + 1;
                parent[k] = i as u32;
                open.push((Reverse(cost + 1 + next.manhattan(to)), cost + 1, next));
            }
        }
    }
    None
}

/// The move from `from` to the adjacent `to`.
pub(super) fn move_between(from: Cell, to: Cell) -> Option<Move> {
    Move::ALL.into_iter().find(|m| {
        let (dx, dy) = m.delta();
        from.x as i32 + dx == to.x as i32 && from.y as i32 + dy == to.y as i32
    })
}

/// A* on the env's true map, replanned whenever the agent is off its plan (a physics move can end
/// elsewhere than planned).
#[derive(Clone, Debug, Default)]
pub struct AStar {
    plan: Vec<Cell>,
    /// Position along `plan` of the agent's cell.
    at: usize,
}

impl Policy for AStar {
    fn reset(&mut self) {
        self.plan.clear();
        self.at = 0;
    }

    fn act(&mut self, env: &dyn Env, obs: &Observation) -> Action {
        if self.plan.get(self.at) != Some(&obs.agent) || self.plan.last() != Some(&obs.goal) {
            self.plan = astar_path(&env.task().terrain.grid, obs.agent, obs.goal).unwrap_or_default();
            self.at = 0;
        }
        let next = self.plan.get(self.at + 1).copied();
        self.at += 1;
        next.and_then(|n| move_between(obs.agent, n)).map_or(0, |m| m as usize)
    }

    fn plan(&self) -> Vec<Cell> {
        self.plan.get(self.at.saturating_sub(1)..).map_or_else(Vec::new, <[Cell]>::to_vec)
    }
}
