//! A local network's values averaged over the grid's eight symmetries.
//!
//! A local observation turned by a [`Symmetry`] is the observation of the turned field, and the action
//! that is best there is the turned best action. A network trained on a few hundred fields still
//! prefers some directions to others by chance; averaging `Q(T·s, T·a)` over the eight `T` gives values
//! that have no preferred direction, whatever the network learned. The cost is eight forward passes a
//! decision.

use rand::{Rng, RngExt};

use super::dqn::Batch;
use super::hierarchy::SubgoalSpace;
use super::nn::{Mlp, SingleBuffer};
use crate::world::Move;
use crate::world::sensing::{LocalLayout, RING_BLOCKS, RING_SIDE};
use crate::world::symmetry::{LocalTurns, Symmetry};

/// How a network's outputs name directions, so that they turn with its input.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ActionFrame {
    /// The four moves, in [`Move`] order.
    Moves,
    /// The cells of a square window of radius `radius` around the agent, row-major from the
    /// south-west (a high level's window subgoals).
    Window {
        /// Half the window's side.
        radius: u16,
    },
    /// A window's cells, then the blocks of `scales` coarse rings, each row-major from the south-west
    /// (a high level's far subgoals, [`SubgoalSpace::Rings`]).
    Rings {
        /// Half the window's side.
        radius: u16,
        /// Coarse rings.
        scales: u8,
    },
}

impl ActionFrame {
    /// The frame of a high level's subgoals; `None` for a space over the whole map, which no symmetry
    /// of the rover's surroundings turns.
    pub fn of_space(space: &SubgoalSpace) -> Option<Self> {
        match *space {
            SubgoalSpace::Window { radius, .. } => Some(ActionFrame::Window { radius }),
            SubgoalSpace::Rings { radius, scales, .. } => Some(ActionFrame::Rings { radius, scales }),
            SubgoalSpace::Map { .. } => None,
        }
    }

    /// The action `a` becomes under `s`.
    pub fn apply(self, s: Symmetry, a: usize) -> usize {
        match self {
            ActionFrame::Moves => s.apply_move(Move::ALL[a]) as usize,
            ActionFrame::Window { radius } => s.window_index(radius, a),
            ActionFrame::Rings { radius, .. } => {
                let window = (2 * radius as usize + 1).pow(2);
                match a.checked_sub(window) {
                    None => s.window_index(radius, a),
                    // Blocks turn within their ring as the cells of a window of radius RING_SIDE / 2.
                    Some(far) => {
                        let (ring, b) = (far / RING_BLOCKS, far % RING_BLOCKS);
                        window + ring * RING_BLOCKS + s.window_index(RING_SIDE / 2, b)
                    }
                }
            }
        }
    }

    /// Number of actions.
    pub fn n_actions(self) -> usize {
        match self {
            ActionFrame::Moves => Move::ALL.len(),
            ActionFrame::Window { radius } => (2 * radius as usize + 1).pow(2),
            ActionFrame::Rings { radius, scales } => (2 * radius as usize + 1).pow(2) + scales as usize * RING_BLOCKS,
        }
    }
}

/// Scratch space for the symmetrised values of one network, with the symmetries' action on its inputs
/// and outputs tabulated once.
#[derive(Clone, Debug)]
pub struct SymmetricValues {
    turns: LocalTurns,
    /// `actions[k][a]`: the action `a` becomes under `Symmetry::ALL[k]`.
    actions: Vec<Vec<u32>>,
    turned: Vec<f32>,
    mean: Vec<f32>,
}

impl SymmetricValues {
    /// For a network of local inputs of `layout` whose outputs are `actions`.
    pub fn new(layout: LocalLayout, actions: ActionFrame) -> Self {
        let n = actions.n_actions();
        let table = Symmetry::ALL.iter().map(|&s| (0..n).map(|a| actions.apply(s, a) as u32).collect()).collect();
        Self { turns: LocalTurns::new(layout), actions: table, turned: vec![0.0; layout.dim()], mean: vec![0.0; n] }
    }

    /// The mean over the eight symmetries `T` of `net`'s value of `T·a` at `T·input`, for every action
    /// `a` (in `input`'s frame).
    pub fn q_values(&mut self, net: &Mlp, buf: &mut SingleBuffer, input: &[f32]) -> &[f32] {
        debug_assert_eq!(net.n_outputs(), self.mean.len());
        self.mean.fill(0.0);
        for (k, to) in self.actions.iter().enumerate() {
            self.turns.apply(k, input, &mut self.turned);
            let q = net.forward_one(&self.turned, buf);
            for (m, &a) in self.mean.iter_mut().zip(to) {
                *m += q[a as usize];
            }
        }
        self.mean.iter_mut().for_each(|m| *m /= Symmetry::ALL.len() as f32);
        &self.mean
    }
}

