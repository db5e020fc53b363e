//! A run survives being stopped at any moment: SIGKILL at drawn moments (some inside checkpoint writes),
//! SIGTERM like Ctrl-C, and training whose numbers diverge; each leaves loadable policies and a run that
//! `--resume` finishes with the figures of a run never stopped.

use std::path::Path;
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

use rand::{RngExt, SeedableRng};

fn marsnav(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_marsnav")).args(args).current_dir(dir).output().expect("marsnav runs")
}

/// Starts marsnav; with the test-hooks feature, every durable write pauses `write_delay_ms`.
fn spawn(args: &[&str], dir: &Path, write_delay_ms: u64) -> Child {
    Command::new(env!("CARGO_BIN_EXE_marsnav"))
        .args(args)
        .current_dir(dir)
        .env("MARSNAV_TEST_WRITE_DELAY_MS", write_delay_ms.to_string())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("marsnav starts")
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))).unwrap()
}

/// A summary without what measures the machine.
fn figures(mut s: serde_json::Value) -> serde_json::Value {
    for key in ["wall_s", "env_steps_per_s", "machine", "interrupted"] {
        s.as_object_mut().unwrap().remove(key);
    }
    s
}

/// The run the kill test stops: DQN-HER on the 10×10 map, a checkpoint every 30 episodes (a gradient
/// step every 4 moves, to keep it short).
const RUN: [&str; 14] = [
    "train",
    "--algo",
    "dqn-her",
    "--episodes",
    "300",
    "--seed",
    "2",
    "--no-record",
    "--set",
    "eval_every=30",
    "--set",
    "dqn.train_freq=4",
    "--out",
    "run",
];

#[test]
fn a_run_killed_at_any_moment_resumes_to_the_figures_of_one_never_stopped() {
    let reference = tempfile::tempdir().unwrap();
    let o = marsnav(&RUN, reference.path());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let expected = figures(json(&reference.path().join("run/summary.json")));
    // How long the whole run takes with slowed writes: the kills are drawn inside that span.
    let start = Instant::now();
    let timed = tempfile::tempdir().unwrap();
    let out = spawn(&RUN, timed.path(), 25).wait_with_output().unwrap();
    assert!(out.status.success());
    let span = start.elapsed().as_millis() as u64;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(17);
    let mut resumed_from_state = 0;
    let mut inside_a_write = 0;
    for k in 0..20 {
        let d = tempfile::tempdir().unwrap();
        let mut child = spawn(&RUN, d.path(), 25);
        let at = rng.random_range(span / 20..span);
        std::thread::sleep(Duration::from_millis(at));
        let _ = child.kill(); // SIGKILL: no handler runs
        let _ = child.wait();
        let run = d.path().join("run");
        // A write under way leaves its hidden temporary file (or folder) behind.
        let hidden = |dir: &Path| {
            std::fs::read_dir(dir).into_iter().flatten().flatten().any(|e| {
                let name = e.file_name().to_string_lossy().into_owned();
                name.starts_with('.') && (name.ends_with(".tmp") || name.ends_with(".next"))
            })
        };
        inside_a_write += (hidden(&run) || hidden(&run.join("policy")) || hidden(&run.join("policy-best"))) as usize;
        // Whatever moment the kill hit, the policies that exist load.
        for policy in ["policy", "policy-best"] {
            if run.join(policy).exists() {
                marsnav::agent::Checkpoint::load(&run.join(policy))
                    .unwrap_or_else(|e| panic!("kill {k} at {at} ms: {policy}/ does not load: {e}"));
            }
        }
        if !run.join("config.toml").exists() {
            continue; // killed before the run folder began: nothing to resume
        }
        resumed_from_state += run.join("state.bin").exists() as usize;
        let o = marsnav(&["train", "--resume", "run", "--json"], d.path());
        assert!(o.status.success(), "kill {k} at {at} ms: resume failed: {}", String::from_utf8_lossy(&o.stderr));
        let got = figures(serde_json::from_slice(&o.stdout).unwrap());
        assert_eq!(got, expected, "kill {k} at {at} ms: the resumed run differs from the one never stopped");
        for policy in ["policy", "policy-best"] {
            marsnav::agent::Checkpoint::load(&run.join(policy)).unwrap();
        }
    }
    assert!(resumed_from_state >= 5, "only {resumed_from_state} kills came after a saved state");
    // The pause that lands kills inside writes is built with the test-hooks feature only (`.ci/run`
    // runs this test with it); without, the kills land where they fall.
    if cfg!(feature = "test-hooks") {
        assert!(inside_a_write >= 3, "only {inside_a_write} of 20 kills landed inside a write");
    }
    eprintln!("20 kills: {resumed_from_state} after a saved state, {inside_a_write} inside a write");
}

#[cfg(unix)]
#[test]
fn sigterm_stops_like_ctrl_c_and_the_run_resumes() {
    let d = tempfile::tempdir().unwrap();
    let child = spawn(&["train", "--episodes", "1000000", "--out", "run", "--set", "eval_every=200"], d.path(), 0);
    let policy = d.path().join("run/policy/policy.json");
    let deadline = Instant::now() + Duration::from_secs(60);
    while !policy.exists() && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(50));
    }
    assert!(policy.exists(), "no checkpoint within 60 s");
    // SAFETY: sends SIGTERM to the child we spawned, which is still running.
    assert_eq!(unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGTERM) }, 0);
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(143), "128 + SIGTERM; stderr: {}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stderr).contains("terminated"));
    let s = json(&d.path().join("run/summary.json"));
    assert_eq!(s["interrupted"], true);
    let episodes = s["episodes"].as_u64().unwrap();
    let target = (episodes + 50).to_string();
    let o = marsnav(&["train", "--resume", "run", "--episodes", &target, "--json"], d.path());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!((r["episodes"].as_u64(), r["interrupted"].as_bool()), (Some(episodes + 50), Some(false)));
}

