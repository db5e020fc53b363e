//! A value-propagation head: a few parameters that turn the local observation's coarse rings into a
//! learned cost map, propagate the goal's value over it, and add to each action's Q-value how much
//! nearer the goal its target lies (the cheap variant of a value-iteration network's planning module).
//!
//! **Why.** A Q-network over the window and rings sees a crater rim 15 cells away, but has to learn
//! from scratch, field by field, which way round it is shorter; value propagation carries that
//! reasoning in the network's structure, so what it learns on 30×30 fields holds on any.
//!
//! **What it computes**, per observation, on a grid of nodes of 3 × 3 cells centred on the rover
//! (15 × 15 nodes reaching 22 cells for the recipe's two rings), each node read from the innermost
//! ring block holding it:
//! 1. a cost per node, `c = softplus(θ · f + θ₀) + c_min`, `f` its blocked, unknown (and visited)
//!    fractions: the learned part (the head's parameters, trained with the network's);
//! 2. `D`, the cheapest sum of costs from each node to the goal's node (the goal projected onto the
//!    grid's edge along its direction when it lies beyond), the fixed point of
//!    `D(n) = c(n) + min over the four neighbours m of D(m)`, `D(goal) = 0`, relaxed in sweeps until
//!    nothing changes;
//! 3. per action with a target node `t`, `w · (D(centre) − D(t)) / side` added to the network's Q-value.
//!
//! It reads only the observation (the rings' fractions and the goal features): nothing of the belief
//! map past them. Every step is the same on a turned observation with its actions renamed, so
//! symmetric acting and turned replay still hold. By default the costs start flat (θ = 0, every node
//! costs 1) and `w` at 0: the head adds nothing until learning finds what the costs should be and how
//! much the propagated values are worth ([`PropagationConfig`] sets other starting values).
//!
//! **Backward.** `D` is piecewise linear in the costs: `∂D(n)/∂c(m)` is 1 on the cheapest path from `n`
//! to the goal and 0 elsewhere, so the gradient runs down each node's parent pointers, children before
//! parents (in decreasing `D`). No gradient reaches the inputs: the head sits beside the layers, not
//! under them.

use serde::{Deserialize, Serialize};

use crate::world::Move;
use crate::world::sensing::{
    COARSE_SCALES, DISTANCE_CAP, GoalDistance, LocalLayout, MAX_WINDOW, RING_BLOCKS, block_holding, block_offset,
};

/// Smallest cost of a node, so that every path costs more than its parent's and the backward pass's
/// order (decreasing `D`) puts children first.
const MIN_COST: f32 = 0.01;

/// `θ₀` at the start: softplus(θ₀) + `MIN_COST` = 1, every node alike.
fn flat_bias() -> f32 {
    (1.0f32 - MIN_COST).exp_m1().ln()
}

/// Whether a level's Q-network has a value-propagation head, and its parameters at the start
/// (`[dqn.propagation]`, `[high.propagation]`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PropagationConfig {
    /// Add the head. Needs `obs = "local"` with `sensing.scales` ≥ 1, and for a high level subgoals
    /// in the window or its rings.
    pub enabled: bool,
    /// The blocked fraction's weight in a node's cost at the start (0: every node costs 1, and
    /// learning alone finds what rock costs).
    pub blocked: f32,
    /// The readout's scale at the start (0: the head adds nothing until learning raises it).
    pub readout: f32,
}

impl Default for PropagationConfig {
    fn default() -> Self {
        Self { enabled: false, blocked: 0.0, readout: 0.0 }
    }
}

impl PropagationConfig {
    /// Checks that the starting values are finite; the error names `section`'s keys.
    pub fn validate_as(&self, section: &str) -> Result<(), crate::error::Error> {
        if !(self.blocked.is_finite() && self.readout.is_finite()) {
            return Err(crate::error::Error::Config(format!(
                "{section}.propagation.blocked and .readout must be finite numbers"
            )));
        }
        Ok(())
    }
}

