//! The learners by name, and the one table of what sets each apart: adding an algorithm is a row here.

use crate::names::named;

named! {
    /// The learners marsnav trains (the hierarchical ones first, then the paper's Table 2 order).
    pub enum Algo ("algorithm") {
        /// Goal-driven hierarchical DQN: the hierarchy with hindsight in every level
        /// ([`HierConfig`](crate::agent::hierarchy::HierConfig)).
        GdhDqn = "gdh-dqn",
        /// The hierarchy without hindsight (Kulkarni et al.): subgoal cells above, moves below.
        HDqn = "h-dqn",
        /// DQN with Hindsight Experience Replay ([`HerConfig`](crate::agent::replay::HerConfig)): the
        /// low level of GDH-DQN alone.
        DqnHer = "dqn-her",
        /// DQN on the sparse reward.
        Dqn = "dqn",
        /// DQN on the sparse reward plus potential-based distance shaping
        /// ([`ShapeConfig`](crate::agent::ShapeConfig)).
        DqnShape = "dqn-shape",
    }
}

/// How the levels above the moves learn from their options.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HighLearningKind {
    /// GDH-DQN's: the reached cell as the hindsight action, relabelled goals, subgoal rewards.
    Hindsight,
    /// H-DQN's: the option as chosen, the task's reward (intrinsic at the levels below the top).
    Plain,
}

/// What a learner is made of.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Recipe {
    /// Levels of subgoals above the moves, or the moves alone.
    pub hierarchical: bool,
    /// Whether the moves' replay relabels goals with HER.
    pub her: bool,
    /// Whether the moves learn from a distance-shaped reward.
    pub shaped: bool,
    /// How the levels above learn (read only when `hierarchical`).
    pub high: HighLearningKind,
}

impl Algo {
    /// What the learner is made of: the one place the algorithms differ.
    pub const fn recipe(self) -> Recipe {
        use HighLearningKind::{Hindsight, Plain};
        let (hierarchical, her, shaped, high) = match self {
            Algo::GdhDqn => (true, true, false, Hindsight),
            Algo::HDqn => (true, false, false, Plain),
            Algo::DqnHer => (false, true, false, Plain),
            Algo::Dqn => (false, false, false, Plain),
            Algo::DqnShape => (false, false, true, Plain),
        };
        Recipe { hierarchical, her, shaped, high }
    }

    /// Whether it uses the hierarchy's levels; the others are the low level alone.
    pub fn is_hierarchical(self) -> bool {
        self.recipe().hierarchical
    }

    /// Whether the low level relabels goals with HER.
    pub fn uses_her(self) -> bool {
        self.recipe().her
    }
}

/// What acts in an evaluation: a policy learned by an algorithm, or a classical planner; written as its
/// name (`gdh-dqn`, `dstar-lite`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Actor {
    /// A saved policy of this learner.
    Learned(Algo),
    /// A planner.
    Planner(crate::agent::planner::Planner),
}

impl Actor {
    /// Its name in reports.
    pub fn name(self) -> &'static str {
        match self {
            Actor::Learned(a) => a.name(),
            Actor::Planner(p) => p.name(),
        }
    }
}

impl std::fmt::Display for Actor {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl serde::Serialize for Actor {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

impl<'de> serde::Deserialize<'de> for Actor {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = <std::borrow::Cow<'de, str> as serde::Deserialize>::deserialize(d)?;
        match (s.parse::<Algo>(), s.parse::<crate::agent::planner::Planner>()) {
            (Ok(a), _) => Ok(Actor::Learned(a)),
            (_, Ok(p)) => Ok(Actor::Planner(p)),
            _ => Err(serde::de::Error::custom(format!("'{s}' names neither a learner nor a planner"))),
        }
    }
}
