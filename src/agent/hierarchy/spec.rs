//! The hierarchy resolved for one task: its levels, budgets and action spaces.

use serde::{Deserialize, Serialize};

use super::config::{ActionSpace, HierConfig, Levels, MAX_LEVELS, MAX_SUBGOAL_ACTIONS, NoBacktrack};
use super::subgoal::SubgoalSpace;
use crate::error::Error;
use crate::world::env::Task;

/// The hierarchy resolved for one task: levels, budgets, action spaces.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HierSpec {
    /// Number of levels (1: the low level alone).
    pub levels: usize,
    /// Decisions per subgoal of the level above.
    pub subgoal_steps: u32,
    /// Whether levels hand nearby goals down unchanged.
    pub adaptive: bool,
    /// Action space of level `i` at index `i − 1`.
    pub spaces: Vec<SubgoalSpace>,
    /// Lowest greedy Q-value of the low level at which level 1 hands its goal down (adaptive mode).
    pub hand_down_value: f32,
    /// Whether a level's decisions already taken from a cell in the episode are masked out of its
    /// choices there ([`HierConfig::mask_repeats`]; absent in policies saved before it existed, which
    /// masked only missed subgoals).
    #[serde(default)]
    pub mask_repeats: bool,
    /// Whether exploratory subgoals are drawn among cells not reached yet ([`HierConfig::explore_new`];
    /// training only).
    #[serde(default)]
    pub explore_new: bool,
    /// Whether subgoals are judged on what the agent's window showed rather than on the map (a local
    /// observation: the policy knows only what it sensed, and subgoals lie inside its window).
    #[serde(default)]
    pub on_view: bool,
    /// The margin by which a greedy level interrupts its option under way for a subgoal it values more
    /// ([`HierConfig::interrupt`]; acting only); `None`: options run until they end (policies saved
    /// before it existed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub interrupt: Option<f32>,
    /// Which cells a greedy low level under a far subgoal keeps off ([`HierConfig::no_backtrack`];
    /// acting only); none in policies saved before it existed.
    #[serde(default, skip_serializing_if = "NoBacktrack::is_off")]
    pub no_backtrack: NoBacktrack,
    /// Whether a greedy low level under a far subgoal keeps to a rock it is beside
    /// ([`HierConfig::follow_walls`]; absent in policies saved before the rule existed: false).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub follow_walls: bool,
}

impl HierSpec {
    /// The low level alone.
    pub fn flat() -> Self {
        Self {
            levels: 1,
            subgoal_steps: u32::MAX,
            adaptive: false,
            spaces: Vec::new(),
            hand_down_value: 0.0,
            mask_repeats: false,
            explore_new: false,
            on_view: false,
            interrupt: None,
            no_backtrack: NoBacktrack::Off,
            follow_walls: false,
        }
    }

    /// Resolves `cfg` on `task` for a low level of discount `low_gamma` observing `scales` coarse rings
    /// (the blocks a [`ActionSpace::Rings`] space names); the error says what does not fit the terrain.
    pub fn resolve(cfg: &HierConfig, low_gamma: f32, scales: u8, task: &Task) -> Result<Self, Error> {
        cfg.validate()?;
        let g = &task.terrain.grid;
        let (w, h) = (g.width(), g.height());
        let farthest = task.goals.iter().filter_map(|&c| task.shortest_path(c)).max().unwrap_or(1) as u64;
        let (levels, adaptive) = match cfg.levels {
            Levels::Fixed(n) => (n as usize, false),
            Levels::Auto => {
                let mut n = 1;
                while reach(cfg.subgoal_steps, n - 1) < farthest && n < MAX_LEVELS as usize {
                    n += 1;
                }
                (n, true)
            }
        };
        let largest = w.max(h) - 1;
        if cfg.action_space != ActionSpace::Map && cfg.window_radius > largest {
            return Err(Error::Config(format!(
                "hier.window_radius {} is larger than the {w}×{h} map '{}' (a radius of {largest} already \
                 reaches every cell from anywhere): use a smaller radius or hier.action_space = \"map\"",
                cfg.window_radius, task.terrain.name
            )));
        }
        if cfg.action_space == ActionSpace::Rings && scales == 0 {
            return Err(Error::Config(
                "hier.action_space = \"rings\" names the blocks of the local observation's coarse rings as \
                 subgoals: observe them with obs = \"local\" and sensing.scales = 1 to 3"
                    .into(),
            ));
        }
        let spaces: Vec<SubgoalSpace> = (1..levels)
            .map(|i| match cfg.action_space {
                ActionSpace::Map => SubgoalSpace::Map { width: w, height: h },
                ActionSpace::Window => {
                    let scale = (cfg.subgoal_steps as u64).saturating_pow(i as u32 - 1);
                    let radius = (cfg.window_radius as u64).saturating_mul(scale).min(largest as u64) as u16;
                    SubgoalSpace::Window { radius, width: w, height: h }
                }
                ActionSpace::Rings => SubgoalSpace::Rings {
                    radius: cfg.window_radius,
                    scales,
                    width: w,
                    height: h,
                    far_cell: cfg.far_cell,
                    far_reached: cfg.far_reached,
                },
            })
            .collect();
        if let Some(s) = spaces.iter().find(|s| s.n_actions() > MAX_SUBGOAL_ACTIONS) {
            return Err(Error::Config(format!(
                "a high level over the {w}×{h} map '{}' would have {} actions, more than {MAX_SUBGOAL_ACTIONS}: \
                 use hier.action_space = \"window\"",
                task.terrain.name,
                s.n_actions()
            )));
        }
        let hand_down_value = low_gamma.powi(cfg.subgoal_steps as i32);
        Ok(Self {
            levels,
            subgoal_steps: cfg.subgoal_steps,
            adaptive,
            spaces,
            hand_down_value,
            mask_repeats: cfg.mask_repeats,
            explore_new: cfg.explore_new,
            on_view: false,
            interrupt: cfg.interrupt.then_some(cfg.interrupt_margin),
            no_backtrack: cfg.no_backtrack,
            follow_walls: cfg.follow_walls,
        })
    }

