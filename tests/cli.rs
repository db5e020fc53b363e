//! The command line: bad input gets a one-line error and a non-zero exit, results are files a script can
//! read, and Ctrl-C leaves a checkpoint and a summary.

use std::path::Path;
use std::process::{Command, Output, Stdio};

fn marsnav(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_marsnav")).args(args).current_dir(dir).output().expect("marsnav runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Fails with a single line on stderr containing every `needle`.
fn assert_one_line_error(o: &Output, needles: &[&str]) {
    assert!(!o.status.success(), "expected failure, stdout: {}", String::from_utf8_lossy(&o.stdout));
    let e = stderr(o);
    assert_eq!(e.trim_end().lines().count(), 1, "not one line: {e}");
    for n in needles {
        assert!(e.contains(n), "{n:?} not in {e}");
    }
    assert!(!e.contains("panicked"), "{e}");
}

#[test]
fn unknown_algorithm_lists_the_valid_ones() {
    let d = tempfile::tempdir().unwrap();
    let o = marsnav(&["train", "--algo", "ppo"], d.path());
    assert_one_line_error(&o, &["invalid value 'ppo' for '--algo <ALGO>'", "gdh-dqn, h-dqn, dqn-her, dqn, dqn-shape"]);
    // A near miss gets clap's suggestion.
    let o = marsnav(&["train", "--algo", "dqn-he"], d.path());
    assert_one_line_error(&o, &["a similar value exists: 'dqn-her'"]);
}

#[test]
fn bad_numbers_and_settings() {
    let d = tempfile::tempdir().unwrap();
    assert_one_line_error(&marsnav(&["train", "--episodes", "many"], d.path()), &["--episodes", "many"]);
    assert_one_line_error(&marsnav(&["train", "--episodes", "-3"], d.path()), &["-3"]);
    assert_one_line_error(&marsnav(&["train", "--episodes", "0"], d.path()), &["episodes must be at least 1"]);
    assert_one_line_error(&marsnav(&["train", "--set", "dqn.gama=0.9"], d.path()), &["unknown setting 'dqn.gama'"]);
    assert_one_line_error(&marsnav(&["train", "--set", "dqn.gamma=7"], d.path()), &["dqn.gamma"]);
    assert!(!d.path().join("runs").exists(), "a rejected command must not create a run folder");
}

#[test]
fn bad_hierarchies() {
    let d = tempfile::tempdir().unwrap();
    assert_one_line_error(
        &marsnav(&["train", "--algo", "gdh-dqn", "--levels", "0"], d.path()),
        &["hier.levels", "1 to 8"],
    );
    assert_one_line_error(&marsnav(&["train", "--levels", "some"], d.path()), &["levels must be \"auto\" or a number"]);
    let window = ["train", "--algo", "gdh-dqn", "--set", "hier.action_space=window", "--set", "hier.window_radius=15"];
    assert_one_line_error(&marsnav(&window, d.path()), &["window_radius 15 is larger than the 10×10 map"]);
    assert_one_line_error(
        &marsnav(&["reproduce", "--table", "4"], d.path()),
        &["invalid value '4' for '--table <TABLE>'", "[possible values: 2, 3]"],
    );
    assert!(!d.path().join("runs").exists(), "a rejected command must not create a run folder");
}

#[test]
fn reproduce_writes_both_tables_formats_and_the_plots() {
    let d = tempfile::tempdir().unwrap();
    let args =
        ["reproduce", "--table", "3", "--seeds", "2", "--episodes", "60", "--out", "rep", "--set", "eval_every=0"];
    let o = marsnav(&args, d.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let md = String::from_utf8_lossy(&o.stdout);
    for needle in ["| 20x30 | gdh-dqn |", "| 10x10 | h-dqn |", "| 20x20 | dqn-her |", "93.0 %", "69 / 50 / 28 %"] {
        assert!(md.contains(needle), "{needle:?} not in {md}");
    }
    let rep = d.path().join("rep");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(rep.join("table-3.json")).unwrap()).unwrap();
    let rows = json["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 9);
    assert_eq!(rows[0]["ours"]["per_seed"].as_array().unwrap().len(), 2);
    assert_eq!(std::fs::read_to_string(rep.join("table-3.md")).unwrap(), md.split("\nresults in").next().unwrap());
    for map in ["10x10", "20x20", "20x30"] {
        assert!(rep.join(format!("table-3-{map}.png")).exists());
    }
    assert!(rep.join("table-3/gdh-dqn-paper-20x30/seed-1/policy/level-1.safetensors").exists());
}

#[test]
fn reproduce_runs_the_rows_asked_for_and_tabulate_reads_them_back() {
    let d = tempfile::tempdir().unwrap();
    let args = [
        "reproduce",
        "--table",
        "3",
        "--maps",
        "paper-10x10",
        "--algos",
        "dqn-her,gdh-dqn",
        "--seeds",
        "2",
        "--episodes",
        "60",
        "--out",
        "rep",
        "--set",
        "eval_every=0",
        "--json",
    ];
    let o = marsnav(&args, d.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let table: marsnav::usecase::Reproduction = serde_json::from_slice(&o.stdout).unwrap();
    let rows: Vec<(&str, &str)> = table.rows.iter().map(|r| (r.map.as_str(), r.algo.name())).collect();
    assert_eq!(rows, [("paper-10x10", "gdh-dqn"), ("paper-10x10", "dqn-her")], "the table's order");
    assert!(!d.path().join("rep/table-3/h-dqn-paper-10x10").exists());
    assert!(d.path().join("rep/table-3-10x10.png").exists() && !d.path().join("rep/table-3-20x20.png").exists());
    // The same runs read back from their folders make the same rows, in the table's order whatever the
    // order asked for.
    let groups: Vec<marsnav::usecase::RowRuns> = ["dqn-her", "gdh-dqn"]
        .iter()
        .map(|a| marsnav::usecase::RowRuns {
            dir: d.path().join(format!("rep/table-3/{a}-paper-10x10")),
            settings: String::new(),
        })
        .collect();
    let again =
        marsnav::usecase::tabulate(marsnav::usecase::PaperTable::Three, &groups, &d.path().join("again"), table.wall_s)
            .unwrap();
    assert_eq!(again.rows, table.rows);
    assert_eq!(again.seeds, vec![0, 1]);
    let body = |p: &Path| {
        let text = std::fs::read_to_string(p).unwrap();
        text.lines().filter(|l| l.starts_with("| 10x10")).map(String::from).collect::<Vec<_>>()
    };
    assert_eq!(body(&d.path().join("again/table-3.md")), body(&d.path().join("rep/table-3.md")));
    let missing = marsnav::usecase::RowRuns { dir: d.path().join("nowhere"), settings: String::new() };
    assert!(
        marsnav::usecase::tabulate(marsnav::usecase::PaperTable::Three, &[missing], &d.path().join("x"), 0.0).is_err()
    );

    assert_one_line_error(
        &marsnav(&["reproduce", "--table", "2", "--maps", "paper-20x30"], d.path()),
        &["paper-20x30", "paper-10x10, paper-20x20"],
    );
    assert_one_line_error(&marsnav(&["reproduce", "--table", "2", "--algos", "gdh-dqn"], d.path()), &["gdh-dqn"]);
    assert_one_line_error(&marsnav(&["reproduce", "--table", "2", "--algos", "ppo"], d.path()), &["ppo"]);
}

#[test]
fn missing_and_malformed_files() {
    let d = tempfile::tempdir().unwrap();
    assert_one_line_error(&marsnav(&["train", "--terrain", "nowhere.txt"], d.path()), &["nowhere.txt", "no such file"]);
    std::fs::write(d.path().join("bad.txt"), "S..\n.#\n").unwrap();
    assert_one_line_error(&marsnav(&["train", "--terrain", "bad.txt"], d.path()), &["bad.txt:2:3:", "ragged row"]);
    assert_one_line_error(&marsnav(&["train", "--config", "none.toml"], d.path()), &["none.toml"]);
    std::fs::write(d.path().join("c.toml"), "[dqn]\ngamma = \"high\"\n").unwrap();
    assert_one_line_error(&marsnav(&["train", "--config", "c.toml"], d.path()), &["c.toml:2:9:", "expected f32"]);
    assert_one_line_error(&marsnav(&["eval", "--policy", "no-such-run"], d.path()), &["no-such-run"]);
}

#[test]
fn train_writes_the_run_folder_and_eval_reads_it() {
    let d = tempfile::tempdir().unwrap();
    let o = marsnav(&["train", "--episodes", "300", "--seed", "3", "--out", "run", "--json"], d.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let s: serde_json::Value = serde_json::from_slice(&o.stdout).expect("--json prints the summary alone");
    for key in ["algo", "terrain", "env", "seed", "episodes", "env_steps", "wall_s"] {
        assert!(s.get(key).is_some(), "summary lacks {key}");
    }
    for key in ["highest_success_rate", "average_success_rate", "collision_rate_at_best", "timeout_rate_at_best"] {
        let v = s["train"][key].as_f64().unwrap_or_else(|| panic!("train.{key}"));
        assert!((0.0..=1.0).contains(&v), "train.{key} = {v}");
    }
    for key in ["success_rate", "collision_rate", "timeout_rate", "mean_steps", "spl", "goals"] {
        assert!(s["eval"][key].is_number(), "eval.{key}");
    }
    assert_eq!(
        (s["algo"].as_str(), s["terrain"].as_str(), s["env"].as_str()),
        (Some("gdh-dqn"), Some("paper-10x10"), Some("grid"))
    );
    assert_eq!(s["eval"]["goals"], 75);
    let run = d.path().join("run");
    for f in [
        "summary.json",
        "curve.csv",
        "eval.csv",
        "curve.png",
        "config.toml",
        "policy/model.safetensors",
        "policy/level-1.safetensors",
        "policy/policy.json",
        "policy/terrain.txt",
        "policy-best/model.safetensors",
        "policy-best/policy.json",
    ] {
        assert!(run.join(f).is_file(), "{f} missing");
    }
    assert_eq!(std::fs::read_to_string(run.join("curve.csv")).unwrap().lines().count(), 1 + 3);
    let png = std::fs::read(run.join("curve.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");

    let o = marsnav(&["eval", "--policy", "run", "--json"], d.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let e: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(e["pooled"], s["eval"], "eval of the saved policy reproduces the run's final evaluation");
    assert_eq!(e["fields"].as_array().unwrap().len(), 1);
    assert_eq!(e["fields"][0]["success_rate"], s["eval"]["success_rate"]);
    assert!(e["fields"][0]["terrain"].is_string());
    // Its own field is one it trained on, and the report says so, in JSON and in text.
    assert_eq!(e["trained_on"], serde_json::json!(["paper-10x10"]), "{e}");
    let o = marsnav(&["eval", "--policy", "run", "--terrain", "paper-10x10"], d.path());
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("not held out: the field is one the policy trained on (paper-10x10)"), "{text}");
    let o = marsnav(&["eval", "--policy", "run/policy-best", "--json"], d.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let e: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(e["pooled"], s["best_eval"]["stats"], "and of the best policy, the best evaluation");
    assert!(s["best_eval"]["stats"]["success_rate"].as_f64() >= s["eval"]["success_rate"].as_f64());

    let o = marsnav(&["eval", "--policy", "run", "--terrain", "paper-20x20"], d.path());
    assert_one_line_error(&o, &["10×10", "20×20"]);

    // Over a field set, per field and pooled; bad perception inputs are one-line errors.
    let o = marsnav(
        &["eval", "--planner", "dstar-lite", "--terrain", "gen:gusev:12x12:3-5", "--goals", "7", "--json"],
        d.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let e: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!((e["fields"].as_array().unwrap().len(), e["pooled"]["goals"].as_u64()), (3, Some(21)));
    assert_eq!(e["fields"][1]["terrain"], "gusev-12x12-s4");
    assert!(e["fields"][0].get("episodes").is_none(), "episodes only when asked for");
    assert!(e.get("agreement").is_none(), "agreement only when asked for");
    assert!(e.get("trained_on").is_none(), "a planner trained on nothing");
    // --agreement: every move of D* Lite starts a shortest way over its belief; the text says so.
    let o = marsnav(
        &["eval", "--planner", "dstar-lite", "--terrain", "gen:gusev:12x12:3-5", "--goals", "7", "--agreement"],
        d.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("moves on the belief's way: 100.0 % of "), "{text}");
    // The policy of this run is one-hot and reads no belief, but the rover still senses as it drives:
    // its moves are held against the ways the belief shows.
    let o = marsnav(&["eval", "--policy", "run", "--agreement", "--json"], d.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let e: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let all = &e["agreement"]["all"];
    assert!(all["moves"].as_u64().unwrap() > 0 && all["agreed"].as_u64() <= all["moves"].as_u64(), "{e}");
    assert_eq!(e["fields"][0]["agreement"], e["agreement"], "one field: its agreement is the pooled");
    // Judged by a window past the field's edge, every move is settled; without --agreement the radius
    // is refused.
    let o = marsnav(&["eval", "--policy", "run", "--agreement", "--settled-within", "12", "--json"], d.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let wide: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(e["agreement"]["unsettled"]["moves"].as_u64().unwrap() > 0, "the 9 × 9 window leaves some unsettled: {e}");
    assert_eq!(wide["agreement"]["unsettled"]["moves"], 0, "{wide}");
    assert_eq!(wide["agreement"]["all"], e["agreement"]["all"], "the radius changes no other count");
    assert_one_line_error(&marsnav(&["eval", "--policy", "run", "--settled-within", "3"], d.path()), &["--agreement"]);
    // --per-episode lists each field's episodes in the order of the goal draw.
    let o = marsnav(&["eval", "--policy", "run", "--goals", "5", "--seed", "2", "--json", "--per-episode"], d.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let e: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let episodes = e["fields"][0]["episodes"].as_array().unwrap();
    assert_eq!(episodes.len(), 5);
    let task =
        marsnav::world::env::Task::new(marsnav::world::terrain::Terrain::bundled("paper-10x10").unwrap()).unwrap();
    let drawn = marsnav::usecase::draw_goals(&task.goals, Some(5), 2).unwrap();
    for (ep, goal) in episodes.iter().zip(&drawn) {
        assert_eq!(ep["goal"], serde_json::to_value(goal).unwrap());
        assert!(["success", "collision", "timeout"].contains(&ep["outcome"].as_str().unwrap()), "{ep}");
        assert!(ep["steps"].as_u64().unwrap() >= 1 && ep["shortest"].as_u64().unwrap() >= 1);
        assert_eq!(ep["straight"].as_u64().unwrap(), task.terrain.start.manhattan(*goal) as u64, "{ep}");
    }
    // The pooled figures per band of the way round hold every episode once.
    let bands = e["by_detour"].as_array().unwrap();
    assert_eq!(bands.iter().map(|b| b["goals"].as_u64().unwrap()).sum::<u64>(), 5);
    let succeeded = episodes.iter().filter(|ep| ep["outcome"] == "success").count() as f64;
    assert_eq!(succeeded / 5.0, e["pooled"]["success_rate"].as_f64().unwrap());
    assert_one_line_error(&marsnav(&["eval", "--policy", "run", "--per-episode"], d.path()), &["required"]);
    assert_one_line_error(
        &marsnav(&["eval", "--planner", "bfs", "--terrain", "paper-10x10"], d.path()),
        &["bfs", "astar, dstar-lite"],
    );
    assert_one_line_error(
        &marsnav(&["eval", "--planner", "astar", "--terrain", "paper-10x10", "--goals", "0"], d.path()),
        &["--goals"],
    );
    assert_one_line_error(
        &marsnav(&["eval", "--planner", "astar", "--terrain", "gen:gusev:10x10:9-2"], d.path()),
        &["9-2"],
    );
    let o = marsnav(&["eval", "--planner", "astar", "--terrain", "paper-10x10", "--set", "sensing.window=0"], d.path());
    assert_one_line_error(&o, &["sensing.window"]);
    // Goals named one by one run in order on one field; a rock, a set of fields and a draw beside them
    // are refused in one line.
    let o =
        marsnav(&["eval", "--policy", "run", "--goal", "9,9", "--goal", "0,5", "--json", "--per-episode"], d.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let e: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let goals: Vec<_> = e["fields"][0]["episodes"].as_array().unwrap().iter().map(|ep| ep["goal"].clone()).collect();
    assert_eq!(goals, [serde_json::json!({"x": 9, "y": 9}), serde_json::json!({"x": 0, "y": 5})]);
    assert_one_line_error(
        &marsnav(&["eval", "--policy", "run", "--goal", "8,0"], d.path()),
        &["(8, 0) is a blocked cell"],
    );
    let o = marsnav(&["eval", "--planner", "astar", "--terrain", "gen:gusev:12x12:3-5", "--goal", "1,1"], d.path());
    assert_one_line_error(&o, &["one field", "has 3"]);
    assert_one_line_error(
        &marsnav(&["eval", "--policy", "run", "--goal", "9,9", "--goals", "2"], d.path()),
        &["--goal"],
    );
}

#[test]
fn the_belief_planners_moves_in_place_of_a_policys() {
    let d = tempfile::tempdir().unwrap();
    // A flat DQN barely trained: with every move that leaves the belief's way replaced, it drives as
    // D* Lite does and reaches every goal D* Lite reaches.
    let o = marsnav(&["train", "--algo", "dqn", "--episodes", "50", "--seed", "3", "--out", "flat"], d.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let json = |args: &[&str]| -> serde_json::Value {
        let o = marsnav(args, d.path());
        assert!(o.status.success(), "{}", stderr(&o));
        serde_json::from_slice(&o.stdout).unwrap()
    };
    let alone = json(&["eval", "--policy", "flat", "--json"]);
    let kept = json(&["eval", "--policy", "flat", "--teacher-moves", "--json"]);
    let dstar = json(&["eval", "--planner", "dstar-lite", "--terrain", "paper-10x10", "--json"]);
    assert_eq!(dstar["pooled"]["success_rate"], 1.0);
    assert_eq!(kept["pooled"]["success_rate"], dstar["pooled"]["success_rate"], "{kept}");
    assert!(alone["pooled"]["success_rate"].as_f64().unwrap() < 1.0, "{alone}");
    assert!(alone.get("teacher_moves").is_none());
    let m = &kept["teacher_moves"];
    let (moves, replaced) = (m["moves"].as_u64().unwrap(), m["replaced"].as_u64().unwrap());
    assert!(replaced > 0 && replaced <= moves, "{kept}");
    assert_eq!(kept["fields"][0]["teacher_moves"], *m, "one field: its count is the pooled");
    let o = marsnav(&["eval", "--policy", "flat", "--teacher-moves"], d.path());
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("the belief planner's moves in place of ") && text.contains("not the policy's"), "{text}");
    // A planner has no moves to replace: refused by the command line and by the library.
    assert_one_line_error(
        &marsnav(&["eval", "--planner", "dstar-lite", "--terrain", "paper-10x10", "--teacher-moves"], d.path()),
        &["--teacher-moves"],
    );
    let planner = marsnav::usecase::Agent::Planner(
        marsnav::agent::planner::Planner::DstarLite,
        marsnav::world::sensing::SensingConfig::default(),
    );
    let fields = vec![marsnav::world::terrain::Terrain::bundled("paper-10x10").unwrap()];
    let spec = marsnav::usecase::FieldSetSpec { fields, teacher_moves: true, ..Default::default() };
    let e = marsnav::usecase::eval_fields(&planner, &spec).unwrap_err().to_string();
    assert!(e.contains("name a policy, not a planner"), "{e}");
}

#[test]
fn human_output_is_a_table() {
    let d = tempfile::tempdir().unwrap();
    let o = marsnav(&["train", "--episodes", "100", "--algo", "dqn", "--out", "r"], d.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    let head = "dqn, one-hot observation, on paper-10x10 in the grid world, seed 0";
    assert!(out.starts_with(head) && out.contains("highest success") && out.contains("SPL"), "{out}");
}

#[test]
fn ctrl_c_leaves_a_checkpoint_and_a_summary() {
    let d = tempfile::tempdir().unwrap();
    let child = Command::new(env!("CARGO_BIN_EXE_marsnav"))
        .args(["train", "--episodes", "1000000", "--out", "run", "--set", "eval_every=200"])
        .current_dir(d.path())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Wait until training runs (the first periodic checkpoint is written), then interrupt.
    let policy = d.path().join("run/policy/policy.json");
    for _ in 0..600 {
        if policy.exists() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    assert!(policy.exists(), "no checkpoint within 30 s");
    // SAFETY: sends SIGINT (what Ctrl-C sends) to the child we spawned, which is still running.
    let sent = unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGINT) };
    assert_eq!(sent, 0, "SIGINT not delivered");
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(130), "128 + SIGINT; stderr: {}", String::from_utf8_lossy(&out.stderr));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.path().join("run/summary.json")).unwrap()).unwrap();
    assert_eq!(s["interrupted"], true);
    let episodes = s["episodes"].as_u64().unwrap();
    assert!((200..1_000_000).contains(&episodes), "{episodes}");
    assert!(String::from_utf8_lossy(&out.stderr).contains("interrupted"));
    let o = marsnav(&["eval", "--policy", "run"], d.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let target = (episodes + 100).to_string();
    let o = marsnav(&["train", "--resume", "run", "--episodes", &target, "--json"], d.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!((r["episodes"].as_u64(), r["interrupted"].as_bool()), (Some(episodes + 100), Some(false)));
    assert_one_line_error(&marsnav(&["train", "--resume", "run", "--algo", "dqn"], d.path()), &["--algo"]);
}

#[test]
fn several_seeds_aggregate_into_one_summary() {
    let d = tempfile::tempdir().unwrap();
    let o =
        marsnav(&["train", "--episodes", "200", "--seeds", "2", "--seed", "4", "--out", "multi", "--json"], d.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let s: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(s["seeds"], serde_json::json!([4, 5]));
    let per_seed = s["per_seed"].as_array().unwrap();
    assert_eq!(per_seed.len(), 2);
    let mean = (per_seed[0]["eval"]["success_rate"].as_f64().unwrap()
        + per_seed[1]["eval"]["success_rate"].as_f64().unwrap())
        / 2.0;
    assert!((s["eval"]["success_rate"].as_f64().unwrap() - mean).abs() < 1e-12);
    let best = |p: &serde_json::Value| p["best_eval"]["stats"]["success_rate"].as_f64().unwrap();
    let mean_best = (best(&per_seed[0]) + best(&per_seed[1])) / 2.0;
    assert!((s["best_eval"]["success_rate"].as_f64().unwrap() - mean_best).abs() < 1e-12);
    let env_steps: u64 = per_seed.iter().map(|p| p["env_steps"].as_u64().unwrap()).sum();
    assert_eq!(s["env_steps"].as_u64(), Some(env_steps));
    let multi = d.path().join("multi");
    for f in
        ["summary.json", "curve.csv", "curve.png", "config.toml", "seed-4/summary.json", "seed-5/policy/policy.json"]
    {
        assert!(multi.join(f).is_file(), "{f} missing");
    }
    let csv = std::fs::read_to_string(multi.join("curve.csv")).unwrap();
    assert!(csv.starts_with("episode,success_rate_mean,success_rate_min,success_rate_max,"));
    assert_eq!(csv.lines().count(), 1 + 2);
    // Each seed's folder holds exactly what a single run with that seed writes.
    let single = marsnav(&["train", "--episodes", "200", "--seed", "5", "--out", "single", "--json"], d.path());
    let single: serde_json::Value = serde_json::from_slice(&single.stdout).unwrap();
    assert_eq!(single["eval"], per_seed[1]["eval"]);
    assert_one_line_error(&marsnav(&["train", "--seeds", "0"], d.path()), &["--seeds"]);

    // `report` tabulates both folders from their summaries: the multi-seed one as its means.
    let o = marsnav(&["report", "multi", "single", "--json"], d.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let rows: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(rows[0]["seeds"], serde_json::json!([4, 5]));
    assert_eq!(rows[0]["eval"], s["eval"]);
    assert_eq!(rows[0]["train"], s["train"]);
    assert_eq!(rows[1]["eval"], single["eval"]);
    let machine = single["machine"].as_str().expect("a summary names its machine");
    assert_eq!(rows[1]["machine"].as_str(), Some(machine));
    let o = marsnav(&["report", "multi", "single", "--markdown"], d.path());
    let md = String::from_utf8(o.stdout).unwrap();
    assert!(md.starts_with("| run | algorithm |"), "{md}");
    assert_eq!(md.lines().filter(|l| l.starts_with("| multi ") || l.starts_with("| single ")).count(), 2, "{md}");
    let pct = |v: &serde_json::Value| format!("{:.1} %", 100.0 * v.as_f64().unwrap());
    assert!(md.contains(&pct(&single["eval"]["success_rate"])), "{md}");
    assert!(md.contains(machine) && md.contains("made by `marsnav report multi single --markdown`"), "{md}");
    let table = String::from_utf8(marsnav(&["report", "single"], d.path()).stdout).unwrap();
    assert!(table.lines().next().unwrap().starts_with("run ") && table.contains("gdh-dqn"), "{table}");
    assert_one_line_error(&marsnav(&["report", "nowhere"], d.path()), &["nowhere/summary.json"]);
    std::fs::write(d.path().join("single/summary.json"), "{\"algo\": 3}").unwrap();
    assert_one_line_error(&marsnav(&["report", "single"], d.path()), &["single/summary.json", "not a run summary"]);
    assert_one_line_error(&marsnav(&["report"], d.path()), &["required arguments"]);
}

/// A small continuous field: 5×5 cells with two rocks and a sand patch.
fn field_json(dir: &Path, name: &str, start: [f32; 2]) -> std::path::PathBuf {
    let text = format!(
        r#"{{
  "format": "marsnav-field", "version": 1,
  "size": [15.0, 15.0], "cell_size": 3.0,
  "start": {{ "position": [{}, {}], "heading": 0.0 }},
  "rocks": [
    {{ "vertices": [[7.0, 7.0], [8.2, 6.8], [8.0, 8.1], [7.1, 8.3]], "height": 0.9 }},
    {{ "vertices": [[10.0, 1.0], [11.0, 1.2], [10.5, 2.0]], "height": 0.2 }}
  ],
  "sand": [ {{ "vertices": [[0.0, 9.0], [15.0, 9.0], [15.0, 12.0], [0.0, 12.0]], "slip": 0.3 }} ]
}}
"#,
        start[0], start[1]
    );
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn physics_training_eval_and_transfer_on_a_field_file() {
    let d = tempfile::tempdir().unwrap();
    field_json(d.path(), "field.json", [1.5, 1.5]);
    let o = marsnav(
        &[
            "train",
            "--terrain",
            "field.json",
            "--env",
            "physics",
            "--algo",
            "dqn-her",
            "--episodes",
            "200",
            "--out",
            "run",
            "--json",
        ],
        d.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let s: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!((s["env"].as_str(), s["terrain"].as_str()), (Some("physics"), Some("field")));
    assert_eq!(s["eval"]["goals"], 23, "25 cells less the start and the tall rock's cell");
    for f in ["terrain.json", "policy/terrain.json", "policy/terrain.txt"] {
        assert!(d.path().join("run").join(f).is_file(), "{f} missing");
    }
    let o = marsnav(&["eval", "--policy", "run", "--env", "physics", "--json"], d.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let e: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(e["env"], "physics");
    assert_eq!(e["pooled"], s["eval"], "the saved policy evaluates as the run's final evaluation did");

    let o = marsnav(&["transfer", "--policy", "run", "--out", "t", "--json"], d.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let t: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for key in ["success_rate", "collision_rate", "timeout_rate", "mean_steps", "spl", "goals"] {
        assert!(t["grid"][key].is_number() && t["physics"][key].is_number(), "{key}");
    }
    let agreement = t["agreement"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&agreement));
    assert_eq!(t["physics"], s["eval"], "physics side = the physics run's own evaluation");
    let png = std::fs::read(d.path().join("t/transfer.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let written: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.path().join("t/transfer.json")).unwrap()).unwrap();
    assert_eq!(written, t);
    let o = marsnav(&["transfer", "--policy", "run", "--episodes", "7", "--out", "t7", "--json"], d.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let t7: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(t7["grid"]["goals"], 7);
    // The policy's own field, trained on from a file: every report says so.
    assert_eq!((&t["trained_on"], &e["trained_on"]), (&serde_json::json!(true), &serde_json::json!(["field"])));
    let o = marsnav(&["transfer", "--policy", "run", "--episodes", "3", "--out", "t3"], d.path());
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("not held out: the field is one the policy trained on (field)"), "{text}");
}

#[test]
fn bad_physics_input() {
    let d = tempfile::tempdir().unwrap();
    field_json(d.path(), "in-rock.json", [7.5, 7.5]);
    let o = marsnav(&["train", "--terrain", "in-rock.json", "--episodes", "10"], d.path());
    assert_one_line_error(&o, &["in-rock.json", "start.position", "inside rocks[0]"]);
    std::fs::write(
        d.path().join("broken.json"),
        "{\n  \"format\": \"marsnav-field\",\n  \"version\": 1,\n  \"size\": [15.0]\n}\n",
    )
    .unwrap();
    let o = marsnav(&["eval", "--policy", "x", "--terrain", "broken.json"], d.path());
    assert_one_line_error(&o, &["broken.json:4:"]);
    let o = marsnav(
        &["train", "--env", "physics", "--episodes", "10", "--set", "physics.rover.width=3.2", "--out", "r"],
        d.path(),
    );
    assert_one_line_error(&o, &["larger than a cell"]);
    assert!(!d.path().join("r").exists(), "nothing written for a refused run");
    let o = marsnav(&["train", "--env", "water", "--episodes", "10"], d.path());
    assert_one_line_error(&o, &["invalid value 'water' for '--env <ENV>'", "grid, physics"]);
    let o = marsnav(&["train", "--algo", "dqn", "--episodes", "50", "--out", "small"], d.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let o = marsnav(&["transfer", "--policy", "small", "--terrain", "paper-20x20"], d.path());
    assert_one_line_error(&o, &["10×10", "20×20"]);
}

#[test]
fn a_closed_stdout_pipe_is_no_panic() {
    let d = tempfile::tempdir().unwrap();
    let bin = env!("CARGO_BIN_EXE_marsnav");
    let o = Command::new("sh")
        .arg("-c")
        .arg(format!("'{bin}' train --algo dqn --episodes 30 --out r | true"))
        .current_dir(d.path())
        .output()
        .unwrap();
    assert!(!String::from_utf8_lossy(&o.stderr).contains("panicked"), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(d.path().join("r/summary.json").is_file(), "the run itself completed");
}

#[test]
fn terrain_generate_and_show() {
    let d = tempfile::tempdir().unwrap();
    let generate = |extra: &[&str]| {
        let mut args = vec!["terrain", "generate", "--preset", "gusev", "--cells", "20x15", "--seed", "4"];
        args.extend_from_slice(extra);
        marsnav(&args, d.path())
    };
    assert!(generate(&["--out", "a.json"]).status.success());
    let a = std::fs::read(d.path().join("a.json")).unwrap();
    assert!(generate(&["--out", "a.json", "--force"]).status.success());
    assert!(a == std::fs::read(d.path().join("a.json")).unwrap(), "same seed, same bytes");
    let f: serde_json::Value = serde_json::from_slice(&a).unwrap();
    assert_eq!(
        (f["format"].as_str(), f["size"][0].as_f64(), f["size"][1].as_f64()),
        (Some("marsnav-field"), Some(60.0), Some(45.0))
    );
    let o = marsnav(&["terrain", "show", "a.json", "--png", "a.png", "--json"], d.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let s: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(s["cells"], serde_json::json!([20, 15]));
    for key in ["obstacle_fraction", "reachable_cells", "rock_area_fraction", "estimated_abundance", "rocks", "craters"]
    {
        assert!(s[key].is_number(), "{key}");
    }
    assert_eq!(&std::fs::read(d.path().join("a.png")).unwrap()[1..4], b"PNG");
    let o = marsnav(&["terrain", "show", "gen:gusev:20x15:4"], d.path());
    assert!(o.status.success() && String::from_utf8_lossy(&o.stdout).contains("rock abundance k ≈"));
    // A generator spec trains directly, and a pool of seeds draws a field per batch of episodes.
    let o = marsnav(
        &["train", "--algo", "dqn", "--terrain", "gen:phoenix:10x10:1", "--episodes", "50", "--out", "g", "--json"],
        d.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let s: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(s["terrain"], "phoenix-10x10-s1");
    assert!(d.path().join("g/policy/terrain.json").is_file());
    let o = marsnav(
        &["train", "--algo", "dqn", "--terrain", "gen:phoenix:10x10:1-3", "--episodes", "50", "--out", "p"],
        d.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let cfg = std::fs::read_to_string(d.path().join("p/config.toml")).unwrap();
    assert!(cfg.contains("fields = [\"gen:phoenix:10x10:1-3\"]"), "{cfg}");
    // --terrain repeats: every field named joins one pool, and the run says so.
    let o = marsnav(
        &["train", "--algo", "dqn", "--terrain", "paper-10x10", "--terrain", "gen:phoenix:10x10:1-2"]
            .into_iter()
            .chain(["--episodes", "20", "--out", "m", "--json"])
            .collect::<Vec<_>>(),
        d.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let s: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(
        (&s["terrain"], &s["fields"]),
        (&serde_json::json!("paper-10x10 + gen:phoenix:10x10:1-2"), &serde_json::json!(3))
    );
}

#[test]
fn bad_generator_input() {
    let d = tempfile::tempdir().unwrap();
    let generate = |extra: &[&str]| {
        let mut args = vec!["terrain", "generate", "--out", "x.json"];
        args.extend_from_slice(extra);
        marsnav(&args, d.path())
    };
    assert_one_line_error(
        &generate(&["--preset", "gusev", "--rock-abundance", "1.5"]),
        &["rock abundance k", "(0, 1)"],
    );
    assert_one_line_error(&generate(&["--preset", "gusev", "--rock-abundance", "0"]), &["(0, 1)"]);
    assert_one_line_error(&generate(&["--preset", "gusev", "--cells", "0x10"]), &["--cells", "from 1 to"]);
    assert_one_line_error(
        &generate(&["--preset", "gusev", "--set", "rocks.d_min=5"]),
        &["rocks.d_min (5 m) must be below rocks.d_max"],
    );
    assert_one_line_error(&generate(&["--preset", "olympus"]), &["unknown terrain preset 'olympus'", "jezero"]);
    assert_one_line_error(
        &generate(&["--preset", "gusev", "--set", "rocks.size=1"]),
        &["unknown setting 'rocks.size'"],
    );
    assert!(!d.path().join("x.json").exists(), "nothing written");
    let o = marsnav(&["terrain", "show", "gen:gusev:30x30:2-1"], d.path());
    assert_one_line_error(&o, &["seed range 2-1"]);
    // A seed range is a pool for training and a field set for eval and transfer; elsewhere it is refused.
    let o = marsnav(&["terrain", "show", "gen:gusev:30x30:0-4"], d.path());
    assert_one_line_error(&o, &["make a pool", "name one seed"]);
}

#[cfg(feature = "rerun")]
#[test]
fn recordings_and_their_bad_input() {
    let d = tempfile::tempdir().unwrap();
    // A run writes its recording by default; a viewer that is not there is a note, never a hang.
    let o = marsnav(
        &["train", "--algo", "dqn", "--episodes", "60", "--out", "r", "--connect", "rerun+http://127.0.0.1:9/proxy"],
        d.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("no viewer answers at rerun+http://127.0.0.1:9/proxy"), "{}", stderr(&o));
    assert!(d.path().join("r/recording.rrd").metadata().unwrap().len() > 1_000);
    let o = marsnav(&["train", "--algo", "dqn", "--episodes", "20", "--out", "q", "--no-record"], d.path());
    assert!(o.status.success() && !d.path().join("q/recording.rrd").exists());
    let o = marsnav(&["record", "--policy", "r", "--env", "physics", "--episodes", "3"], d.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(d.path().join("r/record-physics.rrd").is_file());
    let o = marsnav(&["record", "--policy", "r/policy-best", "--episodes", "1"], d.path());
    assert!(o.status.success() && d.path().join("r/record-grid-policy-best.rrd").is_file(), "{}", stderr(&o));
    let o = marsnav(&["record", "--policy", "r", "--out", "nowhere/x.rrd"], d.path());
    assert_one_line_error(&o, &["nowhere", "does not exist"]);
    let o = marsnav(&["train", "--episodes", "10", "--out", "r/recording.rrd/inside"], d.path());
    assert!(!o.status.success(), "an output folder that cannot be made is refused");
    let o = marsnav(&["transfer", "--policy", "r", "--out", "t"], d.path());
    assert!(o.status.success() && d.path().join("t/transfer.rrd").is_file(), "{}", stderr(&o));
    // Goals named one by one, in order; a rock, a cell off the field, a cell not written X,Y and goals
    // beside --episodes are refused in one line, before any file is made.
    let named = ["record", "--planner", "astar", "--terrain", "paper-10x10", "--out", "g.rrd"];
    let o = marsnav(&[&named[..], &["--goal", "9,9", "--goal", "0,5"]].concat(), d.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("2 greedy episodes"), "{}", String::from_utf8_lossy(&o.stdout));
    std::fs::remove_file(d.path().join("g.rrd")).unwrap();
    for (goal, why) in [
        ("8,0", "goal (8, 0) is a blocked cell"),
        ("10,3", "goal (10, 3) lies off the 10×10 field"),
        ("9", "'9' is not a cell: write it X,Y"),
    ] {
        assert_one_line_error(&marsnav(&[&named[..], &["--goal", goal]].concat(), d.path()), &[why]);
        assert!(!d.path().join("g.rrd").exists(), "{goal}: nothing written");
    }
    let o = marsnav(&[&named[..], &["--goal", "9,9", "--episodes", "2"]].concat(), d.path());
    assert_one_line_error(&o, &["--goal", "--episodes"]);
}

/// A suite runs every agent named on every set with the same goals, writes its table and report only
/// where told and never over a file unless forced, and refuses an unknown name in one line.
#[test]
fn a_suite_tabulates_every_agent_on_every_set_and_keeps_existing_files() {
    let d = tempfile::tempdir().unwrap();
    let o = marsnav(&["suite", "smoke-v1", "--planner", "astar", "--planner", "dstar-lite", "--out", "s"], d.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let table = std::fs::read_to_string(d.path().join("s.md")).unwrap();
    assert!(table.starts_with("Suite smoke-v1 (grid world), marsnav "), "{table}");
    let (figures, by_way_round) = table.split_once("Success by the way round").expect("the detour table");
    assert_eq!(figures.lines().filter(|l| l.starts_with("| ")).count(), 1 + 2 * 2 + 2, "{table}");
    assert!(by_way_round.contains("| set | way round | goals | astar | dstar-lite |"), "{table}");
    let r: serde_json::Value = serde_json::from_slice(&std::fs::read(d.path().join("s.json")).unwrap()).unwrap();
    let (sets, pooled) = (r["sets"].as_array().unwrap(), r["pooled"].as_array().unwrap());
    assert_eq!((sets.len(), pooled.len()), (4, 2));
    // The same goals for both: A* on the true map reaches each; the pooled goals are the sets' sum.
    assert_eq!(sets[0]["goals"], sets[1]["goals"]);
    assert_eq!(pooled[0]["success_rate"], 1.0);
    let sum: u64 = sets.iter().filter(|s| s["agent"] == "astar").map(|s| s["goals"].as_u64().unwrap()).sum();
    assert_eq!(pooled[0]["goals"].as_u64().unwrap(), sum);
    assert!(sets.iter().all(|s| s["us_per_move"].as_f64().unwrap() > 0.0));
    // The bands of the way round split each row's goals; A* on the true map reaches them in every band.
    for row in sets.iter().chain(pooled) {
        let bands = row["by_detour"].as_array().unwrap();
        assert_eq!(bands.iter().map(|b| b["goals"].as_u64().unwrap()).sum::<u64>(), row["goals"].as_u64().unwrap());
        if row["agent"] == "astar" {
            assert!(bands.iter().all(|b| b["success_rate"] == 1.0), "{row}");
        }
    }
    // Run again into the same files: refused before anything runs, the files as they were.
    let o = marsnav(&["suite", "smoke-v1", "--planner", "astar", "--out", "s"], d.path());
    assert!(!o.status.success() && stderr(&o).contains("--force"), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(d.path().join("s.md")).unwrap(), table);
    // A stem in a folder not made yet, and one with a dot: the folder is made, the extensions added.
    let o = marsnav(&["suite", "smoke-v1", "--planner", "astar", "--out", "results/run.v2"], d.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(d.path().join("results/run.v2.md").is_file() && d.path().join("results/run.v2.json").is_file());
    // A policy that trained on one of a set's fields: the report names the field beside that set, and
    // says nothing of the set it did not train on.
    let o = marsnav(
        &[
            "train",
            "--obs",
            "local",
            "--terrain",
            "gen:gusev:12x12:7001-7003",
            "--episodes",
            "60",
            "--set",
            "pool.episodes_per_field=20",
            "--out",
            "local",
        ],
        d.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    // The run says which of its pool's fields it met, and for how long: three draws of 20 episodes,
    // the first on the pool's first field.
    let s: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.path().join("local/summary.json")).unwrap()).unwrap();
    let met = s["fields_met"].as_array().unwrap();
    assert_eq!(met.iter().map(|f| f["episodes"].as_u64().unwrap()).sum::<u64>(), 60, "{s}");
    assert!(met.iter().all(|f| f["episodes"].as_u64().unwrap() % 20 == 0), "{s}");
    assert_eq!(met[0]["field"], "gusev-12x12-s7001", "{s}");
    assert!(String::from_utf8_lossy(&o.stdout).contains(&format!("trained on {} of the pool's 3 fields", met.len())));
    let o = marsnav(&["suite", "smoke-v1", "--policy", "local", "--json"], d.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(r["sets"][0]["trained_on"], serde_json::json!(["gusev-12x12-s7001"]), "{r}");
    assert!(r["sets"][1].get("trained_on").is_none(), "{r}");
    assert_eq!(r["pooled"][0]["trained_on"], serde_json::json!(["gusev-12x12-s7001"]), "{r}");
    let o = marsnav(&["suite", "smoke-v1", "--policy", "local"], d.path());
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("Not held out: these policies trained on fields of these sets"), "{text}");
    assert!(text.contains("on gusev 12×12: 1 field (gusev-12x12-s7001)"), "{text}");
    // With the belief planner's moves: the policy's rows count what was replaced, the planner's run as
    // always, and the table says the policy's figures are a diagnostic.
    let o = marsnav(
        &["suite", "smoke-v1", "--policy", "local", "--planner", "astar", "--teacher-moves", "--json"],
        d.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(r["teacher_moves"], true);
    for row in r["sets"].as_array().unwrap().iter().chain(r["pooled"].as_array().unwrap()) {
        let m = &row["teacher_moves"];
        match row["agent"].as_str() {
            Some("astar") => assert!(m.is_null(), "{row}"),
            _ => {
                let (moves, replaced) = (m["moves"].as_u64().unwrap(), m["replaced"].as_u64().unwrap());
                assert!(moves > 0 && replaced <= moves, "{row}");
            }
        }
    }
    let o = marsnav(&["suite", "smoke-v1", "--policy", "local", "--teacher-moves"], d.path());
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("Diagnostic: every policy ran with the belief planner's move"), "{text}");
    assert!(text.contains("| set | agent | moves | replaced |"), "{text}");
    let o = marsnav(&["suite", "standard", "--planner", "astar"], d.path());
    let e = stderr(&o);
    assert!(!o.status.success() && e.contains("unknown suite 'standard'") && e.trim().lines().count() == 1, "{e}");
    let o = marsnav(&["suite", "smoke-v1"], d.path());
    assert!(!o.status.success() && stderr(&o).contains("--planner"), "{}", stderr(&o));
}
