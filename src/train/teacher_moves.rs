//! A diagnostic policy: a policy's levels choose as always, and each move that leaves the belief's
//! shortest way to its goal (the innermost subgoal under way, or the episode's goal) is replaced by one
//! that keeps to it, the belief planner's move (the teacher's labels, D* Lite's way with the same
//! sensor). It measures what the levels above the moves are worth when the moves drive as the belief
//! planner would. It searches the belief at act time, so its figures are not the policy's: they bound
//! what a better low level could add.

use serde::{Deserialize, Serialize};

use super::teacher::Teacher;
use crate::agent::{Policy, SubgoalEnd};
use crate::world::Cell;
use crate::world::env::{Action, Env, Observation};

/// Moves made and moves replaced by [`TeacherMoves`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct ReplacedMoves {
    /// Moves made.
    pub moves: u64,
    /// Of those, the ones the belief planner's move replaced.
    pub replaced: u64,
}

impl ReplacedMoves {
    /// The share of the moves replaced; `None` without moves.
    pub fn share(&self) -> Option<f64> {
        (self.moves > 0).then(|| self.replaced as f64 / self.moves as f64)
    }

    /// Both counts together.
    pub fn add(&mut self, other: &ReplacedMoves) {
        self.moves += other.moves;
        self.replaced += other.replaced;
    }
}

/// `inner`, its levels choosing as always, with each move that leaves the belief's shortest way to its
/// goal (the innermost subgoal under way, or the episode's goal) replaced by the first move that keeps
/// to it: what the levels above the moves are worth when the moves drive as the belief planner would.
/// It searches the belief at act time, so its figures are not the policy's. In a world without a
/// belief, or where the belief does not join the rover to the goal of a move, the move is `inner`'s.
pub struct TeacherMoves<'a> {
    inner: &'a mut dyn Policy,
    teacher: Teacher,
    counts: ReplacedMoves,
}

impl<'a> TeacherMoves<'a> {
    /// `inner`, its moves to be replaced where they leave the belief's way.
    pub fn new(inner: &'a mut dyn Policy) -> Self {
        Self { inner, teacher: Teacher::default(), counts: ReplacedMoves::default() }
    }

    /// The moves made and replaced so far.
    pub fn counts(&self) -> ReplacedMoves {
        self.counts
    }
}

impl Policy for TeacherMoves<'_> {
    fn act(&mut self, env: &dyn Env, obs: &Observation) -> Action {
        let action = self.inner.act(env, obs);
        self.counts.moves += 1;
        let Some(belief) = env.belief() else { return action };
        // Level 1's subgoal under way, the innermost, is the one this move was chosen for (read without
        // building the list of every level's, at every move).
        let goal = self.inner.subgoal(1).unwrap_or(obs.goal);
        let labels = self.teacher.labels(belief, obs.agent, goal);
        if labels == 0 || (action < 8 && labels & (1 << action) != 0) {
            return action;
        }
        self.counts.replaced += 1;
        // The first move in the order of `Move::ALL` that starts a shortest way.
        labels.trailing_zeros() as Action
    }

    fn reset(&mut self) {
        self.inner.reset();
    }

    fn subgoals(&self) -> Vec<(usize, Cell)> {
        self.inner.subgoals()
    }

    fn subgoal(&self, level: usize) -> Option<Cell> {
        self.inner.subgoal(level)
    }

    fn subgoal_ended(&self, level: usize) -> Option<SubgoalEnd> {
        self.inner.subgoal_ended(level)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::Move;
    use crate::world::env::{GridEnv, ObsEncoding, ResetOptions};
    use crate::world::sensing::SensingConfig;
    use crate::world::terrain::parse_ascii;

    /// Always the same move.
    struct Always(Action);

    impl Policy for Always {
        fn act(&mut self, _env: &dyn Env, _obs: &Observation) -> Action {
            self.0
        }
    }

    #[test]
    fn moves_off_the_way_are_replaced_and_counted() {
        // A wall across the field but for its east end, the goal behind it: from the start the belief's
        // way runs east along the wall.
        let terrain = parse_ascii("......\n####..\nS.....\n", "wall").unwrap();
        let env = GridEnv::new(terrain, 0).unwrap().with_encoding(ObsEncoding::Local);
        let mut env = env.with_sensing(SensingConfig::default()).unwrap();
        let obs = env.reset(ResetOptions::goal(Cell::new(0, 2))).unwrap();
        let (left, right) = (Move::Left as Action, Move::Right as Action);
        let mut always_left = Always(left);
        let mut moves = TeacherMoves::new(&mut always_left);
        assert_eq!(moves.act(&env, &obs), right, "west leaves the way round the wall's end");
        let mut always_right = Always(right);
        let mut kept = TeacherMoves::new(&mut always_right);
        assert_eq!(kept.act(&env, &obs), right, "a move on the way is kept");
        assert_eq!(moves.counts(), ReplacedMoves { moves: 1, replaced: 1 });
        assert_eq!(kept.counts(), ReplacedMoves { moves: 1, replaced: 0 });
        assert_eq!(moves.counts().share(), Some(1.0));
        assert_eq!(ReplacedMoves::default().share(), None);
    }
}
