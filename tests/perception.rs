//! Perception: the sensor and belief map, the local observation under hindsight relabelling, the
//! classical planners, evaluation over field sets, and a local policy on fields and maps it never saw.

use std::sync::atomic::AtomicBool;

use marsnav::agent::Policy;
use marsnav::agent::planner::{AStar, DStarLite, Planner, astar_path};
use marsnav::agent::replay::{HerConfig, ReplayBuffer, Transition, sample_her};
use marsnav::train::{Agreement, Algo, Quiet, TrainConfig, evaluate};
use marsnav::usecase::{self, Agent, FieldSetSpec, RunSpec};
use marsnav::world::env::{Env, GoalReward, GridEnv, ObsEncoding, ResetOptions, StepInfo};
use marsnav::world::sensing::{Knowledge, SensingConfig, local_dim};
use marsnav::world::terrain::{Terrain, parse_ascii};
use marsnav::world::{Cell, Move};
use rand::SeedableRng;

fn local_env(text: &str, sensing: SensingConfig) -> GridEnv {
    let terrain = parse_ascii(text, "test").unwrap();
    GridEnv::new(terrain, 0).unwrap().with_encoding(ObsEncoding::Local).with_sensing(sensing).unwrap()
}

#[test]
fn the_belief_starts_unknown_each_episode_and_fills_with_what_was_in_sight() {
    let cfg = SensingConfig { range: 2.0, window: 3, ..SensingConfig::default() };
    let mut env = local_env(".....\n.....\n..#..\n.....\nS....\n", cfg);
    let obs = env.reset(ResetOptions::goal(Cell::new(4, 4))).unwrap();
    let b = env.belief().unwrap();
    assert_eq!(b.get(Cell::new(2, 0)), Knowledge::Free, "two cells away, in range");
    assert_eq!(b.get(Cell::new(3, 0)), Knowledge::Unknown, "three cells away, out of range");
    assert_eq!(obs.view.at(-1, 0), Knowledge::Blocked, "off the map is blocked");
    assert_eq!(obs.view.at(1, 1), Knowledge::Free);
    // Moving north-east brings the rock (2, 2) into sight; a new episode forgets it.
    env.step(Move::Right as usize);
    let s = env.step(Move::Up as usize);
    assert_eq!(env.belief().unwrap().get(Cell::new(2, 2)), Knowledge::Blocked);
    assert_eq!(s.obs.view.at(1, 1), Knowledge::Blocked, "the window is centred on the rover");
    env.reset(ResetOptions::goal(Cell::new(4, 4))).unwrap();
    assert_eq!(env.belief().unwrap().get(Cell::new(2, 2)), Knowledge::Unknown, "cleared at reset");
    assert_eq!(env.obs_dim(), local_dim(3));
}

#[test]
fn relabelling_a_local_transition_changes_the_goal_and_keeps_the_windows() {
    let mut env = local_env(".....\n.....\n..#..\n.....\nS....\n", SensingConfig::default());
    let mut obs = env.reset(ResetOptions::goal(Cell::new(4, 4))).unwrap();
    let mut episode = Vec::new();
    for m in [Move::Right, Move::Right, Move::Up] {
        let s = env.step(m as usize);
        let info = StepInfo { physics: None, ..s.info };
        episode.push(Transition { obs, action: m as u32, next: s.obs.agent, next_view: s.obs.view, info, expert: 0 });
        obs = s.obs;
    }
    let mut buffer = ReplayBuffer::new(16);
    buffer.push_episode(&episode);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let mut out = Vec::new();
    sample_her(&buffer, Some(&HerConfig::default()), &env, 400, &mut rng, &mut out);
    assert!(out.iter().any(|s| s.relabelled) && out.iter().any(|s| !s.relabelled));
    for s in &out {
        let stored = episode.iter().find(|t| t.obs.agent == s.obs.agent).unwrap();
        assert_eq!(s.obs.view, stored.obs.view, "the window before the move is the stored one");
        assert_eq!(s.next.view, stored.next_view, "and so is the window after it");
        assert_eq!(s.reward, env.compute_reward(s.next.agent, s.obs.goal, &stored.info));
        assert_eq!(s.terminated, env.compute_terminated(s.next.agent, s.obs.goal, &stored.info));
    }
    // The window is input, the goal only the last five values: a relabelled goal changes only those.
    let (mut a, mut b) = (vec![0.0; env.obs_dim()], vec![0.0; env.obs_dim()]);
    let t = &episode[1];
    env.encode(&t.obs, &mut a);
    env.encode(&t.obs.with_goal(Cell::new(0, 4)), &mut b);
    let n = env.obs_dim() - 5;
    assert_eq!(a[..n], b[..n]);
    assert_ne!(a[n..], b[n..]);
}

