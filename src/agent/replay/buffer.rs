//! The replay buffer: a ring of whole episodes' transitions.

use crate::world::Cell;
use crate::world::env::{Observation, StepInfo};
use crate::world::sensing::View;

/// One stored step.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Transition {
    /// Agent, goal and window before the move.
    pub obs: Observation,
    /// The action taken.
    pub action: u32,
    /// The agent's cell after the move (the achieved goal).
    pub next: Cell,
    /// The window seen after the move, as the rover saw it then (empty unless the observation is local):
    /// relabelling a goal must not recompute it from the true map.
    pub next_view: View,
    /// What the world reported; relabelled rewards are recomputed from it.
    pub info: StepInfo,
    /// The moves that started a shortest way to `obs.goal` over the belief when the move was made (bit
    /// `a` for move `a`; 0 when not labelled): the margin loss's labels (`dqn.teacher`).
    #[serde(default)]
    pub expert: u8,
}

/// A transition with the absolute indices of its episode, `[episode_start, episode_end)`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Stored<T = Transition> {
    /// The transition.
    pub transition: T,
    /// Absolute index of the episode's first transition.
    pub episode_start: u64,
    /// Absolute index one past the episode's last transition.
    pub episode_end: u64,
}

/// A fixed-capacity ring buffer of transitions (moves by default, options, `OptionTransition`s, for
/// the high levels), addressed by absolute index (0 = the first transition ever stored); the oldest are
/// overwritten first.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ReplayBuffer<T = Transition> {
    capacity: usize,
    data: Vec<Stored<T>>,
    total: u64,
}

impl<T: Copy> ReplayBuffer<T> {
    /// An empty buffer of `capacity` transitions (at least one).
    pub fn new(capacity: usize) -> Self {
        let capacity = capacity.max(1);
        Self { capacity, data: Vec::with_capacity(capacity.min(1 << 20)), total: 0 }
    }

    /// Transitions held.
    pub fn len(&self) -> usize {
        self.data.len()
    }

    /// Whether nothing is stored yet.
    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }

    /// Transitions ever stored.
    pub fn total(&self) -> u64 {
        self.total
    }

    /// Absolute index of the oldest transition still held.
    pub fn oldest(&self) -> u64 {
        self.total - self.data.len() as u64
    }

    /// Stores a finished episode, in order.
    pub fn push_episode(&mut self, episode: &[T]) {
        let start = self.total;
        let end = start + episode.len() as u64;
        for &transition in episode {
            let stored = Stored { transition, episode_start: start, episode_end: end };
            if self.data.len() < self.capacity {
                self.data.push(stored);
            } else {
                self.data[(self.total % self.capacity as u64) as usize] = stored;
            }
            self.total += 1;
        }
    }

    /// The transition at absolute index `i`, if still held.
    pub fn get(&self, i: u64) -> Option<&Stored<T>> {
        (i >= self.oldest() && i < self.total).then(|| &self.data[(i % self.capacity as u64) as usize])
    }

    /// A uniformly drawn absolute index of a held transition; `None` when empty.
    pub fn sample_index(&self, rng: &mut impl rand::Rng) -> Option<u64> {
        use rand::RngExt;
        (!self.is_empty()).then(|| self.oldest() + rng.random_range(0..self.data.len() as u64))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn t(x: u16) -> Transition {
        let c = Cell::new(x, 0);
        let obs = Observation::at(c, c);
        Transition { obs, action: 0, next: c, next_view: View::default(), info: StepInfo::default(), expert: 0 }
    }

    #[test]
    fn ring_overwrites_the_oldest_and_keeps_episode_bounds() {
        let mut b = ReplayBuffer::new(4);
        b.push_episode(&[t(0), t(1), t(2)]);
        b.push_episode(&[t(3), t(4)]);
        assert_eq!(b.len(), 4);
        assert_eq!(b.oldest(), 1);
        assert!(b.get(0).is_none());
        let s = b.get(4).unwrap();
        assert_eq!((s.transition.next.x, s.episode_start, s.episode_end), (4, 3, 5));
        assert_eq!(b.get(1).unwrap().episode_end, 3);
    }
}
