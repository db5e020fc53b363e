//! The hierarchy end to end: GDH-DQN learns the 10×10 map on a bounded budget, every level count and
//! both action spaces train and evaluate, a saved hierarchical policy evaluates as it did in training,
//! and hierarchies that do not fit the terrain are refused.

use std::sync::atomic::AtomicBool;

use marsnav::agent::hierarchy::{ActionSpace, FarCell, Levels, SubgoalSpace};
use marsnav::train::{Algo, TrainConfig};
use marsnav::train::{Quiet, TrainObserver, TrainRun, TrainState, train};
use marsnav::usecase::{Agent, EvalSpec, FieldSetSpec, RunSpec, eval_fields, eval_policy, train_to_dir};
use marsnav::world::env::{Env, GridEnv};
use marsnav::world::terrain::Terrain;

fn run(cfg: &TrainConfig, terrain: &str) -> TrainRun {
    let mut env = GridEnv::new(Terrain::bundled(terrain).unwrap(), cfg.seed).unwrap();
    train(&mut env, cfg, &mut Quiet, &AtomicBool::new(false)).unwrap()
}

#[test]
fn gdh_dqn_solves_the_10x10_map_on_a_bounded_budget() {
    let cfg = TrainConfig { algo: Algo::GdhDqn, episodes: 8_000, seed: 1, eval_every: 0, ..TrainConfig::default() };
    let r = run(&cfg, "paper-10x10");
    assert_eq!(r.spec.levels, 2, "the adaptive rule picks two levels on 10×10");
    let e = r.final_eval.stats;
    assert!(e.success_rate >= 0.95, "greedy success {:.3} after {} episodes", e.success_rate, r.episodes);
    assert!(e.collision_rate <= 0.02, "collisions {:.3}", e.collision_rate);
    assert!(r.high_updates[0] > 1_000, "the high level learned: {:?} gradient steps", r.high_updates);
    // Under ε-greedy moves the low level still delivers most of the subgoals it is set (an untrained one
    // reaches a few per cent); the first window's rate is below.
    let (first, last) = (r.windows[0].subgoal_rate, r.windows.last().unwrap().subgoal_rate);
    assert!(last >= 0.5 && last > first, "subgoals reached: {first:.3} in the first window, {last:.3} in the last");
}

#[test]
fn every_level_count_and_both_action_spaces_train() {
    for (levels, space) in [
        (Levels::Fixed(1), ActionSpace::Map),
        (Levels::Fixed(2), ActionSpace::Window),
        (Levels::Fixed(3), ActionSpace::Map),
    ] {
        let mut cfg =
            TrainConfig { algo: Algo::GdhDqn, episodes: 300, seed: 2, eval_every: 0, ..TrainConfig::default() };
        cfg.hier.levels = levels;
        cfg.hier.action_space = space;
        let r = run(&cfg, "paper-10x10");
        let Levels::Fixed(n) = levels else { unreachable!() };
        assert_eq!(r.spec.levels, n as usize);
        assert_eq!(r.high.len(), n as usize - 1);
        let outputs = r.high.iter().map(|net| net.n_outputs()).collect::<Vec<_>>();
        match space {
            ActionSpace::Map => assert!(outputs.iter().all(|&n| n == 100), "{outputs:?}"),
            ActionSpace::Window => assert_eq!(outputs, vec![17 * 17]),
            ActionSpace::Rings => unreachable!("rings need the local observation: the next test"),
        }
        let e = r.final_eval.stats;
        assert!((e.success_rate + e.collision_rate + e.timeout_rate - 1.0).abs() < 1e-9);
    }
}

#[test]
fn a_saved_hierarchy_evaluates_as_in_training_and_refuses_other_maps() {
    let dir = tempfile::tempdir().unwrap();
    let config = TrainConfig { algo: Algo::GdhDqn, episodes: 400, seed: 3, eval_every: 200, ..TrainConfig::default() };
    let spec = RunSpec {
        terrain: Terrain::bundled("paper-10x10").unwrap(),
        config: config.resolve().unwrap(),
        out: dir.path().to_path_buf(),
    };
    let (summary, run) = train_to_dir(&spec, &mut Quiet, &AtomicBool::new(false)).unwrap();
    assert!(dir.path().join("policy/level-1.safetensors").exists());
    let (eval, report) = eval_policy(dir.path(), &EvalSpec::default()).unwrap();
    assert_eq!(eval.algo, Algo::GdhDqn);
    assert_eq!(report, run.final_eval, "the loaded hierarchy acts exactly as the trained one");
    assert_eq!(eval.eval, summary.eval);
    let err = eval_policy(
        dir.path(),
        &EvalSpec { terrain: Some(Terrain::bundled("paper-20x20").unwrap()), ..EvalSpec::default() },
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("10×10"), "{err}");
}

