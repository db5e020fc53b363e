//! The grid world keeps the paper's task and the env contract.

use marsnav::world::Cell;
use marsnav::world::env::{
    Collision, Env, GoalReward, GridEnv, ObsEncoding, Observation, Outcome, ResetOptions, StepInfo,
};
use marsnav::world::terrain::parse_ascii;

const UP: usize = 0;
const DOWN: usize = 1;
const LEFT: usize = 2;
const RIGHT: usize = 3;

/// North row first: obstacle at (1, 1).
fn env() -> GridEnv {
    GridEnv::new(parse_ascii("...\n.#.\nS..\n", "small").unwrap(), 0).unwrap()
}

#[test]
fn reaching_the_goal_is_plus_one_and_terminal() {
    let mut e = env();
    let obs = e.reset(ResetOptions::goal(Cell::new(2, 0))).unwrap();
    assert_eq!(obs.agent, Cell::new(0, 0));
    let s = e.step(RIGHT);
    assert_eq!((s.reward, s.terminated, s.truncated, s.obs.agent), (0.0, false, false, Cell::new(1, 0)));
    let s = e.step(RIGHT);
    assert_eq!((s.reward, s.terminated, s.outcome()), (1.0, true, Some(Outcome::Success)));
}

#[test]
fn obstacles_and_the_border_are_minus_one_and_terminal() {
    let mut e = env();
    e.reset(ResetOptions::goal(Cell::new(2, 2))).unwrap();
    e.step(RIGHT);
    let s = e.step(UP);
    assert_eq!((s.reward, s.terminated, s.outcome()), (-1.0, true, Some(Outcome::Collision)));
    assert_eq!(s.info.collision, Some(Collision::Obstacle(Cell::new(1, 1))));
    assert_eq!(s.obs.agent, Cell::new(1, 0), "the rover stays in its cell");
    e.reset(ResetOptions::goal(Cell::new(2, 2))).unwrap();
    let s = e.step(LEFT);
    assert_eq!((s.reward, s.info.collision), (-1.0, Some(Collision::Border)));
    e.reset(ResetOptions::goal(Cell::new(2, 2))).unwrap();
    assert_eq!(e.step(DOWN).info.collision, Some(Collision::Border));
}

#[test]
fn the_time_limit_truncates_without_terminating() {
    let mut e = env();
    assert_eq!(e.task().step_limit, 6);
    e.reset(ResetOptions::goal(Cell::new(2, 2))).unwrap();
    for i in 1..=6 {
        let s = e.step(if i % 2 == 1 { RIGHT } else { LEFT });
        assert!(!s.terminated);
        assert_eq!(s.truncated, i == 6, "step {i}");
        if i == 6 {
            assert_eq!(s.outcome(), Some(Outcome::Timeout));
        }
    }
}

#[test]
fn random_goals_are_reachable_free_cells_and_seeded() {
    let mut a = env();
    let mut b = env();
    let goals: Vec<Cell> = (0..200).map(|_| a.reset(ResetOptions::default()).unwrap().goal).collect();
    for g in &goals {
        assert!(a.task().goals.contains(g));
    }
    assert_eq!(goals.iter().collect::<std::collections::HashSet<_>>().len(), a.task().goals.len());
    let again: Vec<Cell> = (0..200).map(|_| b.reset(ResetOptions::default()).unwrap().goal).collect();
    assert_eq!(goals, again);
    let reseeded = a.reset(ResetOptions { seed: Some(0), ..ResetOptions::default() }).unwrap().goal;
    assert_eq!(reseeded, goals[0]);
}

#[test]
fn a_goal_outside_the_goal_set_is_refused() {
    let mut e = env();
    for bad in [Cell::new(1, 1), Cell::new(0, 0), Cell::new(7, 7)] {
        assert!(e.reset(ResetOptions::goal(bad)).is_err(), "{bad}");
    }
}

