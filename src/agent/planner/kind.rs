//! The planners by name.

use super::astar::AStar;
use super::dstar_lite::DStarLite;
use crate::agent::Policy;
use crate::names::named;

named! {
    /// A classical planner, by its name on the command line.
    pub enum Planner ("planner") {
        /// A* on the true map (`astar`).
        Astar = "astar",
        /// D* Lite on the belief map (`dstar-lite`).
        DstarLite = "dstar-lite",
    }
}

impl Planner {
    /// The planner as a policy.
    pub fn policy(self) -> Box<dyn Policy> {
        match self {
            Planner::Astar => Box::new(AStar::default()),
            Planner::DstarLite => Box::new(DStarLite::default()),
        }
    }
}
