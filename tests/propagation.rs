//! The value-propagation head: what it propagates, that it turns with the observation, that it goes
//! round a wall, and its gradient against finite differences through the network's backward pass.

use rand::{RngExt, SeedableRng};

use marsnav::agent::nn::{Mlp, Propagation, PropagationConfig, PropagationSpec, Targets};
use marsnav::world::Cell;
use marsnav::world::sensing::{Belief, DISTANCE_CAP, GoalDistance, Knowledge, LocalLayout, View, write_local};
use marsnav::world::symmetry::Symmetry;

const RINGS: LocalLayout = LocalLayout { window: 4, scales: 2, trace: true, crop: 0 };

fn head(layout: LocalLayout, targets: Targets) -> Propagation {
    Propagation::new(PropagationSpec { layout, distance: GoalDistance::Capped, targets })
}

/// Random fractions in every ring, the goal `(dx, dy)` away, encoded as the observation does.
fn random_input(layout: LocalLayout, goal: (f32, f32), rng: &mut impl rand::Rng) -> Vec<f32> {
    let mut x: Vec<f32> = (0..layout.dim()).map(|_| rng.random_range(0.0..1.0)).collect();
    let g = &mut x[layout.goal_offset()..];
    let d = goal.0.hypot(goal.1);
    let near = (layout.window + 1) as f32;
    (g[0], g[1]) = (goal.0.clamp(-near, near) / near, goal.1.clamp(-near, near) / near);
    (g[2], g[3]) = (goal.0 / d, goal.1 / d);
    g[4] = d.min(DISTANCE_CAP) / DISTANCE_CAP;
    x
}

#[test]
fn flat_costs_give_each_node_its_grid_distance_to_the_goal() {
    let h = head(RINGS, Targets::Moves);
    assert_eq!(h.side(), 15);
    let mut buf = h.buffer();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    // A goal inside the grid sits on its node; one beyond it where the line to it leaves the grid.
    for (goal, node) in [((10.0, -7.0), (3, -2)), ((100.0, 30.0), (7, 2)), ((-2.0, 60.0), (0, 7))] {
        let x = random_input(RINGS, goal, &mut rng);
        let d = h.distances(&h.initial_params(&PropagationConfig::default()), &x, &mut buf);
        for (n, &dn) in d.iter().enumerate() {
            let (i, j) = (n as i32 % 15 - 7, n as i32 / 15 - 7);
            let want = (i - node.0).abs() + (j - node.1).abs();
            assert!((dn - want as f32).abs() < 1e-4, "node ({i}, {j}) for the goal at {goal:?}: {dn} against {want}");
        }
    }
}

#[test]
fn a_wall_is_gone_round_at_its_nearer_end() {
    // Known free ground with a wall 3 cells thick 6 cells east of the rover, from 20 cells south of
    // it to 4 north; the goal 20 cells east, behind the wall.
    let layout = LocalLayout { window: 4, scales: 2, trace: false, crop: 0 };
    let mut belief = Belief::new(60, 60);
    for y in 0..60 {
        for x in 0..60 {
            let wall = (36..39).contains(&x) && (10..35).contains(&y);
            belief.mark(Cell::new(x, y), if wall { Knowledge::Blocked } else { Knowledge::Free });
        }
    }
    let (at, goal) = (Cell::new(30, 30), Cell::new(50, 30));
    let mut x = vec![0.0; layout.dim()];
    write_local(&View::capture(&belief, at, layout), at, goal, GoalDistance::Capped, &mut x);
    let h = head(layout, Targets::Moves);
    let mut params = h.initial_params(&PropagationConfig::default());
    params[0] = 8.0; // a blocked node costs about 9 free ones
    params[3] = 1.0;
    let mut q = [0.0; 4];
    h.add(&params, &x, &mut q, &mut h.buffer());
    let [up, down, left, right] = q;
    assert!(up > down && up > left, "north round the wall's near end: {q:?}");
    assert!(right > left, "{q:?}");
    // With flat costs the wall is not there: north and south alike.
    let mut q = [0.0; 4];
    let mut flat = h.initial_params(&PropagationConfig::default());
    flat[3] = 1.0;
    h.add(&flat, &x, &mut q, &mut h.buffer());
    assert_eq!(q[0], q[1], "{q:?}");
}

#[test]
fn a_turned_observation_gives_the_turned_distances() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2);
    let h = head(RINGS, Targets::Moves);
    let mut params = h.initial_params(&PropagationConfig::default());
    params[..3].copy_from_slice(&[3.0, 0.5, -0.4]);
    let x = random_input(RINGS, (13.0, -9.0), &mut rng);
    let mut buf = h.buffer();
    let d = h.distances(&params, &x, &mut buf);
    let mut turned = vec![0.0; x.len()];
    for s in Symmetry::ALL {
        s.apply_local(RINGS, &x, &mut turned);
        let dt = h.distances(&params, &turned, &mut buf);
        for (n, &dn) in d.iter().enumerate() {
            let (i, j) = s.apply(n as i32 % 15 - 7, n as i32 / 15 - 7);
            let m = ((j + 7) * 15 + i + 7) as usize;
            assert!((dt[m] - dn).abs() < 1e-4 * dn.max(1.0), "{s:?}: node {n}");
        }
    }
}

/// ∂L/∂θ of the head, through the network's backward pass, against central differences of
/// `L = Σ r · q` (the propagated distances are piecewise linear in the costs, so away from ties the
/// differences are exact but for rounding).
#[test]
fn the_heads_gradient_matches_finite_differences() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    for (targets, n_actions) in [(Targets::Moves, 4), (Targets::Subgoals { radius: 4, scales: 2 }, 131)] {
        let h = head(RINGS, targets);
        let mut net = Mlp::new(&[RINGS.dim(), 8, n_actions], &mut rng).with_head(h, &PropagationConfig::default());
        let at = net.n_params() - 5;
        net.params_mut()[at..].copy_from_slice(&[2.0, 0.7, -0.5, 0.3, 1.3]);
        let batch = 3;
        let x: Vec<f32> = [(13.0, -9.0), (-30.0, 4.0), (2.0, 3.0)]
            .into_iter()
            .flat_map(|g| random_input(RINGS, g, &mut rng))
            .collect();
        let r: Vec<f32> = (0..batch * n_actions).map(|_| rng.random_range(-1.0..1.0)).collect();
        let loss = |net: &Mlp| {
            let mut ws = net.workspace(batch);
            net.forward(&x, batch, &mut ws).iter().zip(&r).map(|(q, r)| (q * r) as f64).sum::<f64>()
        };
        let mut ws = net.workspace(batch);
        net.forward(&x, batch, &mut ws);
        let mut grads = net.grads();
        net.backward(&x, batch, &mut ws, &r, &mut grads);
        for k in at..net.n_params() {
            let eps = 1e-2;
            let mut plus = net.clone();
            plus.params_mut()[k] += eps;
            let mut minus = net.clone();
            minus.params_mut()[k] -= eps;
            let numeric = (loss(&plus) - loss(&minus)) / (2.0 * eps as f64);
            let analytic = grads.0[k] as f64;
            assert!(
                (numeric - analytic).abs() <= 1e-2 * numeric.abs().max(analytic.abs()) + 1e-3,
                "{targets:?}, head parameter {}: {analytic} against {numeric}",
                k - at
            );
        }
    }
}
