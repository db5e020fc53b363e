//! The hierarchy end to end: GDH-DQN learns the 10×10 map on a bounded budget, every level count and
//! both action spaces train and evaluate, a saved hierarchical policy evaluates as it did in training,
//! and hierarchies that do not fit the terrain are refused; options one at a time, on open ground.

use std::collections::HashSet;
use std::sync::atomic::AtomicBool;

use marsnav::agent::Policy;
use marsnav::agent::hierarchy::{
    ActionSpace, Chooser, FarCell, FarReached, HierConfig, HierSpec, Levels, NoBacktrack, OptionStack, SubgoalSpace,
};
use marsnav::train::{Algo, TrainConfig};
use marsnav::train::{Quiet, TrainObserver, TrainRun, TrainState, train};
use marsnav::usecase::{Agent, EvalSpec, FieldSetSpec, RunSpec, eval_fields, eval_policy, train_to_dir};
use marsnav::world::Cell;
use marsnav::world::env::{Env, GridEnv, Observation, Task};
use marsnav::world::sensing::{Belief, Knowledge, LocalLayout, View};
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
    assert!(eval.trained_on, "its own terrain is one it trained on");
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
    for s in [
        "sensing.scales=2",
        "hier.action_space=\"rings\"",
        "hier.interrupt=true",
        "episodes=150",
        "eval_every=0",
        "seed=4",
    ] {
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
    let margin = HierConfig::default().interrupt_margin;
    assert_eq!(run.spec.interrupt, Some(margin), "interrupting is saved with the hierarchy");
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
        let mut taken = HashSet::new();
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

    // With `hier.no_backtrack`, heading for a far subgoal it never steps back onto a cell it stood on
    // under that subgoal (or, with "episode", in the episode) while another open move is neither that
    // nor repeated from its cell. (Without the rule this policy does, on these very goals.)
    // Interrupting is off here: this undertrained level would change its subgoal nearly every move,
    // and so leave no option long enough to turn back in.
    for rule in [NoBacktrack::Option, NoBacktrack::Episode] {
        let mut saved = marsnav::agent::Checkpoint::load(dir.path()).unwrap();
        let hierarchy = saved.meta.hierarchy.as_mut().unwrap();
        (hierarchy.no_backtrack, hierarchy.interrupt) = (rule, None);
        let mut policy = saved.policy(env.task().terrain.grid.len());
        let (mut kept_off, grid) = (0, env.task().terrain.grid.clone());
        for &goal in goals.iter().step_by(7) {
            let mut under = HashSet::new();
            drive_far(&mut env, policy.as_mut(), goal, window, |m| {
                if m.new_option {
                    under.clear();
                }
                under.insert(m.obs.agent);
                let kept = if rule == NoBacktrack::Episode { m.episode } else { &under };
                let onto = |mv: usize| grid.neighbour(m.obs.agent, marsnav::world::Move::ALL[mv]);
                let back = |mv: usize| onto(mv).is_some_and(|c| kept.contains(&c));
                let open = marsnav::agent::open_moves(m.obs);
                let ahead: Vec<usize> =
                    (0..4).filter(|&mv| open[mv] && !m.taken.contains(&(m.obs.agent, mv)) && !back(mv)).collect();
                if m.far_option && !ahead.is_empty() {
                    assert!(
                        !back(m.action),
                        "{rule:?}: back onto {:?} under a far subgoal, {ahead:?} open",
                        onto(m.action)
                    );
                    kept_off += (0..4).any(|mv| open[mv] && back(mv)) as usize;
                }
            });
        }
        assert!(kept_off > 0, "{rule:?}: a way back was open under a far subgoal: the rule is exercised");
    }

    // With `hier.follow_walls` too, heading for a far subgoal beside a rock it sees (not the map's
    // edge), it never leaves the rock by a move away from the goal while another open move stays
    // beside a rock and is neither repeated from its cell nor back onto its trace. (Without the rule
    // this policy does, on these very goals.)
    let mut saved = marsnav::agent::Checkpoint::load(dir.path()).unwrap();
    let hierarchy = saved.meta.hierarchy.as_mut().unwrap();
    (hierarchy.no_backtrack, hierarchy.follow_walls, hierarchy.interrupt) = (NoBacktrack::Episode, true, None);
    let mut policy = saved.policy(env.task().terrain.grid.len());
    let (mut kept_to, grid) = (0, env.task().terrain.grid.clone());
    for &goal in goals.iter().step_by(3) {
        drive_far(&mut env, policy.as_mut(), goal, window, |m| {
            let (obs, a) = (m.obs, m.action);
            let view = obs.view;
            let on_map = |x: i32, y: i32| {
                let (x, y) = (obs.agent.x as i32 + x, obs.agent.y as i32 + y);
                (0..grid.width() as i32).contains(&x) && (0..grid.height() as i32).contains(&y)
            };
            let rock = |x: i32, y: i32| on_map(x, y) && view.at(x, y) == Knowledge::Blocked;
            let beside_rock =
                |(x, y): (i32, i32)| (-1..=1).any(|dy| (-1..=1).any(|dx| (dx, dy) != (0, 0) && rock(x + dx, y + dy)));
            let onto = |mv: usize| grid.neighbour(obs.agent, marsnav::world::Move::ALL[mv]);
            let away = |mv: usize| onto(mv).is_some_and(|c| c.manhattan(goal) > obs.agent.manhattan(goal));
            let back = |mv: usize| onto(mv).is_some_and(|c| m.episode.contains(&c));
            let open = marsnav::agent::open_moves(obs);
            let allowed = |mv: usize| open[mv] && !m.taken.contains(&(obs.agent, mv)) && !back(mv);
            let delta = |mv: usize| marsnav::world::Move::ALL[mv].delta();
            let leaves_away = |mv: usize| beside_rock((0, 0)) && !beside_rock(delta(mv)) && away(mv);
            if m.far_option && (0..4).any(|mv| allowed(mv) && beside_rock(delta(mv))) {
                assert!(!leaves_away(a), "off the rock at {} away from {goal} under a far subgoal", obs.agent);
                kept_to += (0..4).any(|mv| allowed(mv) && leaves_away(mv)) as usize;
            }
        });
    }
    assert!(kept_to > 0, "a way off the rock away from the goal was open under a far subgoal: the rule is exercised");
}