/// What a head's actions aim at on its grid.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Targets {
    /// The four moves ([`Move::ALL`]'s order): the neighbouring node in the move's direction.
    Moves,
    /// Subgoal cells of a window of radius `radius`, then `scales` rings of blocks
    /// ([`SubgoalSpace::Rings`](crate::agent::hierarchy::SubgoalSpace)'s order): the node holding the
    /// cell or the block's centre.
    Subgoals {
        /// The window's radius.
        radius: u16,
        /// The rings of blocks named after the window's cells.
        scales: u8,
    },
}

/// The shape of a value-propagation head: what it reads, what its actions aim at.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct PropagationSpec {
    /// The local observation's layout (at least one coarse ring).
    pub layout: LocalLayout,
    /// How the goal's distance is encoded in the observation.
    pub distance: GoalDistance,
    /// What the actions aim at.
    pub targets: Targets,
}

/// A value-propagation head as built from its spec: the grid's geometry and every action's target node.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "PropagationSpec", into = "PropagationSpec")]
pub struct Propagation {
    spec: PropagationSpec,
    /// Nodes a side.
    side: usize,
    /// Per node, the input index of its first channel (blocked); channel `c` lies `c · RING_BLOCKS` on.
    sources: Vec<usize>,
    /// Per action, its target node.
    targets: Vec<Option<usize>>,
}

impl From<Propagation> for PropagationSpec {
    fn from(p: Propagation) -> Self {
        p.spec
    }
}

impl TryFrom<PropagationSpec> for Propagation {
    type Error = String;
    /// A spec read from a file: checked before it is built.
    fn try_from(spec: PropagationSpec) -> Result<Self, String> {
        spec.check()?;
        Ok(Self::new(spec))
    }
}

impl PropagationSpec {
    /// Whether a head can be built for it (a spec read from a file may name anything): a window of
    /// at most [`MAX_WINDOW`] cells, one to three coarse rings, subgoal rings the layout has.
    pub fn check(&self) -> Result<(), String> {
        let l = self.layout;
        if l.window > MAX_WINDOW || l.scales == 0 || l.scales as usize > COARSE_SCALES.len() {
            return Err(format!(
                "a value-propagation head needs a window of at most {MAX_WINDOW} cells and 1 to {} coarse rings, \
                 not window {} with {} rings",
                COARSE_SCALES.len(),
                l.window,
                l.scales
            ));
        }
        if let Targets::Subgoals { radius, scales } = self.targets
            && (radius > MAX_WINDOW || scales > l.scales)
        {
            return Err(format!(
                "subgoals of a {radius}-cell window and {scales} rings on a layout of {} rings",
                l.scales
            ));
        }
        Ok(())
    }
}

/// Scratch space of one observation's propagation.
#[derive(Clone, Debug, Default)]
pub struct PropagationBuffer {
    z: Vec<f32>,
    cost: Vec<f32>,
    dist: Vec<f32>,
    parent: Vec<usize>,
    order: Vec<usize>,
    d_dist: Vec<f32>,
}

impl Propagation {
    /// Node side in cells: the innermost ring's block.
    pub const NODE: i32 = COARSE_SCALES[0] as i32;

    /// The head for `spec`.
    ///
    /// # Panics
    /// If [`PropagationSpec::check`] refuses the spec (the configuration refuses such settings first,
    /// in one line, and a file's spec is checked as it is read).
    pub fn new(spec: PropagationSpec) -> Self {
        if let Err(e) = spec.check() {
            panic!("{e}");
        }
        let layout = spec.layout;
        let half = layout.reach() as i32 / Self::NODE;
        let side = (2 * half + 1) as usize;
        let ch_stride = layout.channels() * RING_BLOCKS;
        let mut sources = Vec::with_capacity(side * side);
        for j in -half..=half {
            for i in -half..=half {
                let (dx, dy) = (i * Self::NODE, j * Self::NODE);
                let (ring, b) = (layout.scales().iter().enumerate())
                    .find_map(|(k, &s)| block_holding(s, dx, dy).map(|b| (k, b)))
                    .expect("the outermost ring holds every node");
                sources.push(layout.coarse_offset() + ring * ch_stride + b);
            }
        }
        let node = |dx: i32, dy: i32| {
            let h = Self::NODE / 2;
            let (i, j) = ((dx + h).div_euclid(Self::NODE), (dy + h).div_euclid(Self::NODE));
            (i.abs() <= half && j.abs() <= half).then(|| ((j + half) as usize) * side + (i + half) as usize)
        };
        let targets = match spec.targets {
            Targets::Moves => Move::ALL
                .iter()
                .map(|m| {
                    let (dx, dy) = m.delta();
                    node(dx * Self::NODE, dy * Self::NODE)
                })
                .collect(),
            Targets::Subgoals { radius, scales } => {
                let r = radius as i32;
                let mut t: Vec<_> =
                    (-r..=r).flat_map(|dy| (-r..=r).map(move |dx| (dx, dy))).map(|(dx, dy)| node(dx, dy)).collect();
                for &s in &COARSE_SCALES[..scales as usize] {
                    t.extend((0..RING_BLOCKS).map(|b| {
                        let (ox, oy) = block_offset(s, b);
                        node(ox, oy)
                    }));
                }
                t
            }
        };
        Self { spec, side, sources, targets }
    }

