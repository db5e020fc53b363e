//! How often a policy's moves start a shortest way over the rover's belief to the goal of that move (the
//! low level's goal: the innermost subgoal under way, or the episode's goal): the moves' agreement with
//! the belief planner, the teacher of `dqn.teacher` and D* Lite's way with the same sensor. Counted in
//! evaluation by an [`EpisodeSink`] beside the policy, which acts as always; the search is the
//! diagnostic's, over what the rover had sensed when it chose the move, and never reaches the policy.

use serde::{Deserialize, Serialize};

use super::eval::{EpisodeSink, Sensed};
use super::teacher::Teacher;
use crate::world::env::{Action, Observation, Outcome, Step};
use crate::world::sensing::Belief;
use crate::world::{Cell, Move};

/// Moves counted and moves that agreed, in one class of moves.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct AgreementCount {
    /// Moves whose goal the belief joined to the rover (the others have no shortest way to agree with).
    pub moves: u64,
    /// Of those, the moves onto a cell one step nearer the goal over the belief.
    pub agreed: u64,
}

impl AgreementCount {
    /// The share of the moves that agreed; `None` without moves.
    pub fn share(&self) -> Option<f64> {
        (self.moves > 0).then(|| self.agreed as f64 / self.moves as f64)
    }

    fn count(&mut self, agreed: bool) {
        self.moves += 1;
        self.agreed += u64::from(agreed);
    }

    fn add(&mut self, other: &AgreementCount) {
        self.moves += other.moves;
        self.agreed += other.agreed;
    }
}

/// The moves' agreement with the belief planner over a set of episodes, in all and by class.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Agreement {
    /// Every move whose goal the belief joined to the rover.
    pub all: AgreementCount,
    /// The moves of the episodes that did not reach the goal.
    pub lost: AgreementCount,
    /// The moves whose goal lay beyond the fine window (a far subgoal, or a far goal for a flat policy).
    pub far: AgreementCount,
    /// The moves where the belief's way bends: no move that starts a shortest way brings the rover
    /// nearer the goal as the crow flies (Manhattan), so the way first goes round.
    pub bending: AgreementCount,
    /// The moves the fine window does not settle: the moves that start a shortest way over the belief
    /// differ from those over what the window shows of it (beyond it every cell unknown). What decides
    /// them lies beyond the window, where the networks read the belief as block fractions or not at all.
    /// ([`AgreementSink::settled_within`] judges it at another radius.)
    #[serde(default)]
    pub unsettled: AgreementCount,
    /// The radius in cells of the window `unsettled` was judged by.
    #[serde(default)]
    pub settled_within: u16,
}

impl Agreement {
    /// Both sets of episodes together.
    pub fn add(&mut self, other: &Agreement) {
        self.all.add(&other.all);
        self.lost.add(&other.lost);
        self.far.add(&other.far);
        self.bending.add(&other.bending);
        self.unsettled.add(&other.unsettled);
        self.settled_within = self.settled_within.max(other.settled_within);
    }
}

/// An [`EpisodeSink`] that counts the [`Agreement`] of the moves it is shown. It needs the rover's
/// belief ([`EpisodeSink::sensed`]); in a world without one it counts nothing.
#[derive(Clone, Debug, Default)]
pub struct AgreementSink {
    teacher: Teacher,
    /// The belief, the rover's cell and the fine window's radius when the next move is chosen.
    belief: Option<Belief>,
    agent: Cell,
    window: u16,
    /// The radius the `unsettled` class is judged at (`None`: the fine window's).
    settled_within: Option<u16>,
    /// The episode's goal.
    goal: Cell,
    episode: Agreement,
    total: Agreement,
}

impl AgreementSink {
    /// A sink with nothing counted.
    pub fn new() -> Self {
        Self::default()
    }

    /// A sink that judges which moves are settled ([`Agreement::unsettled`]) by what a window of
    /// `radius` cells round the rover would show, not the policy's own: how far out the cells that
    /// decide a move lie.
    pub fn settled_within(radius: u16) -> Self {
        Self { settled_within: Some(radius), ..Self::default() }
    }

    /// The agreement over the episodes that have ended.
    pub fn agreement(&self) -> Agreement {
        self.total
    }
}

impl EpisodeSink for AgreementSink {
    fn begin(&mut self, obs: &Observation) {
        // The belief is left to `sensed`, which follows every reset in a world that senses and
        // overwrites it in place.
        self.goal = obs.goal;
        self.episode = Agreement::default();
    }

    fn step(&mut self, action: Action, _step: &Step, subgoals: &[(usize, Cell)]) {
        let Some(belief) = &self.belief else { return };
        let (agent, target) = (self.agent, subgoals.last().map_or(self.goal, |&(_, c)| c));
        let labels = self.teacher.labels(belief, agent, target);
        if labels == 0 {
            return;
        }
        let agreed = action < 8 && labels & (1 << action) != 0;
        let nearer = Move::ALL.iter().enumerate().any(|(a, m)| {
            let (dx, dy) = m.delta();
            let next = Cell::new((agent.x as i32 + dx) as u16, (agent.y as i32 + dy) as u16);
            labels & (1 << a) != 0 && next.manhattan(target) < agent.manhattan(target)
        });
        self.episode.all.count(agreed);
        if agent.chebyshev(target) > self.window {
            self.episode.far.count(agreed);
        }
        if !nearer {
            self.episode.bending.count(agreed);
        }
        let radius = self.settled_within.unwrap_or(self.window);
        self.episode.settled_within = radius;
        if self.teacher.labels_in_window(belief, agent, target, radius) != labels {
            self.episode.unsettled.count(agreed);
        }
    }

