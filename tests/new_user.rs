//! What a new user ran into, each now answered as it should be: messages that name what is wrong once,
//! on one line; runs that are not overwritten by accident; damaged weights and impossible sizes refused.

use std::path::Path;
use std::process::{Command, Output};

fn marsnav(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_marsnav")).args(args).current_dir(dir).output().expect("marsnav runs")
}

/// Fails with one line on stderr containing every `needle` and none of `absent`.
fn one_line_error(o: &Output, needles: &[&str], absent: &[&str]) -> String {
    assert!(!o.status.success(), "expected failure, stdout: {}", String::from_utf8_lossy(&o.stdout));
    let e = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(e.trim_end().lines().count(), 1, "not one line: {e}");
    for n in needles {
        assert!(e.contains(n), "{n:?} not in {e}");
    }
    for n in absent {
        assert!(!e.contains(n), "{n:?} in {e}");
    }
    e
}

#[test]
fn argument_errors_keep_what_clap_names() {
    let d = tempfile::tempdir().unwrap();
    one_line_error(&marsnav(&["eval"], d.path()), &["--policy", "--planner astar|dstar-lite"], &[]);
    one_line_error(&marsnav(&["terrain", "generate", "--preset", "gusev"], d.path()), &["--out"], &[]);
    one_line_error(&marsnav(&["trian"], d.path()), &["'trian'", "similar subcommand", "'train'"], &[]);
    one_line_error(&marsnav(&["train", "--episode", "5"], d.path()), &["'--episode'", "'--episodes'"], &[]);
    one_line_error(&marsnav(&["train", "--episodes", "-3"], d.path()), &["-3", "--episodes"], &["unexpected argument"]);
    one_line_error(&marsnav(&["eval", "--planner", "astar", "--goals", "-1"], d.path()), &["--goals", "-1"], &[]);
    // A count past any reasonable run is refused before its memory is taken.
    let huge = ["record", "--planner", "astar", "--terrain", "paper-10x10", "--episodes", "1000000000000"];
    one_line_error(&marsnav(&huge, d.path()), &["1000000000000 episodes", "at most 10000000"], &["memory allocation"]);
}

#[test]
fn an_existing_run_folder_is_refused_unless_overwritten() {
    let d = tempfile::tempdir().unwrap();
    let args = ["train", "--algo", "dqn", "--episodes", "30", "--out", "run"];
    assert!(marsnav(&args, d.path()).status.success());
    assert!(d.path().join("run/recording.rrd").exists());
    let before = std::fs::read(d.path().join("run/summary.json")).unwrap();
    one_line_error(&marsnav(&args, d.path()), &["run already holds a run", "--resume", "--overwrite"], &[]);
    assert_eq!(std::fs::read(d.path().join("run/summary.json")).unwrap(), before, "left as it was");
    let o = marsnav(
        &["train", "--algo", "dqn", "--episodes", "30", "--out", "run", "--no-record", "--overwrite"],
        d.path(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!d.path().join("run/recording.rrd").exists(), "nothing of the old run stays beside the new one");
    // The default folder still takes the next free name.
    assert!(marsnav(&["train", "--algo", "dqn", "--episodes", "30", "--no-record"], d.path()).status.success());
    assert!(marsnav(&["train", "--algo", "dqn", "--episodes", "30", "--no-record"], d.path()).status.success());
    assert!(d.path().join("runs/dqn-one-hot-paper-10x10-s0-2").exists());
}

#[test]
fn weights_that_are_not_finite_are_refused() {
    let d = tempfile::tempdir().unwrap();
    assert!(
        marsnav(&["train", "--algo", "dqn", "--episodes", "30", "--no-record", "--out", "run"], d.path())
            .status
            .success()
    );
    let path = d.path().join("run/policy/model.safetensors");
    let mut bytes = std::fs::read(&path).unwrap();
    // Overwrite the last weights (the last bias) with NaN, keeping the size.
    let n = bytes.len();
    bytes[n - 8..].copy_from_slice(&[0, 0, 0xc0, 0x7f, 0, 0, 0xc0, 0x7f]);
    std::fs::write(&path, bytes).unwrap();
    one_line_error(&marsnav(&["eval", "--policy", "run"], d.path()), &["model.safetensors", "non-finite", "NaN"], &[]);
}

#[test]
fn impossible_sizes_are_refused_with_the_estimate_and_large_ones_load() {
    let d = tempfile::tempdir().unwrap();
    one_line_error(
        &marsnav(
            &["terrain", "generate", "--preset", "gusev", "--cells", "65535x65535", "--out", "big.json"],
            d.path(),
        ),
        &["65535×65535", "1.1 TB needed", "this machine has"],
        &[],
    );
    assert!(!d.path().join("big.json").exists());
    one_line_error(
        &marsnav(&["terrain", "show", "gen:gusev:20000x20000:0"], d.path()),
        &["20000×20000", "102.4 GB needed"],
        &[],
    );
    // A field file declaring 10¹² cells (3,000 km a side at 3 m) is refused before anything of that size
    // is made, and so is one just inside the grid's limit of 65,535 cells a side.
    let field = r#"{"format":"marsnav-field","version":1,"name":"huge","size":[3000000.0,3000000.0],"cell_size":3.0,
        "start":{"position":[1.5,1.5],"heading":0.0},"rocks":[],"craters":[],"sand":[]}"#;
    std::fs::write(d.path().join("huge.json"), field).unwrap();
    one_line_error(&marsnav(&["terrain", "show", "huge.json"], d.path()), &["3000000 m", "at most 65535 cells"], &[]);
    std::fs::write(d.path().join("edge.json"), field.replace("3000000.0", "196605.0")).unwrap();
    one_line_error(&marsnav(&["terrain", "show", "edge.json"], d.path()), &["65535×65535", "needed"], &[]);
    // 5,000 × 5,000 cells load.
    let mut text = String::with_capacity(5001 * 5000);
    for y in 0..5000 {
        for x in 0..5000 {
            text.push(if (x, y) == (0, 4999) {
                'S'
            } else if (x * 7 + y * 13) % 17 == 0 {
                '#'
            } else {
                '.'
            });
        }
        text.push('\n');
    }
    std::fs::write(d.path().join("large.txt"), text).unwrap();
    let o = marsnav(&["terrain", "show", "large.txt", "--json"], d.path());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // A generation of a million cells or more says it is under way (a note line without a terminal).
    let o = marsnav(&["terrain", "show", "gen:gusev:1100x1000:0", "--json"], d.path());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("note: generating gen:gusev:1100x1000:0: 1100×1000 cells"));
}