/// One greedy move of a policy of far subgoals, as the acting rules' checks see it.
struct FarMove<'a> {
    obs: &'a Observation,
    action: usize,
    /// Whether level 1's option changed with this move.
    new_option: bool,
    /// Whether the option under way is far: its subgoal lay beyond the window where it was chosen.
    far_option: bool,
    /// The moves taken from each cell before this one.
    taken: &'a HashSet<(Cell, usize)>,
    /// The cells stood on in the episode, this one included.
    episode: &'a HashSet<Cell>,
}

/// Drives `policy` greedily from `env`'s start to `goal`, handing `check` every move before it is made.
fn drive_far(env: &mut GridEnv, policy: &mut dyn Policy, goal: Cell, window: u16, mut check: impl FnMut(&FarMove)) {
    let mut obs = env.reset(marsnav::world::env::ResetOptions::goal(goal)).unwrap();
    policy.reset();
    let (mut taken, mut episode) = (HashSet::new(), HashSet::new());
    let (mut last, mut far_option) = (None, false);
    loop {
        let action = policy.act(&*env, &obs);
        let s = policy.subgoal(1);
        let new_option = s != last || policy.subgoal_ended(1).is_some();
        if new_option {
            far_option = s.is_some_and(|s| s.chebyshev(obs.agent) > window);
        }
        last = s;
        episode.insert(obs.agent);
        check(&FarMove { obs: &obs, action, new_option, far_option, taken: &taken, episode: &episode });
        taken.insert((obs.agent, action));
        let step = env.step(action);
        obs = step.obs;
        if step.outcome().is_some() {
            break;
        }
    }
}

