//! Recordings: the `.rrd` a run writes decodes in Rust with the documented entity paths, timelines and row
//! counts, and the matching viewer's own check accepts it.
#![cfg(feature = "rerun")]

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use marsnav::output::recording::{Layout, RecordSetup, RunRecorder, Viewer, open};
use marsnav::train::{Algo, RecordConfig, TrainConfig};
use marsnav::train::{Quiet, train};
use marsnav::usecase::{EvalSpec, RunSpec, train_to_dir};
use marsnav::usecase::{RecordSpec, record_policy};
use marsnav::world::env::GridEnv;
use marsnav::world::physics::PhysicsConfig;
use marsnav::world::terrain::Terrain;
use re_log_encoding::DecoderApp;
use re_sdk::StoreKind;
use re_sdk::log::{Chunk, LogMsg};

/// Rows per entity path and the timelines of the recording's data (the blueprint left out).
fn decode(path: &Path) -> (BTreeMap<String, usize>, BTreeSet<String>) {
    let reader = std::io::BufReader::new(std::fs::File::open(path).unwrap());
    let (mut rows, mut timelines) = (BTreeMap::new(), BTreeSet::new());
    for msg in DecoderApp::decode_eager(reader).expect("an rrd file") {
        if let LogMsg::ArrowMsg(store, arrow) = msg.expect("decodes") {
            if store.kind() != StoreKind::Recording {
                continue;
            }
            let chunk = Chunk::from_arrow_msg(&arrow).unwrap();
            *rows.entry(chunk.entity_path().to_string()).or_insert(0) += chunk.num_rows();
            timelines.extend(chunk.timelines().keys().map(|t| t.to_string()));
        }
    }
    (rows, timelines)
}

fn short_run() -> TrainConfig {
    TrainConfig {
        algo: Algo::GdhDqn,
        episodes: 300,
        eval_every: 100,
        seed: 2,
        record: RecordConfig { every: 50, ..RecordConfig::default() },
        ..TrainConfig::default()
    }
}

fn train_recorded(dir: &Path) -> PathBuf {
    let cfg = short_run();
    let terrain = Terrain::bundled("paper-10x10").unwrap();
    let file = dir.join("recording.rrd");
    let rec = open(&file, &Viewer::None, Layout::Training).unwrap();
    let setup = RecordSetup { hazard_height: 0.35, rover: Default::default(), encoding: cfg.obs };
    let mut recorder = RunRecorder::new(rec, &terrain, setup, cfg.record.clone(), Quiet).unwrap();
    let mut env = GridEnv::new(terrain, cfg.seed).unwrap();
    train(&mut env, &cfg, &mut recorder, &AtomicBool::new(false)).unwrap();
    drop(recorder); // the last handle writes the footer
    file
}

#[test]
fn a_training_recording_has_the_documented_entities_timelines_and_rows() {
    let d = tempfile::tempdir().unwrap();
    let file = train_recorded(d.path());
    let (rows, timelines) = decode(&file);
    // Every 50th of 300 training episodes; three evaluations (after 100, 200 and 300) of 75 goals each.
    let (train, evals) = (6, 3 * 75);
    assert_eq!(rows.get("/world/train/goal"), Some(&train), "{rows:#?}");
    assert_eq!(rows.get("/world/eval/goal"), Some(&evals));
    assert_eq!(rows.get("/log"), Some(&(train + evals)));
    // The series' static style, then one row per window of 100 and per evaluation.
    assert_eq!(rows.get("/metrics/train/success"), Some(&(1 + 3)), "one row per window of 100");
    assert_eq!(rows.get("/metrics/train/subgoal"), Some(&(1 + 3)), "the hierarchy's subgoal rate");
    assert_eq!(rows.get("/metrics/eval/success"), Some(&(1 + 3)));
    // A rover footprint at the start of each episode and after every move.
    assert!(rows["/world/train/rover"] > train && rows["/world/eval/rover"] > evals);
    // Recorded episodes 150, 200, 250 and 300 begin after the first evaluation's networks exist.
    assert_eq!(rows.get("/world/values"), Some(&4), "a value map per recorded episode once a network is evaluated");
    for path in [
        "/world",
        "/world/terrain/boundary",
        "/world/terrain/rocks/obstacle",
        "/world/terrain/blocked",
        "/world/terrain/start",
    ] {
        assert!(rows.contains_key(path), "{path} missing: {rows:#?}");
    }
    assert!(rows.contains_key("/world/eval/subgoals"), "GDH-DQN's subgoals are recorded");
    for t in ["episode", "eval_episode", "step"] {
        assert!(timelines.contains(t), "timeline {t} missing: {timelines:?}");
    }
}