#[test]
fn astar_paths_are_as_short_as_breadth_first_search_on_the_reference_maps() {
    for name in ["paper-10x10", "paper-20x20", "paper-20x30"] {
        let env = GridEnv::new(Terrain::bundled(name).unwrap(), 0).unwrap();
        let task = env.task();
        for &goal in &task.goals {
            let path = astar_path(&task.terrain.grid, task.terrain.start, goal).unwrap();
            assert_eq!(path.len() as u32 - 1, task.shortest_path(goal).unwrap(), "{name}: goal {goal}");
            assert!(path.windows(2).all(|w| w[0].manhattan(w[1]) == 1), "unit moves");
        }
        let report = evaluate(&mut GridEnv::new(task.terrain.clone(), 0).unwrap(), &mut AStar::default(), None);
        let s = report.unwrap().stats;
        assert_eq!((s.success_rate, s.spl), (1.0, 1.0), "{name}: the oracle");
    }
}

/// A pocket open towards the start: the straight way north runs into it, its far wall in sight only
/// from inside.
const POCKET: &str = "\
...............
...............
...............
...............
...............
...............
...............
.....#####.....
.....#...#.....
.....#...#.....
.....#...#.....
.......S.......
";

#[test]
fn dstar_lite_backs_out_of_a_dead_end_it_sees_late_and_reaches_the_goal() {
    let sensing = SensingConfig { range: 1.0, ..SensingConfig::default() };
    let mut env = local_env(POCKET, sensing);
    let goal = Cell::new(7, 8);
    let shortest = env.task().shortest_path(goal).unwrap();
    let mut obs = env.reset(ResetOptions::goal(goal)).unwrap();
    let mut planner = DStarLite::default();
    planner.reset();
    let mut visited = vec![obs.agent];
    let outcome = loop {
        let s = env.step(planner.act(&env, &obs));
        obs = s.obs;
        visited.push(obs.agent);
        if let Some(o) = s.outcome() {
            break o;
        }
    };
    assert_eq!(outcome, marsnav::world::env::Outcome::Success, "path {visited:?}");
    assert!(visited.contains(&Cell::new(7, 3)), "it drove into the pocket first: {visited:?}");
    assert!(visited.len() as u32 - 1 > shortest, "and so took more than the {shortest} moves of A*");
    // A* knows the map and never enters.
    let mut astar = AStar::default();
    let report = evaluate(&mut local_env(POCKET, sensing), &mut astar, Some(&[goal])).unwrap();
    assert_eq!(report.episodes[0].steps, shortest);
}

fn quick_local(algo: Algo, episodes: u64) -> TrainConfig {
    let mut cfg = TrainConfig::defaults_for(ObsEncoding::Local);
    cfg.algo = algo;
    cfg.episodes = episodes;
    cfg.eval_every = 0;
    cfg.record.enabled = false;
    cfg.pool.fields = vec!["gen:gusev:10x10:0-49".into()];
    cfg.pool.episodes_per_field = 10;
    cfg
}

