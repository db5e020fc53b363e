//! The eight symmetries of the square grid (the dihedral group of the square): the four rotations by
//! quarter turns, each with or without a mirror.
//!
//! The grid task has no preferred direction: turning or mirroring a field, the rover's window of it
//! and the goal together turns or mirrors the best move the same way. A local observation (a window
//! around the rover and the goal relative to it) and the actions that name directions (the four moves,
//! a high level's window subgoals) therefore map onto each other under each symmetry, which training
//! uses to see every transition in all eight orientations and acting uses to average a network's
//! values over them (see [`crate::agent::symmetric`]).

use super::Move;
use super::sensing::{GOAL_FEATURES, LocalLayout, RING_BLOCKS, RING_SIDE};

/// One symmetry of the square grid: `turns` quarter turns anticlockwise, then a mirror across the
/// vertical axis (x → −x) when `mirror`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Symmetry {
    turns: u8,
    mirror: bool,
}

impl Symmetry {
    /// All eight, the identity first.
    pub const ALL: [Symmetry; 8] = {
        let mut all = [Symmetry { turns: 0, mirror: false }; 8];
        let mut i = 0;
        while i < 8 {
            all[i] = Symmetry { turns: (i % 4) as u8, mirror: i >= 4 };
            i += 1;
        }
        all
    };

    /// The identity.
    pub const IDENTITY: Symmetry = Symmetry { turns: 0, mirror: false };

    /// Where the offset `(dx, dy)` goes.
    pub fn apply(self, dx: i32, dy: i32) -> (i32, i32) {
        let (mut x, mut y) = (dx, dy);
        for _ in 0..self.turns {
            (x, y) = (-y, x);
        }
        if self.mirror { (-x, y) } else { (x, y) }
    }

    /// Where the vector `(x, y)` goes.
    pub fn apply_f32(self, x: f32, y: f32) -> (f32, f32) {
        let (mut x, mut y) = (x, y);
        for _ in 0..self.turns {
            (x, y) = (-y, x);
        }
        if self.mirror { (-x, y) } else { (x, y) }
    }

    /// The move `m` becomes.
    pub fn apply_move(self, m: Move) -> Move {
        let d = self.apply(m.delta().0, m.delta().1);
        Move::ALL.into_iter().find(|n| n.delta() == d).expect("a symmetry maps moves onto moves")
    }

    /// The symmetry that undoes this one.
    pub fn inverse(self) -> Self {
        Self::ALL
            .into_iter()
            .find(|s| {
                let back = |x, y| {
                    let (a, b) = self.apply(x, y);
                    s.apply(a, b)
                };
                back(1, 0) == (1, 0) && back(0, 1) == (0, 1)
            })
            .expect("the group is closed")
    }

    /// Where cell `i` (row-major from the south-west corner) of a square window of radius `r` goes.
    pub fn window_index(self, r: u16, i: usize) -> usize {
        let (r, side) = (r as i32, 2 * r as i32 + 1);
        let (dx, dy) = ((i as i32 % side) - r, (i as i32 / side) - r);
        let (x, y) = self.apply(dx, dy);
        ((y + r) * side + x + r) as usize
    }

    /// Writes into `out` the local observation `input` (of `layout`, as
    /// [`write_local`](super::sensing::write_local) writes it) seen under this symmetry: the window's
    /// cells, every coarse ring's blocks and the crop's cells moved, the goal's offset and direction turned, its distance
    /// kept. Exactly the observation the turned field would give.
    pub fn apply_local(self, layout: LocalLayout, input: &[f32], out: &mut [f32]) {
        assert_eq!(input.len(), layout.dim(), "a local observation of {layout:?}");
        let (r, n, ch) = (layout.window, layout.cells(), layout.channels());
        for i in 0..n {
            let j = self.window_index(r, i);
            for c in 0..ch {
                out[c * n + j] = input[c * n + i];
            }
        }
        let ring = RING_SIDE / 2;
        for group in 0..layout.scales as usize * ch {
            let at = layout.coarse_offset() + group * RING_BLOCKS;
            for b in 0..RING_BLOCKS {
                out[at + self.window_index(ring, b)] = input[at + b];
            }
        }
        let (m, at) = (layout.crop_cells(), layout.crop_offset());
        for i in 0..m {
            let j = self.window_index(layout.crop, i);
            for c in 0..ch {
                out[at + j * ch + c] = input[at + i * ch + c];
            }
        }
        self.apply_goal(layout, input, out);
    }

