//! The examples run as their headers say. `cargo test` builds every example beside the tests
//! (`target/<profile>/examples/`), so a test runs the built program; run alone (`cargo test --test
//! examples`) nothing builds them, and the test says so and skips, unless MARSNAV_REQUIRE_ALL is set.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The built example `name`, beside this test's own executable (`…/deps/examples-…` → `…/examples/`).
fn example(name: &str) -> Option<PathBuf> {
    let exe = std::env::current_exe().ok()?;
    let path = exe.parent()?.parent()?.join("examples").join(format!("{name}{}", std::env::consts::EXE_SUFFIX));
    if path.is_file() {
        return Some(path);
    }
    assert!(
        std::env::var_os("MARSNAV_REQUIRE_ALL").is_none(),
        "MARSNAV_REQUIRE_ALL: example `{name}` is not built at {} (run the whole `cargo test`, which builds the examples)",
        path.display()
    );
    eprintln!("skipped: example `{name}` is not built (`cargo test` without `--test` builds the examples)");
    None
}

fn run(program: &Path, args: &[&str], dir: &Path) -> Output {
    Command::new(program).args(args).current_dir(dir).output().expect("the program runs")
}

fn text(o: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}

#[test]
fn the_failures_example_draws_every_goal_and_records_the_failed_ones_without_overwriting() {
    let Some(failures) = example("failures") else { return };
    let d = tempfile::tempdir().unwrap();
    // A policy of 20 episodes on the paper's 10×10 map: far from learned, so some goals fail.
    let marsnav = Path::new(env!("CARGO_BIN_EXE_marsnav"));
    let o = run(
        marsnav,
        &["train", "--algo", "dqn-her", "--terrain", "paper-10x10", "--episodes", "20", "--out", "run", "--no-record"],
        d.path(),
    );
    assert!(o.status.success(), "train failed:\n{}", text(&o));

    let o = run(&failures, &["run"], d.path());
    assert!(o.status.success(), "the example failed:\n{}", text(&o));
    let out = String::from_utf8(o.stdout).unwrap();
    let lines: Vec<&str> = out.lines().collect();
    assert!(lines.len() >= 11, "the map's 10 rows, then the figures: {out}");
    // The map, north row first: 10 rows of 10, one start, the paper map's rocks, every other cell a goal
    // with its outcome; then the figures.
    let map = &lines[..10];
    assert!(map.iter().all(|r| r.chars().count() == 10), "{out}");
    assert!(map.iter().all(|r| r.chars().all(|c| "S#oxt".contains(c))), "every free cell is a goal: {out}");
    assert_eq!(map.iter().map(|r| r.matches('S').count()).sum::<usize>(), 1, "{out}");
    let failed: usize = map.iter().map(|r| r.matches(['x', 't']).count()).sum();
    assert!(failed > 0, "a policy of 20 episodes fails some goals: {out}");
    assert!(lines[10].starts_with("success ") && lines[10].contains("SPL"), "{out}");

    if cfg!(feature = "rerun") {
        let o = run(&failures, &["run", "failed.rrd"], d.path());
        assert!(o.status.success(), "recording failed:\n{}", text(&o));
        assert!(text(&o).contains(&format!("{failed} failed episodes recorded in failed.rrd")), "{}", text(&o));
        let written = std::fs::read(d.path().join("failed.rrd")).unwrap();
        assert!(written.len() > 1000, "a recording of {failed} episodes");
        // The file now exists: a second run refuses it, saying what to pass, and leaves it as it was.
        let o = run(&failures, &["run", "failed.rrd"], d.path());
        let refused = "failed.rrd exists: pass --force to replace it, or name another file";
        assert!(!o.status.success() && text(&o).contains(refused), "an existing file is refused:\n{}", text(&o));
        assert_eq!(std::fs::read(d.path().join("failed.rrd")).unwrap(), written);
    }
    // A user's file under a name that is not a recording's is refused, whatever the build, untouched.
    std::fs::write(d.path().join("notes.txt"), "mine").unwrap();
    let o = run(&failures, &["run", "notes.txt"], d.path());
    assert!(!o.status.success(), "a name not ending in .rrd is refused:\n{}", text(&o));
    if cfg!(feature = "rerun") {
        // The example prints the error as the CLI does, in words, not as a variant's fields.
        assert!(text(&o).contains("notes.txt: a recording is written as .rrd"), "the reason: {}", text(&o));
        assert!(!text(&o).contains("Extension {"), "{}", text(&o));
    }
    assert_eq!(std::fs::read_to_string(d.path().join("notes.txt")).unwrap(), "mine");
}
