//! A user's files are never lost: every case in which a command once wrote over, emptied or cleared a
//! file or folder that marsnav did not write, or threw a finished run away, reproduced and refused.

use std::path::Path;
use std::process::{Command, Output};

fn marsnav(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_marsnav")).args(args).current_dir(dir).output().expect("marsnav runs")
}

fn ok(o: &Output) -> String {
    assert!(o.status.success(), "failed: {}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Fails with one line on stderr holding every `needle`.
fn refused(o: &Output, needles: &[&str]) -> String {
    assert!(!o.status.success(), "expected a refusal, stdout: {}", String::from_utf8_lossy(&o.stdout));
    let e = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(e.trim_end().lines().count(), 1, "not one line: {e}");
    for n in needles {
        assert!(e.contains(n), "{n:?} not in {e}");
    }
    e
}

#[test]
fn a_picture_is_written_only_where_asked_and_never_over_a_file() {
    let d = tempfile::tempdir().unwrap();
    let g = d.path().join("g.json");
    ok(&marsnav(&["terrain", "generate", "--preset", "gusev", "--cells", "12x12", "--out", "g.json"], d.path()));
    let field = std::fs::read(&g).unwrap();
    // Onto its own input: the extension is not a picture's, and the input is left whole.
    let e = refused(&marsnav(&["terrain", "show", "g.json", "--png", "g.json"], d.path()), &["g.json", ".png"]);
    assert!(!e.contains("ImageError") && !e.contains("backend error"), "{e}");
    assert_eq!(std::fs::read(&g).unwrap(), field, "the input is whole");
    std::fs::write(d.path().join("victim.txt"), "mine").unwrap();
    refused(&marsnav(&["terrain", "show", "g.json", "--png", "victim.txt"], d.path()), &["victim.txt", ".png"]);
    assert_eq!(std::fs::read_to_string(d.path().join("victim.txt")).unwrap(), "mine");
    // An existing picture is replaced only with --force.
    std::fs::write(d.path().join("old.png"), "not yet a picture").unwrap();
    refused(&marsnav(&["terrain", "show", "g.json", "--png", "old.png"], d.path()), &["old.png", "--force"]);
    assert_eq!(std::fs::read_to_string(d.path().join("old.png")).unwrap(), "not yet a picture");
    ok(&marsnav(&["terrain", "show", "g.json", "--png", "old.png", "--force"], d.path()));
    assert!(std::fs::read(d.path().join("old.png")).unwrap().starts_with(b"\x89PNG"));
    ok(&marsnav(&["terrain", "show", "g.json", "--png", "new.PNG"], d.path()));
    assert_eq!(std::fs::read_dir(d.path()).unwrap().count(), 4, "no temporary is left beside them");
}

#[test]
fn a_generated_field_never_replaces_a_file() {
    let d = tempfile::tempdir().unwrap();
    let mine = d.path().join("mine.txt");
    std::fs::write(&mine, "S..\n...\n").unwrap();
    // A field file is JSON: under another name marsnav could not read it back.
    let generate = |out: &str, force: bool| {
        let mut args = vec!["terrain", "generate", "--preset", "gusev", "--cells", "10x10", "--out", out];
        if force {
            args.push("--force");
        }
        marsnav(&args, d.path())
    };
    refused(&generate("mine.txt", false), &["mine.txt", ".json"]);
    refused(&generate("mine.txt", true), &["mine.txt", ".json"]);
    assert_eq!(std::fs::read_to_string(&mine).unwrap(), "S..\n...\n");
    ok(&generate("f.json", false));
    let first = std::fs::read(d.path().join("f.json")).unwrap();
    refused(&generate("f.json", false), &["f.json", "exists", "--force"]);
    assert_eq!(std::fs::read(d.path().join("f.json")).unwrap(), first);
    ok(&generate("f.json", true));
}

#[test]
fn overwrite_clears_only_marsnavs_own_runs() {
    let d = tempfile::tempdir().unwrap();
    let proj = d.path().join("proj");
    std::fs::create_dir_all(proj.join("src")).unwrap();
    std::fs::write(proj.join("config.toml"), "[package]\nname = \"mine\"\n").unwrap();
    std::fs::write(proj.join("src/main.py"), "print('mine')\n").unwrap();
    let train = |out: &str, extra: &[&str]| {
        let mut args = vec!["train", "--algo", "dqn", "--episodes", "20", "--no-record", "--out", out];
        args.extend_from_slice(extra);
        marsnav(&args, d.path())
    };
    for flags in [&[][..], &["--overwrite"][..]] {
        let e = refused(&train("proj", flags), &["proj", "not a marsnav run", "config.toml", "src"]);
        assert!(!e.contains("--resume"), "nothing there to resume: {e}");
        assert_eq!(std::fs::read_to_string(proj.join("src/main.py")).unwrap(), "print('mine')\n");
    }
    // A run of marsnav's is replaced with --overwrite; a file of the user's put inside it stops that.
    ok(&train("run", &[]));
    ok(&train("run", &["--overwrite"]));
    std::fs::write(d.path().join("run/notes.txt"), "my notes").unwrap();
    refused(&train("run", &["--overwrite"]), &["run", "notes.txt", "did not write"]);
    assert_eq!(std::fs::read_to_string(d.path().join("run/notes.txt")).unwrap(), "my notes");
    assert!(d.path().join("run/summary.json").exists(), "the run is left as it was");
    // An empty folder is anyone's to fill.
    std::fs::create_dir(d.path().join("empty")).unwrap();
    ok(&train("empty", &[]));
    // A file where the run folder should be is refused.
    std::fs::write(d.path().join("afile"), "x").unwrap();
    refused(&train("afile", &["--overwrite"]), &["afile", "not a folder"]);
    assert_eq!(std::fs::read_to_string(d.path().join("afile")).unwrap(), "x");
}

#[test]
fn resume_never_throws_a_finished_run_away() {
    let d = tempfile::tempdir().unwrap();
    let args = ["train", "--algo", "dqn", "--episodes", "30", "--no-record", "--out", "fin"];
    ok(&marsnav(&args, d.path()));
    let fin = d.path().join("fin");
    std::fs::remove_file(fin.join("state.bin")).unwrap();
    let summary = std::fs::read(fin.join("summary.json")).unwrap();
    let policy = std::fs::read(fin.join("policy/model.safetensors")).unwrap();
    let e = refused(&marsnav(&["train", "--resume", "fin"], d.path()), &["fin", "state.bin", "--overwrite", "--out"]);
    assert!(e.contains("finished"), "{e}");
    assert_eq!(std::fs::read(fin.join("summary.json")).unwrap(), summary, "the summary is whole");
    assert_eq!(std::fs::read(fin.join("policy/model.safetensors")).unwrap(), policy, "the policy is whole");
    // A file is not a folder to resume, and says so.
    std::fs::write(d.path().join("file.txt"), "x").unwrap();
    refused(&marsnav(&["train", "--resume", "file.txt"], d.path()), &["file.txt", "not a folder"]);
    refused(&marsnav(&["train", "--resume", "nowhere"], d.path()), &["nowhere", "no such folder"]);
}

#[test]
fn a_diverged_run_says_what_it_kept() {
    let d = tempfile::tempdir().unwrap();
    let args = [
        "train",
        "--algo",
        "dqn",
        "--episodes",
        "200",
        "--no-record",
        "--set",
        "dqn.adam.lr=1e30",
        "--set",
        "dqn.learning_starts=10",
        "--set",
        "eval_every=1000",
        "--out",
        "div",
    ];
    let e = refused(&marsnav(&args, d.path()), &["diverged", "no checkpoint"]);
    assert!(!e.contains("is kept"), "{e}");
    assert!(!d.path().join("div/policy").exists());
}
