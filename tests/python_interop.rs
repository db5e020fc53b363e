//! The saved weights load in Python (safetensors + numpy) and compute the same Q-values.
//!
//! Runs where a Python with `safetensors` and `numpy` is found: `MARSNAV_PYTHON` names it (`.ci/run`
//! sets it to a virtual environment it installs), else `python3` on PATH. Without one the test says so
//! and passes, except under CI, where the interpreter is required.

use std::process::Command;

use marsnav::agent::nn::Mlp;
use marsnav::agent::{Checkpoint, PolicyMeta};
use marsnav::world::Cell;
use marsnav::world::env::ObsEncoding;
use rand::SeedableRng;

fn python() -> Option<String> {
    let candidate = std::env::var("MARSNAV_PYTHON").unwrap_or_else(|_| "python3".into());
    let ok = Command::new(&candidate)
        .args(["-c", "import safetensors.numpy, numpy"])
        .output()
        .is_ok_and(|o| o.status.success());
    ok.then_some(candidate)
}

#[test]
fn python_reads_the_weights_and_agrees_on_q_values() {
    let Some(py) = python() else {
        // `.ci/run` sets MARSNAV_REQUIRE_ALL: there, a missing Python is a failure, not a skip.
        assert!(
            std::env::var_os("MARSNAV_REQUIRE_ALL").is_none(),
            "MARSNAV_REQUIRE_ALL: a Python with safetensors and numpy is required (MARSNAV_PYTHON)"
        );
        eprintln!("skipped: no Python with safetensors and numpy");
        return;
    };
    let net = Mlp::new(&[4, 256, 64, 4], &mut rand_chacha::ChaCha8Rng::seed_from_u64(3));
    let meta = PolicyMeta {
        format: marsnav::agent::CHECKPOINT_FORMAT,
        algo: marsnav::train::Algo::DqnHer,
        sizes: net.sizes().to_vec(),
        obs: ObsEncoding::Coords,
        terrain: "t".into(),
        fields: 1,
        env: Default::default(),
        eval_set: None,
        width: 10,
        height: 10,
        start: Cell::new(0, 0),
        episodes: 0,
        seed: 3,
        hierarchy: None,
        high_sizes: Vec::new(),
        sensing: None,
        acting: Default::default(),
    };
    let dir = tempfile::tempdir().unwrap();
    Checkpoint { meta, net: net.clone(), high: Vec::new() }.save(dir.path()).unwrap();
    let x = [0.25f32, -0.5, 0.75, 1.0];
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/python/forward.py");
    let out = Command::new(&py).arg(script).arg(dir.path()).args(x.iter().map(|v| v.to_string())).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let theirs: Vec<f32> =
        String::from_utf8(out.stdout).unwrap().split_whitespace().map(|v| v.parse().unwrap()).collect();
    let ours = net.forward_one(&x, &mut net.single_buffer()).to_vec();
    assert_eq!(theirs.len(), ours.len());
    for (a, b) in theirs.iter().zip(&ours) {
        assert!((a - b).abs() < 1e-4, "python {theirs:?} vs rust {ours:?}");
    }
}
