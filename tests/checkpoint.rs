//! Saved policies: they round-trip, and a checkpoint that does not fit says why.

use std::sync::atomic::AtomicBool;

use marsnav::agent::Checkpoint;
use marsnav::config::TrainConfig;
use marsnav::run::{RunSpec, eval_policy, train_to_dir};
use marsnav::terrain::Terrain;
use marsnav::train::Quiet;

fn trained(dir: &std::path::Path) -> marsnav::report::Summary {
    let spec = RunSpec {
        terrain: Terrain::bundled("paper-10x10").unwrap(),
        config: TrainConfig { episodes: 200, eval_every: 100, ..TrainConfig::default() },
        out: dir.to_path_buf(),
    };
    train_to_dir(&spec, &mut Quiet, &AtomicBool::new(false)).unwrap().0
}

#[test]
fn a_saved_policy_evaluates_as_it_did_in_training() {
    let d = tempfile::tempdir().unwrap();
    let summary = trained(d.path());
    let (e, report) = eval_policy(d.path(), None).unwrap();
    assert_eq!(e.eval, summary.eval);
    assert_eq!(report.episodes.len(), 75);
    let c = Checkpoint::load(d.path()).unwrap();
    assert_eq!(c.meta.sizes, vec![40, 256, 64, 4]);
    assert_eq!((c.meta.width, c.meta.height, c.meta.episodes), (10, 10, 200));
}

#[test]
fn a_checkpoint_for_another_map_size_is_refused() {
    let d = tempfile::tempdir().unwrap();
    trained(d.path());
    let err = eval_policy(d.path(), Some(Terrain::bundled("paper-20x30").unwrap())).unwrap_err().to_string();
    assert!(err.contains("10×10") && err.contains("30×20") && err.contains("paper-20x30"), "{err}");
}

#[test]
fn damaged_checkpoints_say_what_is_wrong() {
    let d = tempfile::tempdir().unwrap();
    trained(d.path());
    let policy = d.path().join("policy");
    let meta = std::fs::read_to_string(policy.join("policy.json")).unwrap();
    std::fs::write(policy.join("policy.json"), meta.replace("256", "128")).unwrap();
    let err = Checkpoint::load(d.path()).unwrap_err().to_string();
    assert!(err.contains("0.weight") && err.contains("[256, 40]") && err.contains("[128, 40]"), "{err}");
    std::fs::write(policy.join("policy.json"), &meta).unwrap();
    std::fs::write(policy.join("model.safetensors"), b"not weights").unwrap();
    let err = Checkpoint::load(d.path()).unwrap_err().to_string();
    assert!(err.contains("model.safetensors") && err.contains("not a safetensors file"), "{err}");
    std::fs::write(policy.join("policy.json"), "{").unwrap();
    assert!(Checkpoint::load(d.path()).unwrap_err().to_string().contains("unreadable metadata"));
}
