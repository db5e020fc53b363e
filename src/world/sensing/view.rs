//! The local view: the belief's window around the rover, and how it and the goal become network input.

use serde::{Deserialize, Serialize};

use super::belief::{Belief, BlockCounts, Knowledge};
use super::config::{DISTANCE_CAP, GoalDistance};
use super::layout::{COARSE_SCALES, LocalLayout, MAX_CROP, RING_BLOCKS, block_offset};
use crate::world::Cell;

/// The `(2r + 1)²` cells of a belief around the rover (r ≤ 7), as two bit masks: known, and blocked;
/// with the trace, the rover's visits per window cell (two bits: 0–3 or more); with coarse rings, each
/// ring's blocks as fractions in 1/255 (see [`LocalLayout`]). Off the map is known and blocked. Small
/// and `Copy`, so that a stored transition keeps the view as the rover saw it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct View {
    radius: u8,
    known: [u64; 4],
    blocked: [u64; 4],
    scales: u8,
    trace: bool,
    /// Visits per window cell: bit 0, then bit 1, of `min(visits, 3)`.
    visits: [[u64; 4]; 2],
    /// Per scale and channel (`3·scale + channel`: blocked, unknown, visited), per block row-major from
    /// the south-west: the fraction of the block's cells, `⌊255·n / s²⌋` (255 only when every one).
    coarse: [[u8; RING_BLOCKS]; 9],
    /// Radius of the crop (0: none).
    crop: u8,
    /// Per crop cell (row-major from the south-west), three bit masks: known, blocked, visited.
    crop_bits: [[u64; CROP_WORDS]; 3],
}

/// Words of one bit mask over the largest crop.
const CROP_WORDS: usize = (2 * MAX_CROP as usize + 1).pow(2).div_ceil(64);

/// Sets bit `i` of `mask` when `on`.
fn set_bit(mask: &mut [u64], i: usize, on: bool) {
    mask[i / 64] |= (on as u64) << (i % 64);
}

/// Bit `i` of `mask`.
fn bit(mask: &[u64], i: usize) -> bool {
    mask[i / 64] >> (i % 64) & 1 == 1
}

/// A fraction as [`View`] keeps it: `⌊255·n / total⌋`.
fn fraction(n: u32, total: u32) -> u8 {
    (n * 255 / total) as u8
}

impl View {
    /// The view of `layout` (a window radius at most [`MAX_WINDOW`](super::MAX_WINDOW)) of `belief`
    /// around `at`.
    pub fn capture(belief: &Belief, at: Cell, layout: LocalLayout) -> Self {
        let r = layout.window.min(super::MAX_WINDOW) as i32;
        let crop = layout.crop.min(MAX_CROP);
        let mut v =
            Self { radius: r as u8, scales: layout.scales, trace: layout.trace, crop: crop as u8, ..Self::default() };
        let (ax, ay) = (at.x as i32, at.y as i32);
        let mut i = 0;
        for dy in -r..=r {
            for dx in -r..=r {
                // The rover's own cell is where it stands: free, even when the belief blocks it (a
                // physics move can end on a cell a rock comes within the rasteriser's margin of).
                let k = if (dx, dy) == (0, 0) { Knowledge::Free } else { belief.at(ax + dx, ay + dy) };
                match k {
                    Knowledge::Unknown => {}
                    Knowledge::Free => v.known[i / 64] |= 1 << (i % 64),
                    Knowledge::Blocked => {
                        v.known[i / 64] |= 1 << (i % 64);
                        v.blocked[i / 64] |= 1 << (i % 64);
                    }
                }
                if layout.trace {
                    let n = belief.visits_at(ax + dx, ay + dy).min(3) as u64;
                    v.visits[0][i / 64] |= (n & 1) << (i % 64);
                    v.visits[1][i / 64] |= (n >> 1) << (i % 64);
                }
                i += 1;
            }
        }
        for (k, &side) in layout.scales().iter().enumerate() {
            let half = side as i32 / 2;
            for b in 0..RING_BLOCKS {
                let (ox, oy) = block_offset(side, b);
                let (cx, cy) = (ax + ox, ay + oy);
                let BlockCounts { blocked, unknown, visited } =
                    belief.block(cx - half, cx + half, cy - half, cy + half);
                let total = (side as u32).pow(2);
                v.coarse[3 * k][b] = fraction(blocked, total);
                v.coarse[3 * k + 1][b] = fraction(unknown, total);
                v.coarse[3 * k + 2][b] = if layout.trace { fraction(visited, total) } else { 0 };
            }
        }
        // Radius 0 is no crop, not the rover's cell alone.
        let c = if crop == 0 { -1 } else { crop as i32 };
        let mut i = 0;
        for dy in -c..=c {
            for dx in -c..=c {
                let k = if (dx, dy) == (0, 0) { Knowledge::Free } else { belief.at(ax + dx, ay + dy) };
                let [known, blocked, visited] = &mut v.crop_bits;
                set_bit(known, i, k != Knowledge::Unknown);
                set_bit(blocked, i, k == Knowledge::Blocked);
                set_bit(visited, i, layout.trace && belief.visits_at(ax + dx, ay + dy) > 0);
                i += 1;
            }
        }
        v
    }