    fn end(&mut self, outcome: Outcome) {
        if outcome != Outcome::Success {
            self.episode.lost = self.episode.all;
        }
        self.total.add(&self.episode);
        self.episode = Agreement::default();
    }

    fn sensed(&mut self, sensed: &Sensed) {
        match &mut self.belief {
            Some(b) => b.clone_from(sensed.belief),
            None => self.belief = Some(sensed.belief.clone()),
        }
        self.agent = sensed.agent;
        self.window = sensed.sensing.window;
    }
}

#[cfg(test)]
mod tests {
    use super::super::teacher::tests::belief;
    use super::*;
    use crate::world::env::StepInfo;
    use crate::world::sensing::SensingConfig;

    fn step() -> Step {
        let obs = Observation::at(Cell::new(0, 0), Cell::new(0, 0));
        Step { obs, reward: 0.0, terminated: false, truncated: false, info: StepInfo::default() }
    }

    const UP: Action = 0;
    const LEFT: Action = 2;
    const RIGHT: Action = 3;

    #[test]
    fn counts_the_moves_that_start_a_shortest_way_by_class() {
        let sensing = SensingConfig { window: 1, ..SensingConfig::default() };
        let goal = Cell::new(0, 2);
        let mut sink = AgreementSink::new();
        let sense = |sink: &mut AgreementSink, b: &Belief, agent: Cell| {
            sink.sensed(&Sensed { belief: b, sensing: &sensing, agent, plan: &[] })
        };

        // A wall seen between the rover and the goal, open at the right end: the way bends, and the goal
        // lies beyond the window. Right agrees, left does not; the episode is lost.
        let wall = belief(&["....", "###.", "...."]);
        sink.begin(&Observation::at(Cell::new(0, 0), goal));
        sense(&mut sink, &wall, Cell::new(0, 0));
        sink.step(RIGHT, &step(), &[]);
        sense(&mut sink, &wall, Cell::new(1, 0));
        sink.step(LEFT, &step(), &[]);
        sink.end(Outcome::Timeout);
        let one = AgreementCount { moves: 2, agreed: 1 };
        let none = AgreementCount::default();
        let first = Agreement { all: one, lost: one, far: one, bending: one, unsettled: none, settled_within: 1 };
        assert_eq!(sink.agreement(), first, "judged by the sensor's window of radius 1");

        // On open ground under a subgoal one cell up: the move is towards the subgoal, not the goal; the
        // episode is won, the way straight and within the window. A goal seen blocked counts no move.
        let open = belief(&["....", "....", "...."]);
        sink.begin(&Observation::at(Cell::new(0, 0), goal));
        sense(&mut sink, &open, Cell::new(0, 0));
        sink.step(UP, &step(), &[(1, Cell::new(0, 1))]);
        sense(&mut sink, &belief(&["#...", "....", "...."]), Cell::new(0, 1));
        sink.step(RIGHT, &step(), &[(1, Cell::new(0, 2))]);
        sink.end(Outcome::Success);
        let a = sink.agreement();
        assert_eq!(a.all, AgreementCount { moves: 3, agreed: 2 });
        assert_eq!((a.lost, a.far, a.bending), (one, one, one), "the won, straight, near move adds to none");
        assert_eq!(a.all.share(), Some(2.0 / 3.0));
        assert_eq!(AgreementCount::default().share(), None);
        assert_eq!(a.unsettled, none, "the window showed the wall's open end, or no wall");

        // A wall wider than the window, open at its east end only: the window shows no end, so both
        // ways round look as short from it, and what settles the move lies beyond.
        let wide = belief(&["......", "#####.", "......"]);
        sink.begin(&Observation::at(Cell::new(2, 0), Cell::new(2, 2)));
        sense(&mut sink, &wide, Cell::new(2, 0));
        sink.step(RIGHT, &step(), &[]);
        sink.end(Outcome::Success);
        assert_eq!(sink.agreement().unsettled, AgreementCount { moves: 1, agreed: 1 });
        assert_eq!(sink.agreement().all, AgreementCount { moves: 4, agreed: 3 });
        // Judged by a window that reaches both ends of the wall, the move is settled.
        let mut wider = AgreementSink::settled_within(3);
        wider.begin(&Observation::at(Cell::new(2, 0), Cell::new(2, 2)));
        sense(&mut wider, &wide, Cell::new(2, 0));
        wider.step(RIGHT, &step(), &[]);
        wider.end(Outcome::Success);
        assert_eq!((wider.agreement().all.moves, wider.agreement().unsettled), (1, none));
        assert_eq!(wider.agreement().settled_within, 3);
    }

    #[test]
    fn a_world_without_a_belief_counts_nothing() {
        let mut sink = AgreementSink::new();
        sink.begin(&Observation::at(Cell::new(0, 0), Cell::new(0, 2)));
        sink.step(UP, &step(), &[]);
        sink.end(Outcome::Timeout);
        assert_eq!(sink.agreement(), Agreement::default());
    }
}
