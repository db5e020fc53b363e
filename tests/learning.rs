//! Learning works: DQN-HER solves the paper's 10×10 map within a bounded episode budget, and training
//! is reproducible bit for bit.

use std::sync::atomic::AtomicBool;

use marsnav::output::{Summary, TrainedOn};
use marsnav::train::{Algo, TrainConfig};
use marsnav::train::{Quiet, TrainRun, train};
use marsnav::world::env::{EnvKind, GridEnv};
use marsnav::world::terrain::Terrain;

fn run(cfg: &TrainConfig, terrain: &str) -> TrainRun {
    let mut env = GridEnv::new(Terrain::bundled(terrain).unwrap(), cfg.seed).unwrap();
    train(&mut env, cfg, &mut Quiet, &AtomicBool::new(false)).unwrap()
}

/// The paper's low-level network: the flat learner solves the small map with it, and faster.
fn paper_net(mut cfg: TrainConfig) -> TrainConfig {
    cfg.dqn.hidden = vec![256, 64];
    cfg
}

#[test]
fn dqn_her_solves_the_10x10_map_within_10000_episodes() {
    let cfg = paper_net(TrainConfig {
        algo: Algo::DqnHer,
        episodes: 10_000,
        seed: 1,
        eval_every: 0,
        ..TrainConfig::default()
    });
    let r = run(&cfg, "paper-10x10");
    let e = r.final_eval.stats;
    assert_eq!(e.goals, 75);
    assert!(e.success_rate >= 0.95, "greedy success {:.3} after {} episodes", e.success_rate, r.episodes);
    assert!(e.spl >= 0.9, "SPL {:.3}", e.spl);
}

#[test]
fn same_seed_same_results() {
    let cfg = paper_net(TrainConfig { episodes: 1_000, eval_every: 500, seed: 5, ..TrainConfig::default() });
    let strip = |r: &TrainRun| {
        let mut s = Summary::of(r, &TrainedOn::single("t", EnvKind::Grid));
        (s.wall_s, s.env_steps_per_s) = (0.0, 0.0);
        s
    };
    let (a, b) = (run(&cfg, "paper-10x10"), run(&cfg, "paper-10x10"));
    assert!(a.updates > 0, "learning must have started for the comparison to mean something");
    assert_eq!(strip(&a), strip(&b));
    assert_eq!(a.net, b.net, "weights are identical bit for bit");
    assert_eq!(a.high, b.high, "every level's");
    assert!(!a.high.is_empty() && a.high_updates[0] > 0, "the default learner is the hierarchy, learning");
    assert_eq!(format!("{:?}", a.windows), format!("{:?}", b.windows));
    let c = run(&TrainConfig { seed: 6, ..cfg }, "paper-10x10");
    assert_ne!(a.net, c.net, "another seed gives another run");
}

#[test]
fn every_algorithm_trains_and_reports_consistent_rates() {
    for &algo in Algo::ALL {
        let cfg = paper_net(TrainConfig { algo, episodes: 300, eval_every: 0, ..TrainConfig::default() });
        let r = run(&cfg, "paper-10x10");
        assert_eq!(r.episodes, 300);
        assert_eq!(r.windows.len(), 3);
        for w in &r.windows {
            let total = w.success_rate + w.collision_rate + w.timeout_rate;
            assert!((total - 1.0).abs() < 1e-9, "{algo}: rates sum to {total}");
            if algo.is_hierarchical() {
                assert!((0.0..=1.0).contains(&w.subgoal_rate), "{algo}: subgoal rate {}", w.subgoal_rate);
            } else {
                assert!(w.subgoal_rate.is_nan(), "{algo} has no subgoals");
            }
        }
        let e = r.final_eval.stats;
        assert!((e.success_rate + e.collision_rate + e.timeout_rate - 1.0).abs() < 1e-9);
        assert!(r.updates > 0, "{algo} took no gradient step");
        assert_eq!(r.high.len(), if algo.is_hierarchical() { 1 } else { 0 }, "{algo}: two levels on 10×10");
    }
}

