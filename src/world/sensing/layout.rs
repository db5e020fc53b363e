//! What a local observation holds, and in which order: the layout every encoder, reader and symmetry of
//! the local observation shares.
//!
//! In order, each a block of inputs:
//! 1. the fine window of `(2r + 1)²` cells: blocked per cell, then unknown per cell;
//! 2. with the trace, the rover's visits per window cell this episode (0, 1, 2, 3 or more, as `n / 3`);
//! 3. per coarse scale `s` (block sides [`COARSE_SCALES`], innermost first), a ring of 5 × 5 blocks of
//!    `s × s` cells centred on the rover: the blocked fraction of each block (off the map counts as
//!    blocked), then the unknown fraction, then with the trace the visited fraction;
//! 4. with a crop of radius `c`, the belief cell by cell over `(2c + 1)²` cells around the rover, as
//!    the window is but wider, each cell's values together: blocked, unknown, and with the trace
//!    visited (0 or 1). A network reads it through a convolutional encoder
//!    ([`crate::agent::nn::Encoder`]), not cell by cell;
//! 5. the goal features ([`GOAL_FEATURES`]).
//!
//! Every block is centred on the rover and the rings and the crop are square, so a symmetry of the grid
//! permutes blocks and crop cells as it permutes window cells, and the layout stays closed under the
//! grid's eight symmetries.

use serde::{Deserialize, Serialize};

/// Goal inputs of the local observation: the offset to the goal clipped to just outside the window
/// (x, y), its direction (a unit vector) and its distance, clipped there too, capped further out or
/// growing without bound
/// ([`GoalDistance`](super::GoalDistance)).
pub const GOAL_FEATURES: usize = 5;

/// Block sides of the coarse rings, in cells, innermost first: each ring of 5 × 5 blocks reaches
/// `2.5 s` cells from the rover (7, 22 and 67 cells: 21 m, 67 m and 202 m).
pub const COARSE_SCALES: [u16; 3] = [3, 9, 27];

/// Blocks a side of a coarse ring.
pub const RING_SIDE: u16 = 5;

/// Blocks of a coarse ring.
pub const RING_BLOCKS: usize = (RING_SIDE * RING_SIDE) as usize;

/// Largest crop radius: 41 × 41 cells, reaching 20 cells (60 m), about as far as the second ring.
pub const MAX_CROP: u16 = 20;

/// Smallest crop radius other than none: 15 × 15 cells, the least the encoder's three strided
/// convolutions reduce to one cell.
pub const MIN_CROP: u16 = 7;

/// The shape of a local observation: its fine window's radius, how many coarse rings, whether the trace.
/// The window alone is written as its bare radius, as releases before the rings wrote it (so their
/// `policy.json` and this release's read alike); a layout with more is written whole.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(from = "Written", into = "Written")]
pub struct LocalLayout {
    /// Radius r of the fine window.
    pub window: u16,
    /// Coarse rings, the first this many of [`COARSE_SCALES`] (0–3).
    pub scales: u8,
    /// Whether the rover's visits are observed.
    pub trace: bool,
    /// Radius of the crop of the belief read by a convolutional encoder (0: none).
    pub crop: u16,
}

/// A layout as written: a radius (the window alone) or whole.
#[derive(Clone, Serialize, Deserialize)]
#[serde(untagged)]
enum Written {
    Radius(u16),
    Whole {
        window: u16,
        #[serde(default)]
        scales: u8,
        #[serde(default)]
        trace: bool,
        #[serde(default, skip_serializing_if = "is_zero")]
        crop: u16,
    },
}

fn is_zero(c: &u16) -> bool {
    *c == 0
}

impl From<LocalLayout> for Written {
    fn from(l: LocalLayout) -> Self {
        match l {
            LocalLayout { window, scales: 0, trace: false, crop: 0 } => Written::Radius(window),
            LocalLayout { window, scales, trace, crop } => Written::Whole { window, scales, trace, crop },
        }
    }
}

impl From<Written> for LocalLayout {
    fn from(w: Written) -> Self {
        match w {
            Written::Radius(r) => Self::window(r),
            Written::Whole { window, scales, trace, crop } => Self { window, scales, trace, crop },
        }
    }
}

impl LocalLayout {
    /// The window of radius `r` alone (the layout of releases before coarse rings and the trace).
    pub const fn window(r: u16) -> Self {
        Self { window: r, scales: 0, trace: false, crop: 0 }
    }

    /// Cells of the fine window.
    pub fn cells(&self) -> usize {
        (2 * self.window as usize + 1).pow(2)
    }

    /// Values per cell or block: blocked and unknown, and visited with the trace.
    pub fn channels(&self) -> usize {
        2 + self.trace as usize
    }