#[test]
fn a_local_policy_drives_fields_and_maps_it_never_saw_and_a_map_bound_one_refuses() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("local");
    let cfg = quick_local(Algo::GdhDqn, 1200);
    let terrain = marsnav::world::terrain::GenSpec::parse("gen:gusev:10x10:0").unwrap().unwrap();
    let terrain = terrain.terrain(&cfg.physics.raster).unwrap();
    let spec = RunSpec { terrain, config: cfg.resolve().unwrap(), out: out.clone() };
    usecase::train_to_dir(&spec, &mut Quiet, &AtomicBool::new(false)).unwrap();
    let raster = cfg.physics.raster;
    let held_out = usecase::field_set(&["gen:gusev:10x10:500-509".into()], &raster).unwrap().fields;
    let fields = FieldSetSpec { fields: held_out, ..FieldSetSpec::default() };
    let (summary, reports) = usecase::eval_fields(&Agent::Policy(out.clone()), &fields).unwrap();
    assert_eq!(summary.fields.len(), 10);
    assert_eq!(reports.iter().map(|r| r.episodes.len()).sum::<usize>(), summary.pooled.goals);
    assert!(summary.pooled.success_rate >= 0.9, "held-out 10×10 fields: {:?}", summary.pooled);
    // A 20×20 field: four times the cells, the same network.
    let larger = usecase::field_set(&["gen:gusev:20x20:900".into()], &raster).unwrap().fields;
    let spec = FieldSetSpec { fields: larger.clone(), goals: Some(100), seed: 3, ..FieldSetSpec::default() };
    let (big, _) = usecase::eval_fields(&Agent::Policy(out.clone()), &spec).unwrap();
    assert_eq!(big.pooled.goals, 100);
    eprintln!("held out 10×10 {:?}\nlarger 20×20 {:?}", summary.pooled, big.pooled);
    assert!(big.pooled.success_rate >= 0.75 && big.pooled.collision_rate <= 0.05, "a larger map: {:?}", big.pooled);
    // D* Lite over the same goals, the same seed: the same goal count; a one-hot policy refuses the map.
    let planner = Agent::Planner(Planner::DstarLite, SensingConfig::default());
    let (d, _) = usecase::eval_fields(&planner, &spec).unwrap();
    assert_eq!(d.pooled.goals, 100);
    let one_hot = dir.path().join("one-hot");
    let mut cfg = TrainConfig { algo: Algo::DqnHer, episodes: 20, eval_every: 0, ..TrainConfig::default() };
    cfg.record.enabled = false;
    let small = Terrain::bundled("paper-10x10").unwrap();
    usecase::train_to_dir(
        &RunSpec { terrain: small, config: cfg.resolve().unwrap(), out: one_hot.clone() },
        &mut Quiet,
        &AtomicBool::new(false),
    )
    .unwrap();
    let err =
        usecase::eval_fields(&Agent::Policy(one_hot), &FieldSetSpec { fields: larger, ..FieldSetSpec::default() })
            .unwrap_err()
            .to_string();
    assert!(err.contains("10×10"), "{err}");
}

#[test]
fn a_pool_of_several_presets_and_sizes_trains_one_local_policy_evaluated_on_each() {
    let dir = tempfile::tempdir().unwrap();
    let request = |obs, out: &str| usecase::TrainRequest {
        obs: Some(obs),
        algo: Some(Algo::GdhDqn),
        episodes: Some(500),
        terrain: vec!["gen:gusev:10x10:0-19".into(), "gen:jezero:14x12:0-19".into()],
        set: ["eval_every=0", "record.enabled=false", "pool.episodes_per_field=10", "pool.eval_fields=6"]
            .map(String::from)
            .to_vec(),
        out: Some(dir.path().join(out)),
        ..usecase::TrainRequest::default()
    };
    let spec = request(ObsEncoding::Local, "mixed").start(dir.path()).unwrap();
    let (summary, _) = usecase::train_to_dir(&spec, &mut Quiet, &AtomicBool::new(false)).unwrap();
    assert_eq!(summary.terrain, "gen:gusev:10x10:0-19 + gen:jezero:14x12:0-19");
    let set = summary.eval_set.clone().unwrap();
    assert_eq!((set.fields, set.specs().len()), (6, 2), "both specs evaluated: {set:?}");
    assert!(set.specs()[0].starts_with("gen:gusev:10x10:0-") && set.specs()[1].starts_with("gen:jezero:14x12:0-"));
    eprintln!("mixed pool: {:?}", summary.eval);
    assert!(summary.eval.success_rate >= 0.8, "a mixed pool learns: {:?}", summary.eval);
    // The policy's own set gives the summary's figures again.
    let (again, _) = usecase::eval_fields(&Agent::Policy(spec.out.clone()), &FieldSetSpec::default()).unwrap();
    assert_eq!(again.fields.len(), 6);
    assert_eq!(again.pooled.success_rate, summary.eval.success_rate);
    // A map-bound observation cannot span two sizes: one line says so and what to pass.
    let coords = request(ObsEncoding::Coords, "coords").spec(dir.path()).unwrap();
    let err = usecase::check_run(&coords).unwrap_err().to_string();
    assert!(err.contains("mixes sizes") && err.contains("--obs local") && !err.contains('\n'), "{err}");
}