#[test]
fn practice_episodes_draw_hard_goals_and_stay_out_of_the_training_figures() {
    use marsnav::train::PracticeConfig;
    use marsnav::world::Cell;
    use rand::SeedableRng;

    // The draw: a goal estimated as never reached against goals estimated as always reached.
    let terrain = Terrain::bundled("paper-10x10").unwrap();
    let env = GridEnv::new(terrain, 0).unwrap();
    let task = marsnav::world::env::Env::task(&env);
    let grid = &marsnav::world::CellFrame::of(&task.terrain.grid);
    let hard = task.goals[7];
    let mut estimate = vec![1.0f32; grid.len()];
    estimate[grid.index(hard)] = 0.0;
    let practice = PracticeConfig { fraction: 0.25, ..PracticeConfig::default() };
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let draws: Vec<Cell> = (0..2000).map(|_| practice.goal(&task.goals, grid, &estimate, &mut rng)).collect();
    let share = draws.iter().filter(|&&c| c == hard).count() as f64 / 2000.0;
    let expected = 1.0 / (1.0 + practice.floor as f64 * (task.goals.len() - 1) as f64);
    assert!((share - expected).abs() < 0.04, "hard goal drawn {share:.3}, expected {expected:.3}");
    assert!(draws.iter().all(|c| task.goals.contains(c)));
    // The estimate moves by `rate` towards each outcome.
    practice.update(&mut estimate, grid, hard, true);
    assert!((estimate[grid.index(hard)] - practice.rate).abs() < 1e-6);

    // In training: about a quarter of the episodes practise, and the curve counts the others only.
    let mut cfg = TrainConfig { algo: Algo::GdhDqn, episodes: 600, seed: 2, eval_every: 0, ..TrainConfig::default() };
    cfg.practice = practice;
    let r = run(&cfg, "paper-10x10");
    assert!((100..=200).contains(&r.practice_episodes), "{} practice episodes of 600", r.practice_episodes);
    let counted: u64 = r.windows.iter().map(|w| w.episodes).sum();
    assert_eq!(counted, r.episodes - r.practice_episodes);
    let s = Summary::of(&r, &TrainedOn::single("paper-10x10", EnvKind::Grid));
    assert_eq!(s.practice_episodes, r.practice_episodes);
    assert!((s.train.average_success_rate - r.successes as f64 / counted as f64).abs() < 1e-12);
    assert!(cfg.set("practice.fraction=1").unwrap_err().to_string().contains("practice.fraction"));
}

/// The cells training episodes start from.
#[derive(Default)]
struct Starts(Vec<marsnav::world::Cell>);

impl marsnav::train::EpisodeSink for Starts {
    fn begin(&mut self, obs: &marsnav::world::env::Observation) {
        self.0.push(obs.agent);
    }
    fn step(
        &mut self,
        _: marsnav::world::env::Action,
        _: &marsnav::world::env::Step,
        _: &[(usize, marsnav::world::Cell)],
    ) {
    }
    fn end(&mut self, _: marsnav::world::env::Outcome) {}
}

impl marsnav::train::TrainObserver for Starts {
    fn train_sink(&mut self, _episode: u64) -> Option<&mut dyn marsnav::train::EpisodeSink> {
        Some(self)
    }
}

#[test]
fn practice_episodes_with_random_starts_start_anywhere_but_on_their_goal() {
    use marsnav::train::PracticeConfig;
    use rand::SeedableRng;

    // The draw: uniform over the reachable cells and the start, never the goal.
    let env = GridEnv::new(Terrain::bundled("paper-10x10").unwrap(), 0).unwrap();
    let task = marsnav::world::env::Env::task(&env).clone();
    let practice = PracticeConfig { fraction: 0.5, random_start: true, ..PracticeConfig::default() };
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    let goal = task.goals[0];
    let draws: Vec<_> = (0..7600).map(|_| practice.start(&task.goals, task.terrain.start, goal, &mut rng)).collect();
    assert!(!draws.contains(&goal));
    let at_start = draws.iter().filter(|&&c| c == task.terrain.start).count();
    assert!((70..=135).contains(&at_start), "the start drawn {at_start} times of 7,600 (1 in 75 expected)");
    assert!(task.goals.iter().filter(|&&g| g != goal).all(|g| draws.contains(g)), "every other cell is drawn");

    // In training: the practice episodes start away from the task's start, the others at it.
    let mut cfg = TrainConfig { algo: Algo::GdhDqn, episodes: 400, seed: 4, eval_every: 0, ..TrainConfig::default() };
    cfg.practice = practice;
    let mut env = GridEnv::new(task.terrain.clone(), cfg.seed).unwrap();
    let mut starts = Starts::default();
    let r = train(&mut env, &cfg, &mut starts, &AtomicBool::new(false)).unwrap();
    let away = starts.0.iter().filter(|&&c| c != task.terrain.start).count() as u64;
    assert_eq!(starts.0.len(), 400);
    assert!(away <= r.practice_episodes && away + 20 >= r.practice_episodes, "{away} of {}", r.practice_episodes);
    assert!((150..=250).contains(&r.practice_episodes), "{} practice episodes of 400", r.practice_episodes);
    assert!(cfg.set("practice.random_start=maybe").is_err());
}