    /// Its spec.
    pub fn spec(&self) -> PropagationSpec {
        self.spec
    }

    /// Nodes a side.
    pub fn side(&self) -> usize {
        self.side
    }

    /// Actions it adds to.
    pub fn n_actions(&self) -> usize {
        self.targets.len()
    }

    /// Parameters: one weight per channel, the cost's bias, the readout's scale.
    pub fn n_params(&self) -> usize {
        self.spec.layout.channels() + 2
    }

    /// Parameters at the start: a free node costs 1, the blocked fraction weighs `start.blocked` in a
    /// node's cost, the readout's scale is `start.readout`.
    pub fn initial_params(&self, start: &PropagationConfig) -> Vec<f32> {
        let ch = self.spec.layout.channels();
        let mut p = vec![0.0; ch + 2];
        p[0] = start.blocked;
        p[ch] = flat_bias();
        p[ch + 1] = start.readout;
        p
    }

    /// Buffers for one observation.
    pub fn buffer(&self) -> PropagationBuffer {
        let n = self.side * self.side;
        PropagationBuffer {
            z: vec![0.0; n],
            cost: vec![0.0; n],
            dist: vec![0.0; n],
            parent: vec![0; n],
            order: (0..n).collect(),
            d_dist: vec![0.0; n],
        }
    }

    /// The goal's node, read off the goal features: the goal's offset (its direction times its
    /// distance) when the grid holds it, else where the line to it leaves the grid.
    fn goal_node(&self, x: &[f32]) -> usize {
        let layout = self.spec.layout;
        let g = &x[layout.goal_offset()..layout.dim()];
        let near = (layout.window + 1) as f32;
        let d = match self.spec.distance {
            GoalDistance::Capped if g[4] < 1.0 => g[4] * DISTANCE_CAP,
            GoalDistance::Growing if g[4] < 1.0 => near * g[4] / (1.0 - g[4]),
            GoalDistance::Clipped | GoalDistance::Auto if g[4] < 1.0 => g[4] * near,
            _ => f32::INFINITY,
        };
        let half = (self.side / 2) as i32;
        let edge = (half * Self::NODE) as f32;
        let (ux, uy) = (g[2], g[3]);
        let far = ux.abs().max(uy.abs());
        let (mut gx, mut gy) = if far > 0.0 && d.is_finite() { (ux * d, uy * d) } else { (0.0, 0.0) };
        if far > 0.0 && (d.is_infinite() || gx.abs().max(gy.abs()) > edge) {
            (gx, gy) = (ux * edge / far, uy * edge / far);
        }
        let at = |v: f32| ((v / Self::NODE as f32).round() as i32).clamp(-half, half);
        ((at(gy) + half) as usize) * self.side + (at(gx) + half) as usize
    }