/// `space` executing its far subgoals at `far_cell`.
fn space_with(space: SubgoalSpace, far_cell: FarCell) -> SubgoalSpace {
    match space {
        SubgoalSpace::Rings { radius, scales, width, height, far_reached, .. } => {
            SubgoalSpace::Rings { radius, scales, width, height, far_cell, far_reached }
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
    assert_eq!(cfg.episodes, 6000, "it trains half as long again as the default");
    assert_eq!((cfg.hier.interrupt, cfg.hier.interrupt_margin), (true, 0.02), "it interrupts at 0.02, not the default");
    assert_eq!(cfg.hier.no_backtrack, NoBacktrack::Episode, "under a far subgoal it keeps off the cells it stood on");
    assert!(cfg.hier.follow_walls, "under a far subgoal it keeps to a rock it is beside until it has come round");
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

// Options one at a time, on open ground: how far subgoals end and how a greedy level interrupts one.

/// An open square field of side `2 · half + 1` cells, its start in the middle.
fn open_field(half: usize) -> Task {
    let row = ".".repeat(2 * half + 1) + "\n";
    let text = row.repeat(half) + &".".repeat(half) + "S" + &".".repeat(half) + "\n" + &row.repeat(half);
    Task::new(marsnav::world::terrain::parse_ascii(&text, "open").unwrap()).unwrap()
}

/// Always picks action `.0` when valid (else the first valid one).
struct Pick(usize);
impl Chooser for Pick {
    fn choose(&mut self, _level: usize, _obs: &Observation, valid: &[bool], _fresh: &[bool]) -> usize {
        if valid[self.0] { self.0 } else { valid.iter().position(|&v| v).expect("some valid action") }
    }

    fn low_value(&mut self, _obs: &Observation) -> f32 {
        0.0
    }
}

#[test]
fn a_far_subgoal_gets_a_budget_by_its_distance_and_ends_once_seen_blocked() {
    let task = open_field(20);
    let grid = &task.terrain.grid;
    let cfg = HierConfig {
        levels: Levels::Fixed(2),
        action_space: ActionSpace::Rings,
        window_radius: 4,
        ..HierConfig::default()
    };
    assert!(HierSpec::resolve(&cfg, 0.95, 0, &task).unwrap_err().to_string().contains("sensing.scales"));
    let mut spec = HierSpec::resolve(&cfg, 0.95, 3, &task).unwrap();
    spec.on_view = true;
    assert_eq!(spec.space(1).n_actions(), 81 + 75);
    let mut stack = OptionStack::new(spec, grid.len());
    let (start, goal) = (task.terrain.start, Cell::new(40, 20));
    assert_eq!(start, Cell::new(20, 20));
    // Nothing sensed yet but the rover's own cell and the one block 9 cells east's centre row.
    let mut belief = Belief::new(41, 41);
    belief.mark(start, Knowledge::Free);
    for x in 25..=33 {
        belief.mark(Cell::new(x, 20), Knowledge::Blocked);
    }
    let layout = LocalLayout { window: 4, scales: 3, trace: false, crop: 0 };
    let obs = |agent: Cell, b: &Belief| Observation { agent, goal, view: View::capture(b, agent, layout) };
    let mut ended = Vec::new();
    stack.begin();
    // The block 9 cells east (second ring, block 13, x 25–33): the goal lies east of it on row 20,
    // which is seen blocked, so the subgoal is the block's cell nearest the goal not seen blocked:
    // (33, 19), south first.
    let t = stack.target(grid, Some(&belief), &obs(start, &belief), &mut Pick(81 + 25 + 13), &mut ended);
    assert_eq!(t, Cell::new(33, 19));
    let f = stack.frames()[0];
    assert!(f.far);
    assert_eq!(f.budget, 2 * 14, "two moves per cell of its 14-cell distance");
    // One move east, and the subgoal is then seen blocked: the option ends, missed.
    stack.moved(0.0);
    let next = Cell::new(21, 20);
    belief.mark(Cell::new(33, 19), Knowledge::Blocked);
    let t = stack.target(grid, Some(&belief), &obs(next, &belief), &mut Pick(81 + 25 + 13), &mut ended);
    assert_eq!(ended.len(), 1);
    assert_eq!((ended[0].frame.subgoal, ended[0].reached), (Cell::new(33, 19), next));
    assert_ne!(belief.at(t.x as i32, t.y as i32), Knowledge::Blocked, "the new subgoal is not seen blocked");
    // A window cell keeps the hierarchy's budget.
    stack.begin();
    stack.target(grid, Some(&belief), &obs(start, &belief), &mut Pick(41), &mut ended);
    assert_eq!((stack.frames()[0].budget, stack.frames()[0].far), (8, false));
}

#[test]
fn under_the_block_rule_a_far_subgoal_ends_once_the_rover_stands_in_its_block() {
    let task = open_field(20);
    let grid = &task.terrain.grid;
    let run = |far_reached| {
        let cfg = HierConfig {
            levels: Levels::Fixed(2),
            action_space: ActionSpace::Rings,
            window_radius: 4,
            far_reached,
            ..HierConfig::default()
        };
        let mut spec = HierSpec::resolve(&cfg, 0.95, 3, &task).unwrap();
        spec.on_view = true;
        let mut stack = OptionStack::new(spec, grid.len());
        let (start, goal) = (task.terrain.start, Cell::new(40, 20));
        let mut belief = Belief::new(41, 41);
        belief.mark(start, Knowledge::Free);
        let layout = LocalLayout { window: 4, scales: 3, trace: false, crop: 0 };
        let obs = |agent: Cell| Observation { agent, goal, view: View::capture(&belief, agent, layout) };
        let (mut ended, mut ends) = (Vec::new(), Vec::new());
        stack.begin();
        // The second ring's block east (x 25–33), executed as its cell nearest the goal.
        let block = 81 + 25 + 13;
        assert_eq!(stack.target(grid, Some(&belief), &obs(start), &mut Pick(block), &mut ended), Cell::new(33, 20));
        // East along row 20: the first ring names x 25–27, the block itself from x 28 on.
        for x in 21..=28 {
            stack.moved(0.0);
            stack.target(grid, Some(&belief), &obs(Cell::new(x, 20)), &mut Pick(block), &mut ended);
            if let Some(e) = ended.drain(..).next() {
                let named = stack.spec().space(1).index(e.frame.start, e.reached) == Some(e.frame.action);
                ends.push((x, named, e.achieved(stack.spec())));
            }
        }
        ends
    };
    assert_eq!(run(FarReached::Block), vec![(28, true, true)], "achieved at x 28, in the block its action names");
    assert_eq!(run(FarReached::Cell), vec![], "the cell rule drives on to (33, 20)");
}

/// Fixed values per action, chosen greedily.
struct Valued(Vec<f32>);
impl Chooser for Valued {
    fn choose(&mut self, _level: usize, _obs: &Observation, valid: &[bool], _fresh: &[bool]) -> usize {
        marsnav::agent::nn::argmax_masked(&self.0, valid)
    }

    fn low_value(&mut self, _obs: &Observation) -> f32 {
        0.0
    }

    fn values(&mut self, _level: usize, _obs: &Observation) -> Option<&[f32]> {
        Some(&self.0)
    }
}

#[test]
fn a_greedy_level_interrupts_its_subgoal_for_one_it_values_more_by_the_margin() {
    let task = open_field(10);
    let grid = &task.terrain.grid;
    let cfg = HierConfig {
        levels: Levels::Fixed(2),
        action_space: ActionSpace::Window,
        window_radius: 4,
        ..HierConfig::default()
    };
    let (start, goal) = (task.terrain.start, Cell::new(20, 10));
    let space = SubgoalSpace::Window { radius: 4, width: 21, height: 21 };
    // The level values the cell 4 east of the rover, whichever cell it stands on, and nothing else.
    let mut q = vec![0.0; space.n_actions()];
    q[space.index(start, Cell::new(14, 10)).unwrap() as usize] = 1.0;
    // One move east under the first subgoal, (14, 10): what the level does then.
    let after_a_move = |interrupt: Option<f32>, chooser: &mut dyn Chooser| {
        let mut spec = HierSpec::resolve(&cfg, 0.95, 0, &task).unwrap();
        spec.interrupt = interrupt;
        let mut stack = OptionStack::new(spec, grid.len());
        let mut ended = Vec::new();
        stack.begin();
        assert_eq!(stack.target(grid, None, &Observation::at(start, goal), chooser, &mut ended), Cell::new(14, 10));
        stack.moved(0.0);
        let t = stack.target(grid, None, &Observation::at(Cell::new(11, 10), goal), chooser, &mut ended);
        (t, ended.iter().map(|e| (e.frame.subgoal, e.reached)).collect::<Vec<_>>())
    };
    // From (11, 10) the level values (15, 10) at 1 and the subgoal under way at 0: interrupted.
    let (t, ended) = after_a_move(Some(0.05), &mut Valued(q.clone()));
    assert_eq!((t, ended), (Cell::new(15, 10), vec![(Cell::new(14, 10), Cell::new(11, 10))]));
    // Not by a margin above the difference, nor without the rule, nor for a chooser without values.
    assert_eq!(after_a_move(Some(1.5), &mut Valued(q.clone())), (Cell::new(14, 10), vec![]));
    assert_eq!(after_a_move(None, &mut Valued(q.clone())), (Cell::new(14, 10), vec![]));
    let pick = q.iter().position(|&v| v == 1.0).unwrap();
    assert_eq!(after_a_move(Some(0.0), &mut Pick(pick)), (Cell::new(14, 10), vec![]));
}
