//! The sensor's settings, with their defaults.

use serde::{Deserialize, Serialize};

use crate::error::Error;

/// Largest window radius: a [`View`](super::View) holds at most 15 × 15 cells.
pub const MAX_WINDOW: u16 = 7;

/// How the local observation encodes the distance to the goal (see
/// [`write_local`](super::write_local)).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum GoalDistance {
    /// `clipped` for the hierarchical learners whose subgoals lie in the window, `capped` for the flat
    /// ones and for a hierarchy with far subgoals (`hier.action_space = "rings"`, whose high level must
    /// tell a goal 10 cells away from one 40 away to choose among blocks that far) (resolved when a run
    /// starts; a policy records the resolved one).
    #[default]
    Auto,
    /// `min(d, r + 1) / (r + 1)`: every goal beyond the window alike but for its direction, so that
    /// nothing is new on a larger map. Suits a hierarchy, whose low level only ever heads for subgoals
    /// inside the window.
    Clipped,
    /// `d / (d + r + 1)`: far goals stay apart, but a larger map than the training fields' gives values
    /// the network never saw (docs/perception.md measures it).
    Growing,
    /// `min(d, C) / C` with `C` = [`DISTANCE_CAP`] cells: far goals stay apart as far as the training
    /// fields reach, and nothing is new beyond. A flat learner needs far goals apart (with every goal
    /// beyond the window alike its values alias) and nothing new on a larger map.
    Capped,
}

/// The distance at which [`GoalDistance::Capped`] stops growing, in cells: the farthest goal of a 30×30
/// field from its corner is 41 cells away.
pub const DISTANCE_CAP: f32 = 40.0;

/// The sensor and the local window (`[sensing]` in a configuration file).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SensingConfig {
    /// Range in cells (3 m each), centre to centre: the grid sensor sees the cells whose centre lies
    /// within it, the physics world's rays reach `range × cell size` metres.
    pub range: f32,
    /// Whether an obstacle hides the cells behind it (grid world; rays always stop at their hit).
    pub line_of_sight: bool,
    /// Radius r of the local window: the policy sees `(2r + 1)²` cells of the belief around the rover.
    pub window: u16,
    /// Rays of the physics world's range fan that builds its belief.
    pub rays: usize,
    /// Angle the fan covers, centred on the rover's heading, radians (2π: all around).
    pub fov: f32,
    /// How the goal's distance is encoded.
    pub goal_distance: GoalDistance,
    /// Coarse rings of the local observation around the window: the first this many of
    /// [`COARSE_SCALES`](super::COARSE_SCALES) (blocks of 3, 9 and 27 cells), 0–3 (see
    /// [`LocalLayout`](super::LocalLayout)).
    pub scales: u8,
    /// Whether the local observation holds the rover's trace: its visits per window cell, and the
    /// visited fraction of every coarse block.
    pub trace: bool,
    /// Radius of a crop of the belief, cell by cell, that the networks read through a convolutional
    /// encoder (0: none; otherwise [`MIN_CROP`](super::MIN_CROP) to [`MAX_CROP`](super::MAX_CROP)):
    /// the cells beyond the window that decide which way round a rock field goes.
    pub crop: u16,
}

impl Default for SensingConfig {
    fn default() -> Self {
        Self {
            range: 5.0,
            line_of_sight: true,
            window: 4,
            rays: 90,
            fov: std::f32::consts::TAU,
            goal_distance: GoalDistance::Auto,
            scales: 0,
            trace: false,
            crop: 0,
        }
    }
}

impl SensingConfig {
    /// The settings with [`GoalDistance::Auto`] resolved for a learner whose every goal lies in the
    /// window (`near_goals`: a hierarchy of window subgoals) or not.
    pub fn resolved(self, near_goals: bool) -> Self {
        let goal_distance = match self.goal_distance {
            GoalDistance::Auto if near_goals => GoalDistance::Clipped,
            GoalDistance::Auto => GoalDistance::Capped,
            chosen => chosen,
        };
        Self { goal_distance, ..self }
    }

    /// The local observation's layout.
    pub fn layout(&self) -> super::LocalLayout {
        super::LocalLayout { window: self.window, scales: self.scales, trace: self.trace, crop: self.crop }
    }

    /// Checks that the coarse rings fit a `width × height` map: a block larger than the whole map tells
    /// nothing a smaller one does not. The error names the setting and the largest that fits.
    pub fn check_map(&self, width: u16, height: u16, name: &str) -> Result<(), Error> {
        let side = width.max(height);
        match self.layout().scales().last() {
            Some(&s) if s > side => {
                let fits = super::COARSE_SCALES.iter().take_while(|&&c| c <= side).count();
                Err(Error::Config(format!(
                    "sensing.scales = {} has blocks of {s} cells, larger than the {width}×{height} map '{name}': \
                     use sensing.scales = {fits} or less",
                    self.scales
                )))
            }
            _ => Ok(()),
        }
    }

    /// Checks ranges; the error names the setting.
    pub fn validate(&self) -> Result<(), Error> {
        if self.scales as usize > super::COARSE_SCALES.len() {
            return Err(Error::Config(format!(
                "sensing.scales must be between 0 and {}, got {}",
                super::COARSE_SCALES.len(),
                self.scales
            )));
        }
        let (lo, hi) = (super::MIN_CROP.max(self.window + 1), super::MAX_CROP);
        if self.crop != 0 && !(lo..=hi).contains(&self.crop) {
            return Err(Error::Config(format!(
                "sensing.crop must be 0 (none) or between {lo} and {hi} cells (wider than the window), got {}",
                self.crop
            )));
        }
        if self.window == 0 || self.window > MAX_WINDOW {
            return Err(Error::Config(format!(
                "sensing.window must be between 1 and {MAX_WINDOW} cells, got {}",
                self.window
            )));
        }
        if !(self.range.is_finite() && self.range >= 1.0 && self.range <= 1000.0) {
            return Err(Error::Config(format!("sensing.range must be between 1 and 1000 cells, got {}", self.range)));
        }
        if self.rays == 0 || self.rays > 10_000 {
            return Err(Error::Config(format!("sensing.rays must be between 1 and 10000, got {}", self.rays)));
        }
        if !(self.fov.is_finite() && self.fov > 0.0 && self.fov <= std::f32::consts::TAU + 1e-4) {
            return Err(Error::Config(format!("sensing.fov must lie in (0, 2π] radians, got {}", self.fov)));
        }
        Ok(())
    }
}