/// Far subgoals: the high level's actions are the window's cells and the rings' blocks, its policy
/// saves and evaluates exactly as in training (symmetric acting over the blocks included).
#[test]
fn a_hierarchy_of_far_subgoals_trains_saves_and_evaluates_as_in_training() {
    let dir = tempfile::tempdir().unwrap();
    let mut config = TrainConfig::defaults_for(marsnav::world::env::ObsEncoding::Local);
    for s in ["sensing.scales=2", "hier.action_space=\"rings\"", "episodes=150", "eval_every=0", "seed=4"] {
        config.set(s).unwrap();
    }
    let terrain = marsnav::world::terrain::GenSpec::parse("gen:gusev:30x30:5").unwrap().unwrap();
    let spec = RunSpec {
        terrain: terrain.terrain(&Default::default()).unwrap(),
        config: config.resolve().unwrap(),
        out: dir.path().to_path_buf(),
    };
    let (_, run) = train_to_dir(&spec, &mut Quiet, &AtomicBool::new(false)).unwrap();
    assert_eq!(run.high[0].n_outputs(), 81 + 2 * 25, "the window's cells, then two rings of 25 blocks");
    let space = run.spec.spaces[0];
    assert!(matches!(space, SubgoalSpace::Rings { radius: 4, scales: 2, far_cell: FarCell::Goal, .. }));
    let (_, report) = eval_policy(dir.path(), &EvalSpec::default()).unwrap();
    assert_eq!(report, run.final_eval, "the loaded hierarchy acts exactly as the trained one");
    // Every episode tallies the subgoals level 1 chose: at least one per move taken, some beyond the
    // window, and no more reached, far or missed than there can be.
    for e in &report.episodes {
        let g = e.subgoals;
        assert!(g.chosen >= 1 && g.reached <= g.chosen && g.far <= g.chosen && g.far_reached <= g.far, "{e:?}");
        assert!(g.missed_moves <= e.steps && g.chosen <= e.steps, "{e:?}");
        assert!(g.missed_on_return <= g.chosen - g.reached, "{e:?}");
    }
    assert!(report.episodes.iter().any(|e| e.subgoals.far > 0), "far subgoals are chosen");
    assert!(report.episodes.iter().any(|e| e.subgoals.missed_on_return > 0), "the undertrained low level turns back");
    let set = FieldSetSpec { fields: vec![spec.terrain.clone()], goals: Some(20), ..FieldSetSpec::default() };
    let (summary, _) = eval_fields(&Agent::Policy(dir.path().to_path_buf()), &set).unwrap();
    let g = summary.subgoals.expect("a hierarchy reports its subgoals");
    assert!(g.per_episode >= 1.0 && (0.0..=1.0).contains(&g.reached) && g.far > 0.0, "{g:?}");
    assert_eq!(summary.fields[0].subgoals, summary.subgoals, "one field: its figures are the pooled ones");
    let planner = Agent::Planner(marsnav::agent::planner::Planner::DstarLite, run.config.sensing);
    assert_eq!(eval_fields(&planner, &set).unwrap().0.subgoals, None, "a planner names no subgoals");
    // Its low level takes a move from a cell again in an episode only once every other open move has
    // been taken from there (the repeat mask), and never a move into a rock its window shows.
    let saved = marsnav::agent::Checkpoint::load(dir.path()).unwrap();
    assert!(saved.meta.acting().mask_repeats);
    let mut env = marsnav::usecase::grid_env(spec.terrain.clone(), saved.meta.obs, &saved.meta.sensing(), 0).unwrap();
    let goals = env.task().goals.clone();
    let mut policy = saved.policy(env.task().terrain.grid.len());
    let mut repeats = 0;
    let centre = space_with(space, FarCell::Centre);
    let window = saved.meta.sensing().window;
    let (mut far, mut off_centre) = (0, 0);
    for &goal in goals.iter().step_by(7) {
        let mut obs = env.reset(marsnav::world::env::ResetOptions::goal(goal)).unwrap();
        policy.reset();
        let mut taken = std::collections::HashSet::new();
        let mut last = None;
        loop {
            let a = policy.act(&env, &obs);
            let listed = policy.subgoals().iter().find(|&&(l, _)| l == 1).map(|&(_, c)| c);
            assert!(listed.is_some() && policy.subgoal(1) == listed, "level 1's subgoal, read without the list");
            // A far subgoal just chosen is the open cell of one of the rings' blocks nearest the goal, on
            // the belief of the moment; the centre rule would often have named another.
            let (s, belief) = (listed.unwrap(), env.belief().unwrap());
            if listed != last && s.chebyshev(obs.agent) > window {
                let blocks = (0..space.n_actions())
                    .filter(|&b| space.block_of_action(b).is_some())
                    .filter(|&b| space.target(obs.agent, b, goal, belief) == Some(s));
                let b = blocks
                    .min()
                    .unwrap_or_else(|| panic!("{s} from {} is no block's cell nearest the goal", obs.agent));
                far += 1;
                off_centre += (centre.target(obs.agent, b, goal, belief) != Some(s)) as usize;
            }
            last = listed;
            let open = marsnav::agent::open_moves(&obs);
            assert!(open[a] || !open.contains(&true), "a move into a seen rock at {}", obs.agent);
            if !taken.insert((obs.agent, a)) {
                repeats += 1;
                assert!((0..4).all(|m| !open[m] || taken.contains(&(obs.agent, m))), "a repeat at {}", obs.agent);
            }
            let step = env.step(a);
            obs = step.obs;
            if step.outcome().is_some() {
                break;
            }
        }
    }
    assert!(repeats > 0, "the undertrained policy comes back to cells: the rule is exercised");
    assert!(
        far > 0 && off_centre > 0,
        "far subgoals were chosen ({far}), some off their blocks' centres ({off_centre})"
    );
}