    /// The goal's features of [`apply_local`](Self::apply_local): its offset and direction turned as
    /// vectors, its distance kept.
    fn apply_goal(self, layout: LocalLayout, input: &[f32], out: &mut [f32]) {
        let g0 = layout.goal_offset();
        let (g, o) = (&input[g0..], &mut out[g0..g0 + GOAL_FEATURES]);
        (o[0], o[1]) = self.apply_f32(g[0], g[1]);
        (o[2], o[3]) = self.apply_f32(g[2], g[3]);
        o[4] = g[4];
    }
}

/// [`Symmetry::apply_local`] of every symmetry on one layout, tabulated: for each symmetry, the input
/// each of the observation's cell and block inputs takes. Turning an observation is then one gather
/// and the goal's few features, instead of a window index worked out per input; symmetric acting turns
/// every observation eight times a decision, which made the index arithmetic an eighth of its time.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LocalTurns {
    layout: LocalLayout,
    /// `from[k][j]`: the input that output `j` (before the goal's features) takes under `Symmetry::ALL[k]`.
    from: Vec<Vec<u32>>,
}

impl LocalTurns {
    /// The table of `layout`, read off [`Symmetry::apply_local`] itself: each input set to its own
    /// index, so that every output says where it came from.
    pub fn new(layout: LocalLayout) -> Self {
        let index: Vec<f32> = (0..layout.dim()).map(|i| i as f32).collect();
        let mut out = vec![0.0; layout.dim()];
        let from = Symmetry::ALL
            .iter()
            .map(|s| {
                s.apply_local(layout, &index, &mut out);
                out[..layout.goal_offset()].iter().map(|&i| i as u32).collect()
            })
            .collect();
        Self { layout, from }
    }

    /// The layout the table is for.
    pub fn layout(&self) -> LocalLayout {
        self.layout
    }

    /// Writes into `out` the observation `input` seen under the symmetry `Symmetry::ALL[k]`: the same as
    /// `Symmetry::ALL[k].apply_local(layout, input, out)`.
    pub fn apply(&self, k: usize, input: &[f32], out: &mut [f32]) {
        assert_eq!(input.len(), self.layout.dim(), "a local observation of {:?}", self.layout);
        for (o, &i) in out.iter_mut().zip(&self.from[k]) {
            *o = input[i as usize];
        }
        Symmetry::ALL[k].apply_goal(self.layout, input, out);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::Cell;
    use crate::world::sensing::{Belief, GoalDistance, Knowledge, View, write_local};

    #[test]
    fn the_eight_are_distinct_and_each_has_an_inverse() {
        let images: std::collections::HashSet<_> =
            Symmetry::ALL.iter().map(|s| (s.apply(1, 0), s.apply(0, 1))).collect();
        assert_eq!(images.len(), 8);
        for s in Symmetry::ALL {
            let t = s.inverse();
            for (x, y) in [(1, 2), (-3, 1), (0, -4)] {
                let (a, b) = s.apply(x, y);
                assert_eq!(t.apply(a, b), (x, y));
            }
            // Moves are permuted, opposites stay opposite.
            let img: std::collections::HashSet<_> = Move::ALL.iter().map(|&m| s.apply_move(m)).collect();
            assert_eq!(img.len(), 4);
            assert_eq!(s.apply_move(Move::Up).delta(), s.apply(0, 1));
        }
        assert_eq!(Symmetry::IDENTITY, Symmetry::ALL[0]);
        assert_eq!(Symmetry::ALL[1].apply(1, 0), (0, 1), "a quarter turn anticlockwise takes east to north");
        assert_eq!(Symmetry::ALL[4].apply(1, 2), (-1, 2), "the mirror flips x");
    }

    /// The table turns an observation as the symmetry does, its goal included, on layouts with and
    /// without the trace and with zero to three rings; every output is written (none left NaN).
    #[test]
    fn tabulated_turns_are_the_symmetries() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        for layout in [
            LocalLayout::window(4),
            LocalLayout { window: 3, scales: 1, trace: false, crop: 0 },
            LocalLayout { window: 4, scales: 2, trace: true, crop: 0 },
            LocalLayout { window: 2, scales: 3, trace: true, crop: 0 },
            LocalLayout { window: 4, scales: 1, trace: true, crop: 7 },
        ] {
            let turns = LocalTurns::new(layout);
            assert_eq!(turns.layout(), layout);
            let input: Vec<f32> = (0..layout.dim()).map(|_| rng.random_range(-1.0..1.0)).collect();
            let (mut want, mut got) = (vec![0.0; layout.dim()], vec![f32::NAN; layout.dim()]);
            for (k, s) in Symmetry::ALL.into_iter().enumerate() {
                s.apply_local(layout, &input, &mut want);
                turns.apply(k, &input, &mut got);
                assert_eq!(got, want, "{layout:?} under {s:?}");
            }
        }
    }