#[test]
fn file_errors_say_their_reason_once() {
    let d = tempfile::tempdir().unwrap();
    let twice = |e: &str| {
        let reason = "No such file or directory";
        assert!(e.matches(reason).count() <= 1, "said twice: {e}");
    };
    let e = one_line_error(&marsnav(&["train", "--config", "none.toml"], d.path()), &["none.toml"], &[]);
    twice(&e);
    let e = one_line_error(&marsnav(&["train", "--resume", "nowhere"], d.path()), &["nowhere"], &[]);
    twice(&e);
    let e = one_line_error(
        &marsnav(&["terrain", "generate", "--preset", "gusev", "--out", "no/such/dir/f.json"], d.path()),
        &["no/such/dir"],
        &[],
    );
    twice(&e);
    std::fs::write(d.path().join("afile"), "x").unwrap();
    one_line_error(
        &marsnav(&["terrain", "show", "paper-10x10", "--png", "afile/x.png"], d.path()),
        &["afile/x.png"],
        &["ImageError", "IoError", "Os {"],
    );
}

#[test]
fn a_map_bound_policy_says_what_its_encoding_is_bound_to() {
    let d = tempfile::tempdir().unwrap();
    for (obs, out, says) in [
        ("one-hot", "oh", "one-hot columns and rows of a 10×10 map"),
        ("coords", "co", "coordinates scaled to the map size"),
    ] {
        let args = ["train", "--algo", "dqn", "--episodes", "20", "--no-record", "--obs", obs, "--out", out];
        assert!(marsnav(&args, d.path()).status.success());
        one_line_error(&marsnav(&["eval", "--policy", out, "--terrain", "paper-20x20"], d.path()), &[says], &[]);
    }
}