    /// The view of `layout` that [`write_local`] wrote as `inputs` (its first
    /// [`LocalLayout::goal_offset`] values); `None` when `inputs` is shorter or the window too large.
    pub fn from_inputs(layout: LocalLayout, inputs: &[f32]) -> Option<Self> {
        if layout.window > super::MAX_WINDOW || layout.scales as usize > COARSE_SCALES.len() || layout.crop > MAX_CROP {
            return None;
        }
        let n = layout.cells();
        let body = inputs.get(..layout.goal_offset())?;
        let (blocked, unknown) = (&body[..n], &body[n..2 * n]);
        let mut v = Self {
            radius: layout.window as u8,
            scales: layout.scales,
            trace: layout.trace,
            crop: layout.crop as u8,
            ..Self::default()
        };
        for i in 0..n {
            if unknown[i] < 0.5 {
                v.known[i / 64] |= 1 << (i % 64);
                if blocked[i] >= 0.5 {
                    v.blocked[i / 64] |= 1 << (i % 64);
                }
            }
            if layout.trace {
                let c = (body[2 * n + i] * 3.0).round().clamp(0.0, 3.0) as u64;
                v.visits[0][i / 64] |= (c & 1) << (i % 64);
                v.visits[1][i / 64] |= (c >> 1) << (i % 64);
            }
        }
        let ch = layout.channels();
        for k in 0..layout.scales as usize {
            for c in 0..ch {
                let at = layout.coarse_offset() + (k * ch + c) * RING_BLOCKS;
                for (b, x) in body[at..at + RING_BLOCKS].iter().enumerate() {
                    v.coarse[3 * k + c][b] = (x * 255.0).round().clamp(0.0, 255.0) as u8;
                }
            }
        }
        let (m, at) = (layout.crop_cells(), layout.crop_offset());
        let [known, blocked, visited] = &mut v.crop_bits;
        for i in 0..m {
            let cell = &body[at + i * ch..at + (i + 1) * ch];
            let unknown = cell[1] >= 0.5;
            set_bit(known, i, !unknown);
            set_bit(blocked, i, !unknown && cell[0] >= 0.5);
            set_bit(visited, i, layout.trace && cell[2] >= 0.5);
        }
        Some(v)
    }

    /// Its layout.
    pub fn layout(&self) -> LocalLayout {
        LocalLayout { window: self.radius as u16, scales: self.scales, trace: self.trace, crop: self.crop as u16 }
    }

    /// What the crop says of the cell `(dx, dy)` from its centre, and whether the rover visited it;
    /// blocked and unvisited outside the crop.
    pub fn crop_at(&self, dx: i32, dy: i32) -> (Knowledge, bool) {
        let c = self.crop as i32;
        if dx.abs() > c || dy.abs() > c {
            return (Knowledge::Blocked, false);
        }
        let i = ((dy + c) * (2 * c + 1) + dx + c) as usize;
        let [known, blocked, visited] = &self.crop_bits;
        let k = match (bit(known, i), bit(blocked, i)) {
            (false, _) => Knowledge::Unknown,
            (true, false) => Knowledge::Free,
            (true, true) => Knowledge::Blocked,
        };
        (k, bit(visited, i))
    }

