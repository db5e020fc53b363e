//! The planners by name.

use super::astar::AStar;
use super::dstar_lite::DStarLite;
use crate::agent::Policy;
use crate::error::Error;

/// A classical planner, by its name on the command line.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Planner {
    /// A* on the true map (`astar`).
    Astar,
    /// D* Lite on the belief map (`dstar-lite`).
    DstarLite,
}

impl Planner {
    /// The name used on the command line and in reports.
    pub fn name(self) -> &'static str {
        match self {
            Planner::Astar => "astar",
            Planner::DstarLite => "dstar-lite",
        }
    }

    /// The planner as a policy.
    pub fn policy(self) -> Box<dyn Policy> {
        match self {
            Planner::Astar => Box::new(AStar::default()),
            Planner::DstarLite => Box::new(DStarLite::default()),
        }
    }
}

impl std::str::FromStr for Planner {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self, Error> {
        match s {
            "astar" => Ok(Planner::Astar),
            "dstar-lite" => Ok(Planner::DstarLite),
            _ => Err(Error::Unknown { what: "planner", given: s.into(), valid: "astar, dstar-lite".into() }),
        }
    }
}