#[test]
fn small_things_say_what_they_mean() {
    let d = tempfile::tempdir().unwrap();
    let ok = |args: &[&str]| {
        let o = marsnav(args, d.path());
        assert!(o.status.success(), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
        o
    };
    // Settings a command does not use are refused, not ignored.
    let e = marsnav(&["eval", "--planner", "astar", "--terrain", "paper-10x10", "--set", "dqn.gamma=0.5"], d.path());
    one_line_error(&e, &["--set dqn.gamma", "eval does not use this setting"], &[]);
    ok(&["eval", "--planner", "dstar-lite", "--terrain", "paper-10x10", "--set", "sensing.range=3"]);
    // The generator's margin is checked as the rasteriser's is.
    for m in ["-1", "100"] {
        let generate = ["terrain", "generate", "--preset", "gusev", "--margin", m, "--out", "m.json"];
        one_line_error(&marsnav(&generate, d.path()), &["--margin", "[0, cell size 3 m)"], &[]);
    }
    one_line_error(
        &marsnav(&["eval", "--planner", "astar", "--terrain", "gen:gusev:10x10:-1"], d.path()),
        &["seed '-1' is negative"],
        &["seed ''"],
    );
    let show = ok(&["terrain", "show", "gen:gusev:1x1:0"]);
    assert!(String::from_utf8_lossy(&show.stdout).contains("rock cover 0.00 %"));
    one_line_error(
        &marsnav(&["train", "--set", "dqn.adam.lr=inf"], d.path()),
        &["positive finite number, got inf"],
        &[],
    );
    one_line_error(
        &marsnav(&["record", "--planner", "astar", "--terrain", "paper-10x10", "--connect", "not-a-url"], d.path()),
        &["--connect not-a-url", "not a viewer's address", "rerun+http://HOST:PORT/proxy"],
        &[],
    );
    // A planner's header names it once.
    let p = ok(&["eval", "--planner", "dstar-lite", "--terrain", "paper-10x10"]);
    assert!(String::from_utf8_lossy(&p.stdout).starts_with("dstar-lite planner (grid world)\n"));
    // Goals past a field's count are said to be fewer.
    let g = ok(&["eval", "--planner", "astar", "--terrain", "paper-10x10", "--goals", "1000000"]);
    assert!(String::from_utf8_lossy(&g.stderr).contains("--goals 1000000: 1 of 1 fields have fewer"));
    // Missing files of a policy name themselves and what to do.
    ok(&["train", "--algo", "gdh-dqn", "--levels", "2", "--episodes", "20", "--out", "r"]);
    let rec = ok(&["record", "--policy", "r/policy-best", "--episodes", "2"]);
    let said = String::from_utf8_lossy(&rec.stdout);
    assert!(said.contains("recorded in r/record-grid-policy-best.rrd") && !said.contains(".."), "{said}");
    assert!(String::from_utf8_lossy(&rec.stderr).contains("open it with: rerun r/record-grid-policy-best.rrd"));
    // Transfer reports on other terrains are kept apart, and a rerun replaces only its own.
    ok(&["transfer", "--policy", "r", "--episodes", "3", "--no-record"]);
    ok(&["transfer", "--policy", "r", "--episodes", "3", "--no-record", "--terrain", "gen:gusev:10x10:4"]);
    ok(&["transfer", "--policy", "r", "--episodes", "3", "--no-record"]);
    assert!(
        d.path().join("r/transfer/transfer.json").exists()
            && d.path().join("r/transfer-gusev-10x10-4/transfer.json").exists()
    );
    one_line_error(
        &marsnav(&["transfer", "--policy", "r", "--episodes", "3", "--out", "r/transfer"], d.path()),
        &["r/transfer", "holds a transfer report already", "--force"],
        &[],
    );
    std::fs::remove_file(d.path().join("r/policy/level-1.safetensors")).unwrap();
    one_line_error(
        &marsnav(&["eval", "--policy", "r"], d.path()),
        &["r/policy/level-1.safetensors", "missing", "2 level(s)"],
        &[],
    );
    std::fs::remove_file(d.path().join("r/policy-best/terrain.txt")).unwrap();
    one_line_error(
        &marsnav(&["eval", "--policy", "r/policy-best"], d.path()),
        &["r/policy-best/terrain.txt", "missing", "--terrain"],
        &[],
    );
}

/// `marsnav … | head`: the pipe closes after a few lines, and the command ends as Unix tools end (by
/// SIGPIPE), not with a panic's message and exit code 101.
#[test]
fn a_closed_pipe_ends_the_command_quietly() {
    use std::io::{BufRead, BufReader};
    use std::os::unix::process::ExitStatusExt;
    use std::process::Stdio;
    let d = tempfile::tempdir().unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_marsnav"))
        .args(["train", "--episodes", "600", "--no-record", "--out", "r"])
        .current_dir(d.path())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut lines = BufReader::new(child.stderr.take().unwrap()).lines();
    assert!(lines.next().unwrap().is_ok(), "a first line of progress");
    drop(lines);
    let status = child.wait().unwrap();
    assert_eq!(status.signal(), Some(libc::SIGPIPE), "ended by the closed pipe: {status:?}");
}