    /// The rover's visits this episode to the window cell `(dx, dy)` from the centre, up to 3 (0 outside
    /// the window or without the trace).
    pub fn visits(&self, dx: i32, dy: i32) -> u8 {
        let r = self.radius as i32;
        if dx.abs() > r || dy.abs() > r {
            return 0;
        }
        let i = ((dy + r) * (2 * r + 1) + dx + r) as usize;
        let bit = |m: &[u64; 4]| (m[i / 64] >> (i % 64) & 1) as u8;
        bit(&self.visits[0]) | bit(&self.visits[1]) << 1
    }

    /// The fractions (in 1/255) of block `b` (row-major from the south-west) of coarse ring `scale`
    /// (0: the innermost): blocked, unknown, visited.
    pub fn block(&self, scale: usize, b: usize) -> [u8; 3] {
        [self.coarse[3 * scale][b], self.coarse[3 * scale + 1][b], self.coarse[3 * scale + 2][b]]
    }

    /// The radius (0: no window, an observation of a map-bound encoding).
    pub fn radius(&self) -> u16 {
        self.radius as u16
    }

    /// What the window says of the cell `(dx, dy)` from its centre; blocked outside the window.
    pub fn at(&self, dx: i32, dy: i32) -> Knowledge {
        let r = self.radius as i32;
        if dx.abs() > r || dy.abs() > r {
            return Knowledge::Blocked;
        }
        let i = ((dy + r) * (2 * r + 1) + dx + r) as usize;
        let bit = |m: &[u64; 4]| m[i / 64] >> (i % 64) & 1 == 1;
        match (bit(&self.known), bit(&self.blocked)) {
            (false, _) => Knowledge::Unknown,
            (true, false) => Knowledge::Free,
            (true, true) => Knowledge::Blocked,
        }
    }
}

/// Inputs of the local observation of window radius `radius` alone: blocked and unknown per window
/// cell, then the goal features ([`LocalLayout::dim`] for the others).
pub fn local_dim(radius: u16) -> usize {
    LocalLayout::window(radius).dim()
}

