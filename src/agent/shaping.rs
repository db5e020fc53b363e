//! DQN-SHAPE's reward: the sparse reward plus a potential-based shaping term.
//!
//! With the potential Φ(s, g) = −scale · ‖s − g‖ (Euclidean distance in cells), a transition s → s′
//! earns the extra reward F = γ·Φ(s′, g) − Φ(s, g): positive for a move towards the goal, negative for
//! one away from it, so the shaped reward grows as the agent nears the goal. Potential-based shaping
//! leaves the optimal policy of the task unchanged, yet gives a dense learning signal. It uses only the
//! two cells the agent observes, no map knowledge (an obstacle between agent and goal is not seen).

use serde::{Deserialize, Serialize};

use crate::world::env::Observation;

/// DQN-SHAPE's settings.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ShapeConfig {
    /// Reward per cell of progress towards the goal.
    pub scale: f32,
}

impl Default for ShapeConfig {
    fn default() -> Self {
        Self { scale: 0.1 }
    }
}

impl ShapeConfig {
    /// The shaping term of a move from `obs` to `next` (same goal) under discount `gamma`.
    pub fn bonus(&self, obs: &Observation, next: &Observation, gamma: f32) -> f32 {
        let phi = |o: &Observation| -self.scale * o.agent.euclidean(o.goal);
        gamma * phi(next) - phi(obs)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::Cell;

    #[test]
    fn rewards_progress_and_penalises_retreat() {
        let s = ShapeConfig { scale: 0.1 };
        let g = Cell::new(5, 0);
        let at = |x| Observation::at(Cell::new(x, 0), g);
        assert!(s.bonus(&at(2), &at(3), 1.0) > 0.099);
        assert!(s.bonus(&at(3), &at(2), 1.0) < -0.099);
        assert_eq!(s.bonus(&at(4), &at(5), 0.9), 0.1);
    }
}
