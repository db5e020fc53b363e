//! The worlds a policy runs in, by name.

use serde::{Deserialize, Serialize};

use crate::error::Error;

/// The world a policy trains or is evaluated in.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum EnvKind {
    /// The paper's grid: moves between cells, collisions by lookup.
    #[default]
    Grid,
    /// The rapier2d world: moves are drives of the rover body, collisions are contacts
    /// ([`PhysicsConfig`](crate::world::physics::PhysicsConfig)).
    Physics,
}

impl EnvKind {
    /// Both worlds.
    pub const ALL: [EnvKind; 2] = [EnvKind::Grid, EnvKind::Physics];

    /// The name on the command line and in reports.
    pub fn name(self) -> &'static str {
        match self {
            EnvKind::Grid => "grid",
            EnvKind::Physics => "physics",
        }
    }
}

impl std::fmt::Display for EnvKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for EnvKind {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self, Error> {
        Self::ALL.into_iter().find(|a| a.name() == s).ok_or_else(|| Error::Unknown {
            what: "env",
            given: s.to_string(),
            valid: Self::ALL.map(EnvKind::name).join(", "),
        })
    }
}