    /// Turning a field, the rover, its trace and the goal together gives exactly the turned observation,
    /// for the window alone, with the trace and the coarse rings, and with a crop wider than the field.
    #[test]
    fn a_turned_observation_is_the_turned_fields_observation() {
        for layout in [
            LocalLayout::window(3),
            LocalLayout { window: 3, scales: 2, trace: true, crop: 0 },
            LocalLayout { window: 3, scales: 1, trace: true, crop: 8 },
        ] {
            turned_observation(layout);
        }
    }

    fn turned_observation(layout: LocalLayout) {
        let size = 11u16;
        let c = size as i32 / 2;
        let rocks = [(6, 5), (5, 8), (2, 3), (7, 7), (9, 5)];
        let unknown = [(4, 4), (8, 6)];
        let (agent, goal) = (Cell::new(5, 5), Cell::new(10, 7));
        let belief_of = |s: Symmetry| {
            let mut b = Belief::new(size, size);
            let at = |x: i32, y: i32| {
                let (a, b) = s.apply(x - c, y - c);
                Cell::new((a + c) as u16, (b + c) as u16)
            };
            for x in 0..size as i32 {
                for y in 0..size as i32 {
                    let k = if rocks.contains(&(x, y)) {
                        Knowledge::Blocked
                    } else if unknown.contains(&(x, y)) {
                        continue;
                    } else {
                        Knowledge::Free
                    };
                    b.mark(at(x, y), k);
                }
            }
            for (x, y) in [(3, 5), (4, 5), (4, 5), (5, 5), (5, 4), (5, 4), (5, 4), (5, 4), (8, 2)] {
                b.visit(at(x, y));
            }
            (b, at(agent.x as i32, agent.y as i32), at(goal.x as i32, goal.y as i32))
        };
        let encode = |s| {
            let (b, a, g) = belief_of(s);
            let mut x = vec![0.0; layout.dim()];
            write_local(&View::capture(&b, a, layout), a, g, GoalDistance::Growing, &mut x);
            x
        };
        let plain = encode(Symmetry::IDENTITY);
        for s in Symmetry::ALL {
            let mut turned = vec![0.0; plain.len()];
            s.apply_local(layout, &plain, &mut turned);
            let want = encode(s);
            for (i, (a, b)) in turned.iter().zip(&want).enumerate() {
                assert!((a - b).abs() < 1e-6, "{s:?}: input {i} is {a}, the turned field gives {b}");
            }
        }
    }
}