#[test]
fn bad_perception_inputs_are_refused_with_their_reason() {
    let mut cfg = TrainConfig::default();
    for (set, says) in [("sensing.window=0", "sensing.window"), ("sensing.window=9", "between 1 and 7")] {
        let err = cfg.set(set).unwrap_err().to_string();
        assert!(err.contains(says), "{set}: {err}");
    }
    assert!(cfg.set("sensing.range=0.5").unwrap_err().to_string().contains("sensing.range"));
    let err = usecase::field_set(&[], &Default::default()).unwrap_err().to_string();
    assert!(err.contains("field set is empty"), "{err}");
    let err = usecase::field_set(&["gen:gusev:10x10:5-3".into()], &Default::default()).unwrap_err().to_string();
    assert!(err.contains("A ≤ B"), "{err}");
    let planner = Agent::Planner(Planner::Astar, SensingConfig::default());
    let fields = usecase::field_set(&["paper-10x10".into()], &Default::default()).unwrap().fields;
    let spec = FieldSetSpec { fields, goals: Some(0), ..FieldSetSpec::default() };
    assert!(usecase::eval_fields(&planner, &spec).unwrap_err().to_string().contains("--goals"));
    let err = "bfs".parse::<Planner>().unwrap_err().to_string();
    assert!(err.contains("astar, dstar-lite"), "{err}");
    // Coarse rings: at most three, and none with blocks larger than the map.
    let err = cfg.set("sensing.scales=4").unwrap_err().to_string();
    assert!(err.contains("sensing.scales must be between 0 and 3"), "{err}");
    let coarse = SensingConfig { scales: 3, ..SensingConfig::default() };
    let small = Terrain::bundled("paper-10x10").unwrap();
    let err = GridEnv::new(small, 0).unwrap().with_sensing(coarse).err().unwrap().to_string();
    assert!(
        err.contains("blocks of 27 cells, larger than the 10×10 map") && err.contains("sensing.scales = 2"),
        "{err}"
    );
    assert!(!err.contains('\n'), "one line: {err}");
}

/// The trace counts the rover's visits in the episode, and a reset clears it: the first observation
/// of an episode shows the start visited once and nothing else.
#[test]
fn the_trace_counts_visits_and_is_cleared_at_reset() {
    let sensing = SensingConfig { window: 3, scales: 1, trace: true, ..SensingConfig::default() };
    let mut env = local_env(".......\n.......\n.......\n.......\nS......\n", sensing);
    let goal = Cell::new(6, 4);
    let obs = env.reset(ResetOptions::goal(goal)).unwrap();
    assert_eq!(obs.view.visits(0, 0), 1, "the start, visited once");
    let mut obs = obs;
    for m in [Move::Right, Move::Left, Move::Right, Move::Left, Move::Right] {
        obs = env.step(m as usize).obs;
    }
    // At (1, 0): the start west of it visited three times, its own cell three.
    assert_eq!((obs.view.visits(-1, 0), obs.view.visits(0, 0), obs.view.visits(1, 0)), (3, 3, 0));
    let centre = obs.view.block(0, 12);
    assert_eq!(centre[2] as u32, 255 * 2 / 9, "the centre block: two of its nine cells visited");
    let mut x = vec![0.0; env.obs_dim()];
    env.encode(&obs, &mut x);
    assert_eq!(x.len(), sensing.layout().dim());
    let n = sensing.layout().cells();
    assert_eq!(x[2 * n + n / 2 - 1], 1.0, "the west neighbour's visits, 3 of 3");
    let obs = env.reset(ResetOptions::goal(goal)).unwrap();
    let seen: Vec<u8> =
        (-3..=3).flat_map(|dy| (-3..=3).map(move |dx| (dx, dy))).map(|(dx, dy)| obs.view.visits(dx, dy)).collect();
    assert_eq!(seen.iter().map(|&v| v as u32).sum::<u32>(), 1, "after a reset only the start: {seen:?}");
    assert_eq!(env.belief().unwrap().visits_at(1, 0), 0);
}