#[test]
fn a_physics_recording_has_sim_time_and_recording_is_bounded() {
    let d = tempfile::tempdir().unwrap();
    let cfg = TrainConfig {
        episodes: 200,
        record: RecordConfig { enabled: false, ..RecordConfig::default() },
        ..short_run()
    };
    let spec = RunSpec {
        terrain: Terrain::bundled("paper-10x10").unwrap(),
        config: cfg.resolve().unwrap(),
        out: d.path().join("run"),
    };
    train_to_dir(&spec, &mut Quiet, &AtomicBool::new(false)).unwrap();
    let file = d.path().join("physics.rrd");
    let rec = open(&file, &Viewer::None, Layout::Training).unwrap();
    let spec = RecordSpec {
        eval: EvalSpec { terrain: None, env: marsnav::train::EnvKind::Physics, physics: PhysicsConfig::default() },
        episodes: Some(5),
        seed: 0,
        goals: Vec::new(),
    };
    let report = record_policy(&d.path().join("run"), &spec, &rec).unwrap();
    drop(rec);
    assert_eq!(report.stats.goals, 5);
    let (rows, timelines) = decode(&file);
    assert_eq!(rows.get("/world/physics/goal"), Some(&5));
    assert!(timelines.contains("sim_time"), "{timelines:?}");

    // A byte budget stops the episodes, not the metrics.
    let cfg = TrainConfig { record: RecordConfig { every: 1, max_mb: 0, ..RecordConfig::default() }, ..short_run() };
    let terrain = Terrain::bundled("paper-10x10").unwrap();
    let file = d.path().join("bounded.rrd");
    let setup = RecordSetup { hazard_height: 0.35, rover: Default::default(), encoding: cfg.obs };
    let mut recorder = RunRecorder::new(
        open(&file, &Viewer::None, Layout::Training).unwrap(),
        &terrain,
        setup,
        cfg.record.clone(),
        Quiet,
    )
    .unwrap();
    let mut env = GridEnv::new(terrain, cfg.seed).unwrap();
    train(&mut env, &cfg, &mut recorder, &AtomicBool::new(false)).unwrap();
    drop(recorder);
    let (rows, _) = decode(&file);
    assert!(rows.get("/world/train/goal").copied().unwrap_or(0) <= 1, "{rows:#?}");
    assert_eq!(rows.get("/metrics/train/success"), Some(&(1 + 3)));
}

/// The `rerun` command of the matching Python package: `MARSNAV_RERUN`, else the one in the virtual
/// environment `.ci/run` makes.
fn rerun_cli() -> Option<PathBuf> {
    let candidates = [
        std::env::var_os("MARSNAV_RERUN").map(PathBuf::from),
        std::env::var_os("MARSNAV_VENV").map(|v| PathBuf::from(v).join("bin/rerun")),
        std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cache/marsnav-venv/bin/rerun")),
    ];
    candidates.into_iter().flatten().find(|p| {
        std::process::Command::new(p)
            .arg("--version")
            .output()
            .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).contains("0.36.3"))
    })
}