    /// The action space of level `level ≥ 1`.
    pub fn space(&self, level: usize) -> &SubgoalSpace {
        &self.spaces[level - 1]
    }

    /// Moves level `level` covers per decision of its parent: `subgoal_steps^(level+1)`.
    pub fn reach(&self, level: usize) -> u64 {
        reach(self.subgoal_steps, level)
    }
}

fn reach(subgoal_steps: u32, level: usize) -> u64 {
    (subgoal_steps as u64).saturating_pow(level as u32 + 1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::agent::hierarchy::FarCell;

    /// A policy saved before far subgoals could head for the goal keeps executing them at the block's
    /// centre: its saved space names no far cell, and reads as the centre rule it was trained with.
    #[test]
    fn a_rings_space_saved_without_its_far_cell_reads_as_the_centre_rule() {
        let old = r#"{"rings":{"radius":4,"scales":2,"width":30,"height":30}}"#;
        let space: SubgoalSpace = serde_json::from_str(old).unwrap();
        assert!(matches!(space, SubgoalSpace::Rings { far_cell: FarCell::Centre, .. }), "{space:?}");
        // New runs head for the goal, and say so in what they save.
        assert_eq!(HierConfig::default().far_cell, FarCell::Goal);
        let new = SubgoalSpace::Rings {
            radius: 4,
            scales: 2,
            width: 30,
            height: 30,
            far_cell: FarCell::Goal,
            far_reached: Default::default(),
        };
        let text = serde_json::to_string(&new).unwrap();
        assert!(text.contains(r#""far_cell":"goal""#), "{text}");
        assert_eq!(serde_json::from_str::<SubgoalSpace>(&text).unwrap(), new);
    }

    /// A hierarchy saved before options could be interrupted runs its options to their end, and one
    /// that interrupts says so in what it saves.
    #[test]
    fn a_hierarchy_saved_without_interruption_runs_its_options_out() {
        let old = r#"{"levels":2,"subgoal_steps":8,"adaptive":false,"spaces":[],"hand_down_value":0.5}"#;
        let spec: HierSpec = serde_json::from_str(old).unwrap();
        assert_eq!((spec.interrupt, spec.no_backtrack, spec.follow_walls), (None, NoBacktrack::Off, false));
        let text = serde_json::to_string(&spec).unwrap();
        assert!(
            !text.contains("interrupt") && !text.contains("no_backtrack") && !text.contains("follow_walls"),
            "{text}"
        );
        let new = HierSpec { interrupt: Some(0.05), no_backtrack: NoBacktrack::Episode, follow_walls: true, ..spec };
        let text = serde_json::to_string(&new).unwrap();
        assert!(text.contains(r#""interrupt":0.05"#) && text.contains(r#""no_backtrack":"episode""#), "{text}");
        assert!(text.contains(r#""follow_walls":true"#), "{text}");
        assert_eq!(serde_json::from_str::<HierSpec>(&text).unwrap(), new);
    }
}