/// A flat policy that masks repeats leaves the moves it already took from a cell and never turns a
/// masked choice into a rock it sees: where a network that always prefers north, then south, drives
/// straight into the rock row, the masked policy keeps off it and out of a two-cell loop.
#[test]
fn a_flat_policy_that_masks_repeats_leaves_loops_without_driving_into_rocks() {
    use marsnav::agent::nn::Mlp;
    use marsnav::agent::{Acting, QPolicy};
    let field = "#########\n.........\nS........\n";
    let sensing = SensingConfig::default();
    let mut net = Mlp::new(&[local_dim(sensing.window), 8, 4], &mut rand_chacha::ChaCha8Rng::seed_from_u64(0));
    net.params_mut().fill(0.0);
    net.layer_mut(1).1.copy_from_slice(&[1.0, 0.9, 0.2, 0.1]); // up, down, left, right, whatever it sees
    let run = |acting: Acting| {
        let mut env = local_env(field, sensing);
        let mut policy = QPolicy::new(net.clone()).acting(acting);
        policy.reset();
        let mut obs = env.reset(ResetOptions::goal(Cell::new(8, 1))).unwrap();
        let (mut cells, mut taken) = (vec![obs.agent], std::collections::HashSet::new());
        loop {
            let a = policy.act(&env, &obs);
            let fresh = taken.insert((obs.agent, a));
            let s = env.step(a);
            if s.info.collision.is_some() || s.terminated || s.truncated {
                return (s.info.collision.is_some(), cells);
            }
            let open_untaken = Move::ALL.iter().enumerate().any(|(m, mv)| {
                let (dx, dy) = mv.delta();
                !taken.contains(&(obs.agent, m)) && obs.view.at(dx, dy) != Knowledge::Blocked
            });
            assert!(fresh || acting == Acting::PLAIN || !open_untaken, "a repeat while other moves were open");
            obs = s.obs;
            cells.push(obs.agent);
        }
    };
    let (collided, _) = run(Acting::PLAIN);
    assert!(collided, "the plain greedy policy drives north into the rocks");
    let (collided, cells) = run(Acting { symmetric: None, mask_repeats: true });
    assert!(!collided, "masking never picks a move into a rock it sees: {cells:?}");
    let distinct: std::collections::HashSet<_> = cells.iter().collect();
    assert!(distinct.len() >= 4, "it leaves the first two cells' loop: {cells:?}");
}

/// The belief planner's margin loss (`dqn.teacher`) is read in training and teaches the moves: with the
/// same seed and a small budget, a local DQN-HER taught by it drives held-out fields far better than one
/// without; both are saved and evaluated alike, as networks alone.
#[test]
fn the_belief_planner_teaches_the_moves_in_training_only() {
    let dir = tempfile::tempdir().unwrap();
    let raster = TrainConfig::default().physics.raster;
    let held_out = usecase::field_set(&["gen:gusev:10x10:500-519".into()], &raster).unwrap().fields;
    let fields = FieldSetSpec { fields: held_out, agreement: true, ..FieldSetSpec::default() };
    let (mut rates, mut agreements) = (Vec::new(), Vec::new());
    for teacher in [0.0, 1.0] {
        let mut cfg = quick_local(Algo::DqnHer, 100);
        cfg.dqn.teacher = teacher;
        let out = dir.path().join(format!("teacher-{teacher}"));
        let terrain = marsnav::world::terrain::GenSpec::parse("gen:gusev:10x10:0").unwrap().unwrap();
        let terrain = terrain.terrain(&cfg.physics.raster).unwrap();
        let spec = RunSpec { terrain, config: cfg.resolve().unwrap(), out: out.clone() };
        usecase::train_to_dir(&spec, &mut Quiet, &AtomicBool::new(false)).unwrap();
        let (summary, _) = usecase::eval_fields(&Agent::Policy(out), &fields).unwrap();
        let agreement = summary.agreement.expect("asked for");
        eprintln!("teacher {teacher}: {:?}, {agreement:?}", summary.pooled);
        let mut fields_summed = Agreement::default();
        summary.fields.iter().for_each(|f| fields_summed.add(&f.agreement.expect("every field's")));
        assert_eq!(fields_summed, agreement, "pooled over the fields");
        rates.push(summary.pooled.success_rate);
        agreements.push(agreement.all.share().expect("moves with a way"));
    }
    // 100 episodes: about half the held-out goals untaught, above nine in ten taught.
    assert!(rates[1] >= 0.85 && rates[1] >= rates[0] + 0.2, "taught {:.3} against {:.3} untaught", rates[1], rates[0]);
    // The taught moves keep to the belief's ways more often than the untaught.
    assert!(
        agreements[1] >= agreements[0] + 0.05,
        "agreement taught {:.3}, untaught {:.3}",
        agreements[1],
        agreements[0]
    );
    // D* Lite plans over the same belief: each of its moves starts a shortest way, so all agree.
    let planner = Agent::Planner(Planner::DstarLite, quick_local(Algo::DqnHer, 1).sensing);
    let (d, _) = usecase::eval_fields(&planner, &fields).unwrap();
    let all = d.agreement.expect("asked for").all;
    assert!(all.moves > 100 && all.agreed == all.moves, "D* Lite: {all:?}");
}