#[test]
fn reward_is_a_function_of_achieved_desired_and_info() {
    let e = env();
    let free = StepInfo::default();
    let hit = StepInfo { collision: Some(Collision::Border), steps: 1, physics: None };
    let (a, b) = (Cell::new(2, 2), Cell::new(0, 2));
    assert_eq!((e.compute_reward(a, a, &free), e.compute_terminated(a, a, &free)), (1.0, true));
    assert_eq!((e.compute_reward(a, b, &free), e.compute_terminated(a, b, &free)), (0.0, false));
    assert_eq!((e.compute_reward(a, a, &hit), e.compute_terminated(a, b, &hit)), (-1.0, true));
}

#[test]
fn observations_encode_the_two_cells() {
    let obs = Observation::at(Cell::new(0, 2), Cell::new(1, 0));
    let coords = env().with_encoding(ObsEncoding::Coords);
    assert_eq!(coords.obs_dim(), 4);
    let mut x = [0.0; 4];
    coords.encode(&obs, &mut x);
    assert_eq!(x, [-1.0, 1.0, 0.0, -1.0]);
    let one_hot = env();
    assert_eq!(one_hot.obs_dim(), 12);
    let mut x = [9.0; 12];
    one_hot.encode(&obs, &mut x);
    // agent x = 0 | agent y = 2 | goal x = 1 | goal y = 0
    assert_eq!(x, [1., 0., 0., 0., 0., 1., 0., 1., 0., 1., 0., 0.]);
}

#[test]
fn an_episode_can_start_elsewhere_but_not_anywhere() {
    let mut env = GridEnv::new(marsnav::world::terrain::Terrain::bundled("paper-10x10").unwrap(), 0).unwrap();
    let task = env.task().clone();
    let (start, goal) = (task.goals[10], task.goals[20]);
    let obs = env.reset(ResetOptions { goal: Some(goal), start: Some(start), ..ResetOptions::default() }).unwrap();
    assert_eq!((obs.agent, obs.goal), (start, goal));
    let rock =
        (0..task.terrain.grid.len()).map(|i| task.terrain.grid.cell(i)).find(|&c| task.terrain.grid.is_blocked(c));
    for bad in [goal, rock.expect("the map has rocks"), Cell::new(40, 40), Cell::new(12, 0)] {
        let err =
            env.reset(ResetOptions { goal: Some(goal), start: Some(bad), ..ResetOptions::default() }).unwrap_err();
        assert!(err.to_string().contains(&format!("start {bad}")), "{err}");
    }
    assert_eq!(env.reset(ResetOptions::goal(goal)).unwrap().agent, task.terrain.start, "by default the task's start");
    let given = ResetOptions { goal: Some(goal), start: Some(task.terrain.start), ..ResetOptions::default() };
    assert_eq!(env.reset(given).unwrap().agent, task.terrain.start, "the task's start may be given too");
    // Off the map to the east is off the map, not the next row.
    assert!(env.reset(ResetOptions::goal(Cell::new(12, 0))).is_err());
}

#[test]
fn a_world_without_its_belief_steps_alike_and_keeps_the_local_view() {
    let terrain = marsnav::world::terrain::Terrain::bundled("paper-20x20").unwrap();
    let mut with = GridEnv::new(terrain.clone(), 4).unwrap().with_encoding(ObsEncoding::Coords);
    let mut without = GridEnv::new(terrain.clone(), 4).unwrap().with_encoding(ObsEncoding::Coords).without_belief();
    assert!(with.belief().is_some() && without.belief().is_none());
    let (mut a, mut b) =
        (with.reset(ResetOptions::default()).unwrap(), without.reset(ResetOptions::default()).unwrap());
    for i in 0..500usize {
        assert_eq!(a, b);
        let (sa, sb) = (with.step(i * 7 % 4), without.step(i * 7 % 4));
        assert_eq!((sa.obs, sa.reward, sa.terminated, sa.truncated), (sb.obs, sb.reward, sb.terminated, sb.truncated));
        (a, b) = (sa.obs, sb.obs);
        if sa.done() {
            a = with.reset(ResetOptions::default()).unwrap();
            b = without.reset(ResetOptions::default()).unwrap();
        }
    }
    // The local encoding reads the belief: it keeps it regardless.
    let local = GridEnv::new(terrain, 4).unwrap().with_encoding(ObsEncoding::Local).without_belief();
    assert!(local.belief().is_some());
}