#[test]
fn the_matching_viewer_verifies_the_file() {
    let Some(cli) = rerun_cli() else {
        // `.ci/run` sets MARSNAV_REQUIRE_ALL: there, a missing viewer is a failure, not a skip.
        assert!(
            std::env::var_os("MARSNAV_REQUIRE_ALL").is_none(),
            "MARSNAV_REQUIRE_ALL: the `rerun` command of rerun-sdk 0.36.3 is required (MARSNAV_RERUN)"
        );
        eprintln!("skipped: no `rerun` 0.36.3 command found (pip install rerun-sdk==0.36.3, or set MARSNAV_RERUN)");
        return;
    };
    let d = tempfile::tempdir().unwrap();
    let file = train_recorded(d.path());
    let o = std::process::Command::new(&cli).args(["rrd", "verify"]).arg(&file).output().unwrap();
    assert!(
        o.status.success(),
        "rerun rrd verify failed:\n{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn a_planner_recording_shows_what_was_sensed_and_the_plan() {
    let d = tempfile::tempdir().unwrap();
    let file = d.path().join("dstar.rrd");
    let rec = open(&file, &Viewer::None, Layout::Episodes).unwrap();
    let terrain = marsnav::world::terrain::GenSpec::parse("gen:gusev:20x20:7").unwrap().unwrap();
    let terrain = terrain.terrain(&Default::default()).unwrap();
    let spec = RecordSpec {
        eval: EvalSpec {
            terrain: Some(terrain),
            env: marsnav::train::EnvKind::Grid,
            physics: PhysicsConfig::default(),
        },
        episodes: Some(3),
        seed: 0,
        goals: Vec::new(),
    };
    let planner = marsnav::agent::planner::Planner::DstarLite;
    let report = marsnav::usecase::record_planner(planner, &Default::default(), &spec, &rec).unwrap();
    drop(rec);
    let (rows, _) = decode(&file);
    let moves = report.episodes.iter().map(|e| e.steps as usize).sum::<usize>();
    // The sensor's range and the window follow the rover at reset and after every move; the plan after
    // every move; the belief whenever it grew (at least once an episode).
    assert_eq!(rows.get("/world/grid/sensor"), Some(&(moves + 3)), "{rows:#?}");
    assert_eq!(rows.get("/world/grid/window"), Some(&(moves + 3)));
    assert!(rows["/world/grid/plan"] >= moves, "{rows:#?}");
    let belief = rows["/world/grid/belief/free"];
    assert!((3..=moves + 3).contains(&belief) && rows["/world/grid/belief/blocked"] == belief);
}

/// Goals named one by one are recorded in their order, each checked against the field's goal set
/// before anything is logged; naming goals and a number of episodes at once is refused.
#[test]
fn named_goals_are_recorded_in_their_order() {
    use marsnav::world::Cell;
    let d = tempfile::tempdir().unwrap();
    let rec = open(&d.path().join("goals.rrd"), &Viewer::None, Layout::Episodes).unwrap();
    let eval = EvalSpec {
        terrain: Some(Terrain::bundled("paper-10x10").unwrap()),
        env: marsnav::train::EnvKind::Grid,
        physics: PhysicsConfig::default(),
    };
    let goals = vec![Cell::new(9, 9), Cell::new(0, 5), Cell::new(9, 9)];
    let spec = RecordSpec { eval, episodes: None, seed: 0, goals: goals.clone() };
    let planner = marsnav::agent::planner::Planner::Astar;
    let report = marsnav::usecase::record_planner(planner, &Default::default(), &spec, &rec).unwrap();
    assert_eq!(report.episodes.iter().map(|e| e.goal).collect::<Vec<_>>(), goals);
    assert_eq!(report.stats.success_rate, 1.0, "A* on the true map reaches each");
    // (8, 0) is a rock on the bottom row, east of the start.
    let bad = RecordSpec { goals: vec![Cell::new(9, 9), Cell::new(8, 0)], ..spec.clone() };
    let e = marsnav::usecase::record_planner(planner, &Default::default(), &bad, &rec).unwrap_err().to_string();
    assert!(e.contains("goal (8, 0) is a blocked cell"), "{e}");
    let both = RecordSpec { episodes: Some(2), ..spec };
    let e = marsnav::usecase::record_planner(planner, &Default::default(), &both, &rec).unwrap_err().to_string();
    assert!(e.contains("not both"), "{e}");
}

/// A hierarchy with far subgoals, observing coarse rings and its trace: the recording shows the rings'
/// blocks and the trace after every sensing, and joins the rover to each far subgoal by a line.
#[test]
fn a_recording_shows_the_rings_the_trace_and_far_subgoals() {
    let d = tempfile::tempdir().unwrap();
    let mut cfg = TrainConfig::defaults_for(marsnav::world::env::ObsEncoding::Local);
    for s in ["sensing.scales=1", "sensing.trace=true", "hier.action_space=\"rings\"", "episodes=20", "eval_every=20"] {
        cfg.set(s).unwrap();
    }
    cfg.record = RecordConfig { every: 10, ..RecordConfig::default() };
    let terrain = marsnav::world::terrain::GenSpec::parse("gen:gusev:20x20:3").unwrap().unwrap();
    let terrain = terrain.terrain(&Default::default()).unwrap();
    let file = d.path().join("recording.rrd");
    let rec = open(&file, &Viewer::None, Layout::Training).unwrap();
    let setup = RecordSetup { hazard_height: 0.35, rover: Default::default(), encoding: cfg.obs };
    let mut recorder = RunRecorder::new(rec, &terrain, setup, cfg.record.clone(), Quiet).unwrap();
    let mut env = marsnav::usecase::grid_env(terrain, cfg.obs, &cfg.sensing, cfg.seed).unwrap();
    train(&mut env, &cfg, &mut recorder, &AtomicBool::new(false)).unwrap();
    drop(recorder);
    let (rows, _) = decode(&file);
    for world in ["train", "eval"] {
        let windows = rows[&format!("/world/{world}/window")];
        assert_eq!(rows.get(&format!("/world/{world}/rings")), Some(&windows), "{rows:#?}");
        assert_eq!(rows.get(&format!("/world/{world}/trace")), Some(&windows));
    }
    // A clear as each episode begins; more rows only when a far subgoal was drawn (exploring, in
    // training episodes 10 and 20).
    assert!(rows["/world/train/far_subgoal"] > rows["/world/train/goal"], "{rows:#?}");
}

#[test]
fn a_recording_cut_short_by_a_kill_reads_up_to_where_it_stops() {
    let d = tempfile::tempdir().unwrap();
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_marsnav"))
        .args(["train", "--episodes", "1000000", "--record-every", "5", "--out", "run", "--set", "eval_every=100"])
        .current_dir(d.path())
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let file = d.path().join("run/recording.rrd");
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(60);
    while std::fs::metadata(&file).map_or(0, |m| m.len()) < 200_000 && std::time::Instant::now() < deadline {
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    child.kill().unwrap(); // SIGKILL: no footer, no flush
    child.wait().unwrap();
    let reader = std::io::BufReader::new(std::fs::File::open(&file).unwrap());
    let (mut good, mut entities) = (0usize, BTreeSet::new());
    for msg in DecoderApp::decode_eager(reader).expect("an rrd file") {
        // Everything before the cut decodes; the cut itself may end the stream with an error.
        let Ok(msg) = msg else { break };
        if let LogMsg::ArrowMsg(store, arrow) = msg
            && store.kind() == StoreKind::Recording
        {
            good += 1;
            entities.insert(Chunk::from_arrow_msg(&arrow).unwrap().entity_path().to_string());
        }
    }
    assert!(good > 10, "only {good} messages before the cut");
    assert!(entities.iter().any(|e| e.starts_with("/world/terrain")), "{entities:?}");
    // Which of an episode's entities made it out before the kill depends on when the recording's batcher
    // last flushed each of them, so any of them will do.
    assert!(entities.iter().any(|e| e.starts_with("/world/train/")), "the recorded episodes: {entities:?}");
}