    /// Propagates the goal's value over the costs that `params` give the nodes of `x`; leaves the costs,
    /// distances and parents in `buf`, and returns the goal's node.
    fn propagate(&self, params: &[f32], x: &[f32], buf: &mut PropagationBuffer) -> usize {
        let ch = self.spec.layout.channels();
        let (theta, bias) = (&params[..ch], params[ch]);
        for (n, &src) in self.sources.iter().enumerate() {
            let z = (0..ch).fold(bias, |z, c| theta[c].mul_add(x[src + c * RING_BLOCKS], z));
            buf.z[n] = z;
            buf.cost[n] = softplus(z) + MIN_COST;
        }
        let goal = self.goal_node(x);
        buf.dist.fill(f32::INFINITY);
        buf.dist[goal] = 0.0;
        buf.parent[goal] = goal;
        let side = self.side;
        let n = side * side;
        // Sweeps in alternating raster order until nothing changes: Bellman–Ford on the node graph,
        // so it ends at the same fixed point whatever the order, in a few sweeps on open ground.
        for sweep in 0..n {
            let mut changed = false;
            for k in 0..n {
                let v = if sweep % 2 == 0 { k } else { n - 1 - k };
                if v == goal {
                    continue;
                }
                let (i, j) = (v % side, v / side);
                let mut best = (f32::INFINITY, v);
                let mut consider = |m: usize| {
                    if buf.dist[m] < best.0 {
                        best = (buf.dist[m], m);
                    }
                };
                if i > 0 {
                    consider(v - 1);
                }
                if i + 1 < side {
                    consider(v + 1);
                }
                if j > 0 {
                    consider(v - side);
                }
                if j + 1 < side {
                    consider(v + side);
                }
                let through = buf.cost[v] + best.0;
                if through < buf.dist[v] {
                    buf.dist[v] = through;
                    buf.parent[v] = best.1;
                    changed = true;
                }
            }
            if !changed {
                break;
            }
        }
        goal
    }

    /// Adds the head's readout for observation `x` to its Q-values `q`.
    pub fn add(&self, params: &[f32], x: &[f32], q: &mut [f32], buf: &mut PropagationBuffer) {
        self.propagate(params, x, buf);
        let w = params[self.spec.layout.channels() + 1] / self.side as f32;
        let centre = buf.dist[self.side * self.side / 2];
        for (qa, t) in q.iter_mut().zip(&self.targets) {
            if let Some(t) = *t {
                *qa += w * (centre - buf.dist[t]);
            }
        }
    }

    /// The propagated distances of observation `x` (node row-major from the south-west), for
    /// recordings and tests.
    pub fn distances(&self, params: &[f32], x: &[f32], buf: &mut PropagationBuffer) -> Vec<f32> {
        self.propagate(params, x, buf);
        buf.dist.clone()
    }

    /// Adds to `grads` (the head's parameters) ∂L/∂θ for observation `x` whose Q-values have gradient
    /// `dq`.
    pub fn backward(&self, params: &[f32], x: &[f32], dq: &[f32], grads: &mut [f32], buf: &mut PropagationBuffer) {
        let goal = self.propagate(params, x, buf);
        let ch = self.spec.layout.channels();
        let scale = 1.0 / self.side as f32;
        let w = params[ch + 1] * scale;
        let centre_node = self.side * self.side / 2;
        let centre = buf.dist[centre_node];
        buf.d_dist.fill(0.0);
        for (&d, t) in dq.iter().zip(&self.targets) {
            if let Some(t) = *t {
                grads[ch + 1] += d * scale * (centre - buf.dist[t]);
                buf.d_dist[centre_node] += w * d;
                buf.d_dist[t] -= w * d;
            }
        }
        let dist = &buf.dist;
        buf.order.sort_unstable_by(|&a, &b| dist[b].total_cmp(&dist[a]));
        for &v in &buf.order {
            let dd = buf.d_dist[v];
            if v == goal || dd == 0.0 {
                continue;
            }
            buf.d_dist[buf.parent[v]] += dd;
            // ∂c/∂z = σ(z)
            let dz = dd * sigmoid(buf.z[v]);
            let src = self.sources[v];
            for c in 0..ch {
                grads[c] += dz * x[src + c * RING_BLOCKS];
            }
            grads[ch] += dz;
        }
    }
}

fn softplus(z: f32) -> f32 {
    if z > 20.0 { z } else { z.exp().ln_1p() }
}

fn sigmoid(z: f32) -> f32 {
    1.0 / (1.0 + (-z).exp())
}
