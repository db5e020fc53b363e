//! The worlds a policy runs in, by name.

use crate::names::named;

named! {
    /// The world a policy trains or is evaluated in.
    #[derive(Default)]
    pub enum EnvKind ("env") {
        /// The paper's grid: moves between cells, collisions by lookup.
        #[default]
        Grid = "grid",
        /// The rapier2d world: moves are drives of the rover body, collisions are contacts
        /// ([`PhysicsConfig`](crate::world::physics::PhysicsConfig)).
        Physics = "physics",
    }
}
