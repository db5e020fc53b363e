//! How a local learner uses the grid's symmetries and remembers its moves: the `[local]` settings, read
//! only with the local observation, and the acting rules a policy takes from them.

use serde::{Deserialize, Serialize};

use super::policy::Acting;
use crate::world::env::ObsEncoding;
use crate::world::sensing::LocalLayout;

/// The local learner's switches (`[local]` in a configuration file).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LocalConfig {
    /// Whether a local learner replays each transition turned by one of the grid's eight symmetries
    /// (quarter turns and mirrors of its window, goal and action), drawn at random
    /// ([`crate::agent::symmetric::turn_batch`]): it learns every experience in all orientations.
    pub turned_replay: bool,
    /// Whether a local policy acts on its values averaged over the eight symmetries
    /// ([`crate::agent::symmetric::SymmetricValues`]): its greedy choices then have no preferred
    /// direction. Acting only (evaluation, and what a saved policy does); exploration is unchanged.
    pub symmetric_acting: bool,
    /// Whether a flat local policy leaves out, at each move, the moves it already took from the
    /// rover's cell in the episode, while another is left that does not lead into a cell its window
    /// shows blocked: a greedy policy whose window barely changes between two cells would otherwise
    /// drive back and forth between them. Acting only; the hierarchies' high levels do the same by
    /// `hier.mask_repeats`.
    pub mask_repeats: bool,
}

impl Default for LocalConfig {
    fn default() -> Self {
        Self { turned_replay: true, symmetric_acting: true, mask_repeats: true }
    }
}

impl LocalConfig {
    /// How a policy of observation `obs` acts, its local inputs of `layout`: a local policy as these
    /// switches say, any other plainly.
    pub fn acting(&self, obs: ObsEncoding, layout: LocalLayout) -> Acting {
        if obs != ObsEncoding::Local {
            return Acting::PLAIN;
        }
        Acting { symmetric: self.symmetric_acting.then_some(layout), mask_repeats: self.mask_repeats }
    }

    /// Whether replayed batches are turned: a local learner's, as `turned_replay` says.
    pub fn turns_replay(&self, obs: ObsEncoding) -> bool {
        obs == ObsEncoding::Local && self.turned_replay
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_local_policies_use_the_acting_rules() {
        let on = LocalConfig::default();
        assert_eq!(
            on.acting(ObsEncoding::Local, LocalLayout::window(4)),
            Acting { symmetric: Some(LocalLayout::window(4)), mask_repeats: true }
        );
        assert_eq!(on.acting(ObsEncoding::OneHot, LocalLayout::window(4)), Acting::PLAIN);
        let off = LocalConfig { symmetric_acting: false, mask_repeats: false, ..on };
        assert_eq!(off.acting(ObsEncoding::Local, LocalLayout::window(4)), Acting::PLAIN);
        assert!(on.turns_replay(ObsEncoding::Local) && !on.turns_replay(ObsEncoding::Coords));
    }
}