/// Turns every transition of `batch` (local inputs of the layout `turns` tabulates, actions named as
/// `actions` says) by a symmetry drawn from `rng`: its inputs before and after the move, its action
/// and the actions valid after it. A turned transition is one the turned field would have given, so
/// the learner sees each of its experiences in all eight orientations over training.
pub fn turn_batch(
    batch: &mut Batch,
    turns: &LocalTurns,
    actions: ActionFrame,
    rng: &mut impl Rng,
    scratch: &mut Vec<f32>,
) {
    let n = batch.len();
    if n == 0 {
        return;
    }
    let dim = batch.obs.len() / n;
    let n_actions = actions.n_actions();
    scratch.resize(dim.max(n_actions), 0.0);
    for i in 0..n {
        let k = rng.random_range(0..Symmetry::ALL.len());
        let s = Symmetry::ALL[k];
        if s == Symmetry::IDENTITY {
            continue;
        }
        for rows in [&mut batch.obs, &mut batch.next_obs] {
            let row = &mut rows[i * dim..(i + 1) * dim];
            turns.apply(k, row, &mut scratch[..dim]);
            row.copy_from_slice(&scratch[..dim]);
        }
        batch.actions[i] = actions.apply(s, batch.actions[i]);
        if let Some(labels) = batch.experts.get_mut(i).filter(|l| **l != 0) {
            let turned = (0..n_actions.min(8)).filter(|&a| *labels & (1 << a) != 0).map(|a| 1u8 << actions.apply(s, a));
            *labels = turned.fold(0, |m, b| m | b);
        }
        if !batch.next_valid.is_empty() {
            let row = &mut batch.next_valid[i * n_actions..(i + 1) * n_actions];
            for (a, v) in row.iter().enumerate() {
                scratch[a] = *v as u8 as f32;
            }
            for a in 0..n_actions {
                row[actions.apply(s, a)] = scratch[a] > 0.5;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    use super::*;
    use crate::world::Cell;
    use crate::world::sensing::{Belief, Knowledge, View};

    /// The averaged values turn with the observation: `Q̄(T·s)[T·a] = Q̄(s)[a]` for every symmetry,
    /// whatever the weights, while the network's own values do not.
    fn check_equivariant(frame: ActionFrame) {
        let r = LocalLayout { window: 2, scales: 2, trace: true, crop: 0 };
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let net = Mlp::new(&[r.dim(), 16, frame.n_actions()], &mut rng);
        let mut buf = net.single_buffer();
        let x: Vec<f32> = (0..r.dim()).map(|_| rng.random_range(-1.0..1.0)).collect();
        let mut sym = SymmetricValues::new(r, frame);
        let base = sym.q_values(&net, &mut buf, &x).to_vec();
        let mut turned = vec![0.0; x.len()];
        let mut plain_differs = false;
        for s in Symmetry::ALL {
            s.apply_local(r, &x, &mut turned);
            let q = sym.q_values(&net, &mut buf, &turned).to_vec();
            for (a, want) in base.iter().enumerate() {
                let got = q[frame.apply(s, a)];
                assert!((got - want).abs() < 1e-5, "{s:?}, action {a}: {got} against {want}");
            }
            let raw = net.forward_one(&turned, &mut buf).to_vec();
            plain_differs |= raw.iter().zip(&q).any(|(a, b)| (a - b).abs() > 1e-4);
        }
        assert!(plain_differs, "a random network has preferred directions of its own");
    }

    #[test]
    fn averaged_move_values_turn_with_the_observation() {
        check_equivariant(ActionFrame::Moves);
    }

    #[test]
    fn averaged_subgoal_values_turn_with_the_observation() {
        check_equivariant(ActionFrame::Window { radius: 3 });
        check_equivariant(ActionFrame::Rings { radius: 2, scales: 2 });
    }

    /// `n` transitions of random inputs for layout `r`, action `i mod n_actions` for transition `i`.
    fn random_batch(r: LocalLayout, n: usize, n_actions: usize, rng: &mut ChaCha8Rng) -> Batch {
        let dim = r.dim();
        let mut batch = Batch::default();
        for i in 0..n {
            batch.obs.extend((0..dim).map(|_| rng.random_range(-1.0..1.0f32)));
            batch.next_obs.extend((0..dim).map(|_| rng.random_range(-1.0..1.0f32)));
            batch.actions.push(i % n_actions);
            batch.rewards.push(0.0);
            batch.terminated.push(false);
        }
        batch
    }

    /// The symmetry that turned transition `i`'s input before the move from `before` into `after`.
    fn symmetry_of(r: LocalLayout, before: &Batch, after: &Batch, i: usize) -> Symmetry {
        let dim = r.dim();
        let row = |v: &[f32]| v[i * dim..(i + 1) * dim].to_vec();
        let mut turned = vec![0.0; dim];
        Symmetry::ALL
            .into_iter()
            .find(|s| {
                s.apply_local(r, &row(&before.obs), &mut turned);
                turned == row(&after.obs)
            })
            .expect("the inputs before the move are turned by a symmetry")
    }

    /// Each turned transition is the transition turned by one symmetry: both inputs, the action and
    /// the actions valid after it, consistently; over many draws every symmetry occurs.
    #[test]
    fn a_turned_batch_turns_each_transition_as_a_whole() {
        let (r, frame) =
            (LocalLayout { window: 2, scales: 1, trace: true, crop: 0 }, ActionFrame::Window { radius: 2 });
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let (dim, n, k) = (r.dim(), 64, frame.n_actions());
        let mut batch = random_batch(r, n, k, &mut rng);
        batch.next_valid = (0..n).flat_map(|i| (0..k).map(move |a| (a + i) % 3 == 0)).collect();
        let before = batch.clone();
        turn_batch(&mut batch, &LocalTurns::new(r), frame, &mut rng, &mut Vec::new());
        let mut seen = std::collections::HashSet::new();
        let mut turned = vec![0.0; dim];
        for i in 0..n {
            let s = symmetry_of(r, &before, &batch, i);
            seen.insert(s);
            s.apply_local(r, &before.next_obs[i * dim..(i + 1) * dim], &mut turned);
            assert_eq!(turned, batch.next_obs[i * dim..(i + 1) * dim], "the inputs after the move by the same one");
            assert_eq!(batch.actions[i], frame.apply(s, before.actions[i]));
            for a in 0..k {
                assert_eq!(batch.next_valid[i * k + frame.apply(s, a)], before.next_valid[i * k + a]);
            }
        }
        assert_eq!(seen.len(), 8, "every symmetry is drawn");
        assert_eq!((batch.rewards, batch.terminated), (before.rewards, before.terminated));
    }

    /// The belief planner's labelled moves turn with the transition they belong to.
    #[test]
    fn a_turned_batch_turns_the_labelled_moves() {
        let r = LocalLayout { window: 2, scales: 1, trace: true, crop: 0 };
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let n = 64;
        let mut batch = random_batch(r, n, 4, &mut rng);
        batch.experts = (0..n).map(|i| (i % 16) as u8).collect();
        let before = batch.clone();
        turn_batch(&mut batch, &LocalTurns::new(r), ActionFrame::Moves, &mut rng, &mut Vec::new());
        let mut moved = 0;
        for i in 0..n {
            let s = symmetry_of(r, &before, &batch, i);
            let want = (0..4)
                .filter(|&a| before.experts[i] & (1 << a) != 0)
                .fold(0u8, |m, a| m | 1 << ActionFrame::Moves.apply(s, a));
            assert_eq!(batch.experts[i], want, "transition {i} under {s:?}");
            assert_eq!(batch.experts[i].count_ones(), before.experts[i].count_ones());
            moved += (batch.experts[i] != before.experts[i]) as usize;
        }
        assert!(moved > n / 4, "most labels move under a random symmetry: {moved}");
    }

    /// A symmetry of the grid moves the rings' actions as it moves the field: the valid actions of the
    /// turned belief are the turned valid actions, and each names the turned offset.
    #[test]
    fn rings_actions_turn_with_the_field() {
        let layout = crate::world::sensing::LocalLayout { window: 4, scales: 3, trace: false, crop: 0 };
        let rings = SubgoalSpace::Rings {
            radius: 4,
            scales: 3,
            width: 41,
            height: 41,
            far_cell: Default::default(),
            far_reached: Default::default(),
        };
        let frame = ActionFrame::of_space(&rings).unwrap();
        let mut belief = Belief::new(41, 41);
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for y in 0..41 {
            for x in 0..41 {
                let k = match rng.random_range(0..10) {
                    0..=2 => Knowledge::Blocked,
                    3 => continue,
                    _ => Knowledge::Free,
                };
                belief.mark(Cell::new(x, y), k);
            }
        }
        // A block 9 cells east wholly blocked, and one unknown corner: invalid and valid blocks both.
        for (x, y) in (25..=33).flat_map(|x| (16..=24).map(move |y| (x, y))) {
            belief.mark(Cell::new(x, y), Knowledge::Blocked);
        }
        let agent = Cell::new(20, 20);
        let offset = |a: usize| {
            let c = rings.cell(agent, a).unwrap();
            (c.x as i32 - 20, c.y as i32 - 20)
        };
        let mut valid = Vec::new();
        let view = View::capture(&belief, agent, layout);
        rings.valid(&|_| false, &view, agent, 8, &mut valid);
        for s in Symmetry::ALL {
            let mut turned = Belief::new(41, 41);
            for y in 0..41 {
                for x in 0..41 {
                    let (tx, ty) = s.apply(x - 20, y - 20);
                    turned.mark(Cell::new((tx + 20) as u16, (ty + 20) as u16), belief.at(x, y));
                }
            }
            let mut turned_valid = Vec::new();
            let turned_view = View::capture(&turned, agent, layout);
            rings.valid(&|_| false, &turned_view, agent, 8, &mut turned_valid);
            for (a, &v) in valid.iter().enumerate() {
                let t = frame.apply(s, a);
                assert_eq!(turned_valid[t], v, "{s:?}, action {a}");
                let (dx, dy) = offset(a);
                assert_eq!(offset(t), s.apply(dx, dy), "{s:?}, action {a}");
            }
        }
    }
}