/// Writes the local observation ([`LocalLayout::dim`] values of `view`'s layout) of `view` around
/// `agent` with goal `goal` into `out`, the distance encoded as `distance` says (`Auto` taken as
/// `Clipped`). Nothing in it grows with the map.
pub fn write_local(view: &View, agent: Cell, goal: Cell, distance: GoalDistance, out: &mut [f32]) {
    let layout = view.layout();
    let r = view.radius as i32;
    let n = layout.cells();
    let mut i = 0;
    for dy in -r..=r {
        for dx in -r..=r {
            let k = view.at(dx, dy);
            out[i] = (k == Knowledge::Blocked) as u8 as f32;
            out[n + i] = (k == Knowledge::Unknown) as u8 as f32;
            if layout.trace {
                out[2 * n + i] = view.visits(dx, dy) as f32 / 3.0;
            }
            i += 1;
        }
    }
    let ch = layout.channels();
    for k in 0..layout.scales as usize {
        for c in 0..ch {
            let at = layout.coarse_offset() + (k * ch + c) * RING_BLOCKS;
            for (o, &q) in out[at..at + RING_BLOCKS].iter_mut().zip(&view.coarse[3 * k + c]) {
                *o = q as f32 / 255.0;
            }
        }
    }
    // The crop cell by cell, each cell's channels together, as the encoder reads it.
    let c = if view.crop == 0 { -1 } else { view.crop as i32 };
    let mut i = layout.crop_offset();
    for dy in -c..=c {
        for dx in -c..=c {
            let (k, visited) = view.crop_at(dx, dy);
            out[i] = (k == Knowledge::Blocked) as u8 as f32;
            out[i + 1] = (k == Knowledge::Unknown) as u8 as f32;
            if layout.trace {
                out[i + 2] = visited as u8 as f32;
            }
            i += ch;
        }
    }
    let g = &mut out[layout.goal_offset()..layout.dim()];
    let (dx, dy) = (goal.x as f32 - agent.x as f32, goal.y as f32 - agent.y as f32);
    let reach = (r + 1) as f32;
    let d = dx.hypot(dy);
    g[0] = dx.clamp(-reach, reach) / reach;
    g[1] = dy.clamp(-reach, reach) / reach;
    (g[2], g[3]) = if d > 0.0 { (dx / d, dy / d) } else { (0.0, 0.0) };
    g[4] = match distance {
        GoalDistance::Growing => d / (d + reach),
        GoalDistance::Capped => d.min(DISTANCE_CAP) / DISTANCE_CAP,
        GoalDistance::Clipped | GoalDistance::Auto => d.min(reach) / reach,
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_window_reads_back_from_its_inputs() {
        let mut belief = Belief::new(12, 12);
        belief.mark(Cell::new(4, 5), Knowledge::Blocked);
        belief.mark(Cell::new(6, 5), Knowledge::Free);
        let v = View::capture(&belief, Cell::new(5, 5), LocalLayout::window(3));
        let mut out = vec![0.0; local_dim(3)];
        write_local(&v, Cell::new(5, 5), Cell::new(9, 9), GoalDistance::Clipped, &mut out);
        assert_eq!(View::from_inputs(LocalLayout::window(3), &out), Some(v));
        assert_eq!(View::from_inputs(LocalLayout::window(3), &out[..10]), None);
        assert_eq!(View::from_inputs(LocalLayout::window(8), &out), None);
        // With the trace and the coarse rings too.
        belief.visit(Cell::new(5, 5));
        belief.visit(Cell::new(6, 5));
        belief.visit(Cell::new(6, 5));
        let full = LocalLayout { window: 3, scales: 2, trace: true, crop: 0 };
        let v = View::capture(&belief, Cell::new(5, 5), full);
        let mut out = vec![0.0; full.dim()];
        write_local(&v, Cell::new(5, 5), Cell::new(9, 9), GoalDistance::Clipped, &mut out);
        assert_eq!(View::from_inputs(full, &out), Some(v));
        assert_eq!((v.visits(0, 0), v.visits(1, 0), v.visits(-1, 0)), (1, 2, 0));
        // And with a crop, which reaches past the window.
        belief.mark(Cell::new(11, 5), Knowledge::Blocked);
        let cropped = LocalLayout { window: 3, scales: 1, trace: true, crop: 7 };
        let v = View::capture(&belief, Cell::new(5, 5), cropped);
        let mut out = vec![0.0; cropped.dim()];
        write_local(&v, Cell::new(5, 5), Cell::new(9, 9), GoalDistance::Clipped, &mut out);
        assert_eq!(View::from_inputs(cropped, &out), Some(v));
        assert_eq!(v.crop_at(6, 0), (Knowledge::Blocked, false), "the rock six cells east, beyond the window");
        assert_eq!(v.crop_at(1, 0), (Knowledge::Free, true), "a visited cell");
        assert_eq!(v.crop_at(2, 2), (Knowledge::Unknown, false));
        assert_eq!(v.crop_at(-6, 0), (Knowledge::Blocked, false), "off the map");
        assert_eq!(v.crop_at(8, 0), (Knowledge::Blocked, false), "outside the crop");
        let east6 = cropped.crop_offset() + (7 * 15 + 7 + 6) * 3;
        assert_eq!(&out[east6..east6 + 3], &[1.0, 0.0, 0.0], "blocked, known, not visited");
    }

    #[test]
    fn a_window_keeps_what_the_belief_said_and_off_map_is_blocked() {
        let mut b = Belief::new(10, 10);
        b.mark(Cell::new(1, 0), Knowledge::Free);
        b.mark(Cell::new(0, 1), Knowledge::Blocked);
        let v = View::capture(&b, Cell::new(0, 0), LocalLayout::window(7));
        assert_eq!((v.at(1, 0), v.at(0, 1), v.at(2, 2)), (Knowledge::Free, Knowledge::Blocked, Knowledge::Unknown));
        assert_eq!((v.at(-1, 0), v.at(0, -7)), (Knowledge::Blocked, Knowledge::Blocked), "off the map");
        b.clear();
        assert_eq!(v.at(1, 0), Knowledge::Free, "a captured view does not change with the belief");
        let mut x = vec![9.0; local_dim(7)];
        write_local(&v, Cell::new(0, 0), Cell::new(30, 0), GoalDistance::Clipped, &mut x);
        let (n, centre) = (225, 112);
        assert_eq!((x[centre + 1], x[n + centre + 1]), (0.0, 0.0), "free: neither blocked nor unknown");
        assert_eq!((x[centre + 15], x[n + centre + 15]), (1.0, 0.0), "north is the rock");
        assert_eq!(x[n + centre + 2 * 15 + 2], 1.0, "unknown");
        // The goal 30 cells east: offset and distance clipped to the window's edge + 1, direction east.
        assert_eq!(&x[2 * n..], &[1.0, 0.0, 1.0, 0.0, 1.0]);
        write_local(&v, Cell::new(0, 0), Cell::new(30, 0), GoalDistance::Growing, &mut x);
        assert_eq!(x[2 * n + 4], 30.0 / 38.0, "a growing distance keeps far goals apart");
        write_local(&v, Cell::new(0, 0), Cell::new(30, 0), GoalDistance::Capped, &mut x);
        assert_eq!(x[2 * n + 4], 30.0 / DISTANCE_CAP, "a capped one too, as far as the cap");
        write_local(&v, Cell::new(0, 0), Cell::new(60, 0), GoalDistance::Capped, &mut x);
        assert_eq!(x[2 * n + 4], 1.0, "and no farther");
    }

    /// A view is stored twice in every replayed transition: its size is the replay's memory per move
    /// (the crop's three bit masks over 41 × 41 cells are 648 of its bytes: 200,000 views, a full
    /// replay's, hold about 200 MB).
    #[test]
    fn a_view_stays_small() {
        assert_eq!(std::mem::size_of::<View>(), 1008);
    }

    #[test]
    fn coarse_blocks_pool_the_belief_and_off_the_map_is_blocked() {
        // A 30×30 map, the rover at (4, 4): known free everywhere but a 3×3 rock at (7..=9, 3..=5).
        let mut b = Belief::new(30, 30);
        for y in 0..30 {
            for x in 0..30 {
                let rock = (7..=9).contains(&x) && (3..=5).contains(&y);
                b.mark(Cell::new(x, y), if rock { Knowledge::Blocked } else { Knowledge::Free });
            }
        }
        b.visit(Cell::new(4, 4));
        let layout = LocalLayout { window: 2, scales: 2, trace: true, crop: 0 };
        let v = View::capture(&b, Cell::new(4, 4), layout);
        let block = |scale, bx: usize, by: usize| v.block(scale, by * 5 + bx);
        // Scale 3: the block east of the rover's (centre (7, 4)) covers x 6..=8, two thirds rock.
        assert_eq!(block(0, 3, 2)[0] as u32, 255 * 6 / 9, "{:?}", block(0, 3, 2));
        // Two blocks west (centre (−2, 4)) lies off the map.
        assert_eq!(block(0, 0, 2), [255, 0, 0]);
        // The block centred on the rover: free, known, a ninth visited.
        assert_eq!(block(0, 2, 2), [0, 0, 255 / 9]);
        // Scale 9: the south-west block (centre (−14, −14)) lies off the map: wholly blocked.
        assert_eq!(block(1, 0, 0)[0], 255);
        let mut fresh = b.clone();
        fresh.clear();
        let v = View::capture(&fresh, Cell::new(4, 4), layout);
        assert_eq!(v.block(0, 12), [0, 255, 0], "after a reset: unknown, no trace");
    }
}