/// A policy whose networks read a crop of the belief through a convolutional encoder learns as the
/// taught window policy does, writes its encoder beside its layers, and loads with it.
#[test]
fn a_policy_reading_a_crop_through_an_encoder_learns_and_loads_with_it() {
    let dir = tempfile::tempdir().unwrap();
    let mut cfg = quick_local(Algo::DqnHer, 150);
    cfg.dqn.teacher = 1.0;
    // Learning from the 64th move: the untrained network's first choices drive into rock within a few
    // moves, so that 256 moves can take most of the episodes.
    cfg.dqn.learning_starts = 64;
    cfg.sensing.crop = 8;
    let out = dir.path().join("crop");
    let terrain = marsnav::world::terrain::GenSpec::parse("gen:gusev:10x10:0").unwrap().unwrap();
    let terrain = terrain.terrain(&cfg.physics.raster).unwrap();
    let spec = RunSpec { terrain, config: cfg.resolve().unwrap(), out: out.clone() };
    usecase::train_to_dir(&spec, &mut Quiet, &AtomicBool::new(false)).unwrap();
    let checkpoint = marsnav::agent::Checkpoint::load(&out).unwrap();
    let encoder = checkpoint.net.encoder().expect("the crop is read through an encoder");
    assert_eq!((encoder.spec().side, encoder.spec().channels), (17, 2));
    assert_eq!(checkpoint.net.n_inputs(), cfg.sensing.layout().dim());
    // Weights whose encoder reads another crop than policy.json's observation are refused.
    let copy = dir.path().join("other-crop");
    std::fs::create_dir_all(&copy).unwrap();
    for f in std::fs::read_dir(out.join("policy")).unwrap() {
        let f = f.unwrap().path();
        std::fs::copy(&f, copy.join(f.file_name().unwrap())).unwrap();
    }
    let meta = std::fs::read_to_string(copy.join("policy.json")).unwrap();
    assert!(meta.contains("\"crop\": 8"), "{meta}");
    std::fs::write(copy.join("policy.json"), meta.replace("\"crop\": 8", "\"crop\": 9")).unwrap();
    let err = marsnav::agent::Checkpoint::load(&copy).map(|_| ()).unwrap_err().to_string();
    assert!(err.contains("a 17 × 17 crop of 2 channels") && err.contains("a 19 × 19 crop"), "{err}");
    let raster = TrainConfig::default().physics.raster;
    let held_out = usecase::field_set(&["gen:gusev:10x10:500-519".into()], &raster).unwrap().fields;
    let fields = FieldSetSpec { fields: held_out, ..FieldSetSpec::default() };
    let (summary, _) = usecase::eval_fields(&Agent::Policy(out), &fields).unwrap();
    eprintln!("crop of radius 8: {:?}", summary.pooled);
    assert!(summary.pooled.success_rate >= 0.85, "held-out 10×10 fields: {:?}", summary.pooled);
    // A crop no wider than the window, or wider than the encoder takes, is refused in one line.
    for (set, says) in [("sensing.crop=4", "between 7 and 20"), ("sensing.crop=21", "between 7 and 20")] {
        let err = TrainConfig::default().set(set).unwrap_err().to_string();
        assert!(err.contains("sensing.crop must be 0 (none) or") && err.contains(says) && !err.contains('\n'), "{err}");
    }
}
