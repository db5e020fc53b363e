//! The README's commands run as written, in order, with small episode counts: the set-up command's
//! training run, then every `marsnav` line of the tour (the Python line is run by the Python package's
//! tests, which have the package installed).

use std::path::Path;
use std::process::Command;

/// The lines of the README's block under `heading` that start with `marsnav`, without their comments.
fn commands(readme: &str, heading: &str) -> Vec<String> {
    let section = readme.split(heading).nth(1).unwrap_or_else(|| panic!("the README has no {heading}"));
    let block = section.split("```sh").nth(1).and_then(|b| b.split("```").next()).expect("a sh block");
    block
        .lines()
        .map(|l| l.split("  #").next().unwrap_or_default().trim().to_string())
        .filter(|l| l.starts_with("marsnav "))
        .collect()
}

/// `args` with episode counts cut to a test's size: every `--episodes N` of a training a thousandth
/// (at least 12), and a training or table given none a small one.
fn small(args: &[String]) -> Vec<String> {
    let training = matches!(args.first().map(String::as_str), Some("train" | "reproduce"));
    let mut out = Vec::new();
    let mut given = false;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        out.push(a.clone());
        if a == "--episodes" && training {
            let n: u64 = it.next().expect("a count").parse().expect("a number");
            out.push((n / 1000).max(12).to_string());
            given = true;
        }
    }
    if training && !given && !args.iter().any(|a| a == "--resume") {
        out.extend(["--episodes".to_string(), "12".to_string()]);
    }
    out
}

fn run(args: &[String], dir: &Path) {
    let o = Command::new(env!("CARGO_BIN_EXE_marsnav")).args(args).current_dir(dir).output().expect("marsnav runs");
    assert!(o.status.success(), "`marsnav {}` failed: {}", args.join(" "), String::from_utf8_lossy(&o.stderr));
}

#[test]
fn every_command_of_the_readme_runs_as_written() {
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    let tour = commands(&readme, "## A tour");
    assert!(tour.len() >= 12, "the tour has its commands: {tour:?}");
    let d = tempfile::tempdir().unwrap();
    // The tour runs from a clone of the repository: its `configs/` are there.
    std::fs::create_dir(d.path().join("configs")).unwrap();
    for f in std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/configs")).unwrap() {
        let f = f.unwrap().path();
        std::fs::copy(&f, d.path().join("configs").join(f.file_name().unwrap())).unwrap();
    }
    // The set-up command (`cargo run --release -- train`) trains the run the tour starts from.
    run(&small(&["train".to_string()]), d.path());
    for line in &tour {
        let args: Vec<String> = line.split_whitespace().skip(1).map(str::to_string).collect();
        run(&small(&args), d.path());
    }
    assert!(d.path().join("gusev.png").exists() && d.path().join("runs/gdh-30/summary.json").exists());
}