    /// The block sides of its coarse rings, innermost first.
    pub fn scales(&self) -> &'static [u16] {
        &COARSE_SCALES[..self.scales as usize]
    }

    /// Where the coarse rings begin among the inputs.
    pub fn coarse_offset(&self) -> usize {
        self.cells() * self.channels()
    }

    /// Cells of the crop (0 without one).
    pub fn crop_cells(&self) -> usize {
        if self.crop == 0 { 0 } else { (2 * self.crop as usize + 1).pow(2) }
    }

    /// Where the crop begins among the inputs.
    pub fn crop_offset(&self) -> usize {
        self.coarse_offset() + self.scales as usize * RING_BLOCKS * self.channels()
    }

    /// Where the goal features begin.
    pub fn goal_offset(&self) -> usize {
        self.crop_offset() + self.crop_cells() * self.channels()
    }

    /// Inputs in all.
    pub fn dim(&self) -> usize {
        self.goal_offset() + GOAL_FEATURES
    }

    /// The farthest cell it shows, in cells from the rover along an axis.
    pub fn reach(&self) -> u16 {
        let rings = match self.scales().last() {
            Some(&s) => RING_SIDE / 2 * s + s / 2,
            None => self.window,
        };
        rings.max(self.crop)
    }
}

/// The offset in cells from the rover to the centre of block `b` (row-major from the south-west) of a
/// ring of blocks of side `side`.
pub fn block_offset(side: u16, b: usize) -> (i32, i32) {
    let (s, half) = (side as i32, RING_SIDE as i32 / 2);
    ((b as i32 % RING_SIDE as i32 - half) * s, (b as i32 / RING_SIDE as i32 - half) * s)
}

/// The block of a ring of blocks of side `side` (odd) that holds the cell `(dx, dy)` from the rover;
/// `None` beyond the ring.
pub fn block_holding(side: u16, dx: i32, dy: i32) -> Option<usize> {
    let (s, half) = (side as i32, RING_SIDE as i32 / 2);
    let (bx, by) = ((dx + s / 2).div_euclid(s), (dy + s / 2).div_euclid(s));
    (bx.abs() <= half && by.abs() <= half).then(|| ((by + half) * RING_SIDE as i32 + bx + half) as usize)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_blocks_follow_each_other_without_gaps() {
        let plain = LocalLayout::window(4);
        assert_eq!((plain.cells(), plain.goal_offset(), plain.dim()), (81, 162, 167));
        let full = LocalLayout { window: 4, scales: 3, trace: true, crop: 0 };
        assert_eq!(full.coarse_offset(), 243);
        assert_eq!(full.goal_offset(), 243 + 3 * 25 * 3);
        assert_eq!(full.dim(), 243 + 225 + GOAL_FEATURES);
        assert_eq!((plain.reach(), full.reach()), (4, 67));
        let cropped = LocalLayout { window: 4, scales: 1, trace: true, crop: 20 };
        assert_eq!(cropped.crop_offset(), 243 + 75);
        assert_eq!(cropped.goal_offset(), 243 + 75 + 41 * 41 * 3);
        assert_eq!(cropped.reach(), 20, "the crop reaches past the first ring");
        let text = serde_json::to_string(&cropped).unwrap();
        assert_eq!(serde_json::from_str::<LocalLayout>(&text).unwrap(), cropped);
        assert!(!serde_json::to_string(&full).unwrap().contains("crop"), "no crop is written as before");
        // Read back as written, and from a bare radius (policies of earlier releases).
        let text = serde_json::to_string(&full).unwrap();
        assert_eq!(serde_json::from_str::<LocalLayout>(&text).unwrap(), full);
        assert_eq!(serde_json::from_str::<LocalLayout>("4").unwrap(), plain);
        assert_eq!(serde_json::to_string(&plain).unwrap(), "4", "the window alone as earlier releases wrote it");
    }

    #[test]
    fn every_cell_of_a_ring_lies_in_the_block_whose_centre_is_nearest() {
        for side in COARSE_SCALES {
            let reach = (RING_SIDE / 2 * side + side / 2) as i32;
            for dy in -reach - 2..=reach + 2 {
                for dx in -reach - 2..=reach + 2 {
                    let inside = dx.abs() <= reach && dy.abs() <= reach;
                    let b = block_holding(side, dx, dy);
                    assert_eq!(b.is_some(), inside, "({dx}, {dy}) at side {side}");
                    if let Some(b) = b {
                        let (cx, cy) = block_offset(side, b);
                        let half = side as i32 / 2;
                        assert!((dx - cx).abs() <= half && (dy - cy).abs() <= half);
                    }
                }
            }
        }
        assert_eq!(block_offset(3, 0), (-6, -6));
        assert_eq!(block_offset(9, RING_BLOCKS / 2), (0, 0));
    }
}