#[test]
fn a_diverging_run_stops_with_the_level_and_episode_and_keeps_its_last_good_checkpoint() {
    let d = tempfile::tempdir().unwrap();
    // A learning rate of 10³⁰ sends the weights to infinity within a few gradient steps once learning
    // starts (after 600 env steps, past the first checkpoint at episode 40).
    let args = [
        "train",
        "--algo",
        "dqn-her",
        "--episodes",
        "2000",
        "--no-record",
        "--out",
        "run",
        "--set",
        "eval_every=40",
        "--set",
        "dqn.adam.lr=1e30",
        "--set",
        "dqn.learning_starts=600",
    ];
    let o = marsnav(&args, d.path());
    assert!(!o.status.success());
    let stderr = String::from_utf8_lossy(&o.stderr);
    let e = stderr.trim_end().lines().last().unwrap_or_default();
    assert!(e.starts_with("error:") && stderr.matches("error:").count() == 1, "one error line: {stderr}");
    assert!(
        e.contains("diverged at episode") && e.contains("level 0") && e.contains("the checkpoint of episode"),
        "{e}"
    );
    let ckpt = marsnav::agent::Checkpoint::load(&d.path().join("run")).expect("the last good checkpoint loads");
    assert!(ckpt.net.params().iter().all(|v| v.is_finite()));
    let ev = marsnav(&["eval", "--policy", "run", "--json"], d.path());
    assert!(ev.status.success(), "{}", String::from_utf8_lossy(&ev.stderr));
}

#[test]
fn a_finished_run_is_extended_from_where_it_ended() {
    let d = tempfile::tempdir().unwrap();
    let short =
        ["train", "--algo", "dqn-her", "--no-record", "--set", "eval_every=100", "--episodes", "250", "--out", "r"];
    let o = marsnav(&short, d.path());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let ended = json(&d.path().join("r/summary.json"));
    // The state is saved where the run ended, not only at its last periodic evaluation (episode 200).
    let point = marsnav::usecase::resume_point(&d.path().join("r")).unwrap();
    assert_eq!(point, marsnav::usecase::ResumePoint { state_episode: Some(250), policy_episode: Some(250) });
    let curve_before = std::fs::read_to_string(d.path().join("r/curve.csv")).unwrap();
    let o = marsnav(&["train", "--resume", "r", "--episodes", "300", "--json"], d.path());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!String::from_utf8_lossy(&o.stderr).contains("goes back"));
    let extended: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(extended["episodes"], 300);
    assert!(extended["env_steps"].as_u64() > ended["env_steps"].as_u64());
    // The windows the first run closed stay as they were; the last one now ends at episode 300.
    let curve_after = std::fs::read_to_string(d.path().join("r/curve.csv")).unwrap();
    let rows = |t: &str| t.lines().take(3).map(String::from).collect::<Vec<_>>();
    assert_eq!(rows(&curve_after), rows(&curve_before), "header and the windows ending at 100 and 200");
    assert!(curve_after.lines().last().unwrap().starts_with("300,100,"));
    // A finished run of no more than one evaluation period extends too.
    let tiny = ["train", "--algo", "dqn", "--no-record", "--episodes", "60", "--out", "t"];
    assert!(marsnav(&tiny, d.path()).status.success());
    let o = marsnav(&["train", "--resume", "t", "--episodes", "80", "--json"], d.path());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(serde_json::from_slice::<serde_json::Value>(&o.stdout).unwrap()["episodes"], 80);
}

#[test]
fn a_kill_between_a_policy_and_its_state_goes_back_to_the_evaluation_before() {
    let d = tempfile::tempdir().unwrap();
    let args = ["train", "--algo", "dqn", "--no-record", "--set", "eval_every=50", "--episodes", "50", "--out", "r"];
    assert!(marsnav(&args, d.path()).status.success());
    let state_at_50 = std::fs::read(d.path().join("r/state.bin")).unwrap();
    let o = marsnav(&["train", "--resume", "r", "--episodes", "100", "--json"], d.path());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let finished = figures(serde_json::from_slice(&o.stdout).unwrap());
    // The state of episode 50 beside the policy of episode 100: what a kill after writing the policy of
    // the evaluation at episode 100, before its state, leaves.
    std::fs::write(d.path().join("r/state.bin"), state_at_50).unwrap();
    let point = marsnav::usecase::resume_point(&d.path().join("r")).unwrap();
    assert_eq!((point.state_episode, point.policy_episode), (Some(50), Some(100)));
    let o = marsnav(&["train", "--resume", "r", "--json"], d.path());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let note = String::from_utf8_lossy(&o.stderr);
    assert!(note.contains("episode 100") && note.contains("goes back to the one at episode 50"), "{note}");
    assert_eq!(figures(serde_json::from_slice(&o.stdout).unwrap()), finished, "and comes to the same run");
    // A folder that is not a run says so.
    let o = marsnav(&["train", "--resume", "nowhere"], d.path());
    assert!(String::from_utf8_lossy(&o.stderr).contains("nowhere: no such folder to resume"));
}