/// `space` executing its far subgoals at `far_cell`.
fn space_with(space: SubgoalSpace, far_cell: FarCell) -> SubgoalSpace {
    match space {
        SubgoalSpace::Rings { radius, scales, width, height, .. } => {
            SubgoalSpace::Rings { radius, scales, width, height, far_cell }
        }
        other => other,
    }
}

/// The shipped recipe of far subgoals reads as documented.
#[test]
fn the_far_subgoal_recipe_reads_as_documented() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/configs/far-subgoals.toml");
    let cfg = TrainConfig::from_toml(&std::fs::read_to_string(path).unwrap(), path).unwrap();
    assert_eq!(
        (cfg.algo, cfg.hier.action_space, cfg.hier.levels),
        (Algo::GdhDqn, ActionSpace::Rings, Levels::Fixed(2))
    );
    assert_eq!((cfg.sensing.scales, cfg.sensing.trace, cfg.sensing.window), (2, true, 4));
    let run = cfg.resolve().unwrap();
    assert_eq!(run.sensing.goal_distance, marsnav::world::sensing::GoalDistance::Capped);
    // Its pool: gusev and jezero ground at 30×30 and 60×60.
    let pool = concat!(env!("CARGO_MANIFEST_DIR"), "/configs/far-subgoals-pool.toml");
    assert_eq!(
        marsnav::usecase::read_pool_file(std::path::Path::new(pool)).unwrap(),
        ["gen:gusev:30x30:0-199", "gen:jezero:30x30:0-99", "gen:gusev:60x60:0-49", "gen:jezero:60x60:0-49"]
    );
    // Without the rings in the observation the far subgoals have nothing to name: refused in one line.
    let err =
        TrainConfig::from_toml("obs = \"local\"\nalgo = \"gdh-dqn\"\n[hier]\naction_space = \"rings\"\n", "c.toml");
    let err = err.unwrap_err().to_string();
    assert!(err.contains("sensing.scales") && !err.contains('\n'), "{err}");
}

#[test]
fn hierarchies_that_do_not_fit_are_refused() {
    let mut cfg = TrainConfig { algo: Algo::GdhDqn, episodes: 10, ..TrainConfig::default() };
    assert!(cfg.set("hier.levels=0").unwrap_err().to_string().contains("hier.levels"));
    cfg.hier.action_space = ActionSpace::Window;
    cfg.hier.window_radius = 12;
    let mut env = GridEnv::new(Terrain::bundled("paper-10x10").unwrap(), 0).unwrap();
    let err = train(&mut env, &cfg, &mut Quiet, &AtomicBool::new(false)).unwrap_err().to_string();
    assert!(err.contains("window_radius 12 is larger than the 10×10 map"), "{err}");
    // The same window fits the 20×20 map.
    let mut env = GridEnv::new(Terrain::bundled("paper-20x20").unwrap(), 0).unwrap();
    assert!(train(&mut env, &cfg, &mut Quiet, &AtomicBool::new(false)).is_ok());
}

/// Keeps the cell visits and step count of the last saved training state.
#[derive(Default)]
struct Visits(Vec<u32>, u64);

impl TrainObserver for Visits {
    fn on_state(&mut self, state: &TrainState) -> Result<(), marsnav::Error> {
        (self.0, self.1) = (state.run.visits.clone(), state.run.env_steps);
        Ok(())
    }
}

#[test]
fn training_counts_the_visits_that_novelty_weighted_exploration_draws_on() {
    let visits = |novelty: f64| {
        let mut cfg =
            TrainConfig { algo: Algo::GdhDqn, episodes: 300, seed: 4, eval_every: 200, ..TrainConfig::default() };
        cfg.hier.explore_novelty = novelty;
        let mut env = GridEnv::new(Terrain::bundled("paper-10x10").unwrap(), cfg.seed).unwrap();
        let mut v = Visits::default();
        train(&mut env, &cfg, &mut v, &AtomicBool::new(false)).unwrap();
        let grid = &env.task().terrain.grid;
        assert_eq!(v.0.len(), grid.len());
        assert_eq!(v.0.iter().map(|&n| n as u64).sum::<u64>(), v.1, "one visit per move");
        assert!(v.0.iter().enumerate().all(|(i, &n)| n == 0 || !grid.is_blocked(grid.cell(i))), "obstacles unvisited");
        v.0
    };
    assert_ne!(visits(0.0), visits(1.0), "the weights change which subgoals exploration draws");
}
