//! Saved policies: they round-trip, and a checkpoint that does not fit says why.

use std::sync::atomic::AtomicBool;

use marsnav::agent::Checkpoint;
use marsnav::train::Quiet;
use marsnav::train::TrainConfig;
use marsnav::usecase::{EvalSpec, RunSpec, eval_policy, train_to_dir};
use marsnav::world::terrain::{GenSpec, Terrain};

fn trained(dir: &std::path::Path) -> marsnav::output::Summary {
    let spec = RunSpec {
        terrain: Terrain::bundled("paper-10x10").unwrap(),
        config: TrainConfig { episodes: 200, eval_every: 100, ..TrainConfig::default() }.resolve().unwrap(),
        out: dir.to_path_buf(),
    };
    train_to_dir(&spec, &mut Quiet, &AtomicBool::new(false)).unwrap().0
}

#[test]
fn a_saved_policy_evaluates_as_it_did_in_training() {
    let d = tempfile::tempdir().unwrap();
    let summary = trained(d.path());
    let (e, report) = eval_policy(d.path(), &EvalSpec::default()).unwrap();
    assert_eq!(e.eval, summary.eval);
    assert_eq!(report.episodes.len(), 75);
    let c = Checkpoint::load(d.path()).unwrap();
    assert_eq!(c.meta.sizes, vec![40, 512, 128, 4]);
    assert_eq!(c.meta.high_sizes, vec![vec![40, 256, 128, 100]], "level 1 picks among the 100 cells");
    assert_eq!((c.meta.width, c.meta.height, c.meta.episodes), (10, 10, 200));

    // The best evaluation's policy is kept beside the last one, and evaluates as it did.
    let best = summary.best_eval.expect("a run has evaluations");
    let evals = std::fs::read_to_string(d.path().join("eval.csv")).unwrap();
    let rates: Vec<f64> = evals.lines().skip(1).map(|l| l.split(',').nth(1).unwrap().parse().unwrap()).collect();
    assert_eq!(rates.len(), 2, "at 100 and at 200 episodes");
    assert!(rates.iter().all(|&r| r <= best.stats.success_rate + 5e-5), "{rates:?} against {best:?}");
    let best_dir = d.path().join(marsnav::agent::BEST_POLICY_DIR);
    let (b, _) = eval_policy(&best_dir, &EvalSpec::default()).unwrap();
    assert_eq!(b.eval, best.stats);
    assert_eq!(Checkpoint::load(&best_dir).unwrap().meta.episodes, best.episode);
}

#[test]
fn a_checkpoint_for_another_map_size_is_refused() {
    let d = tempfile::tempdir().unwrap();
    trained(d.path());
    let err = eval_policy(
        d.path(),
        &EvalSpec { terrain: Some(Terrain::bundled("paper-20x30").unwrap()), ..EvalSpec::default() },
    )
    .unwrap_err()
    .to_string();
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

/// Sets the stop flag once `at` episodes are done, as Ctrl-C does.
struct StopAt<'a>(u64, &'a std::sync::atomic::AtomicBool);

impl marsnav::train::TrainObserver for StopAt<'_> {
    fn on_episode(&mut self, p: &marsnav::train::Progress) {
        if p.episode == self.0 {
            self.1.store(true, std::sync::atomic::Ordering::SeqCst);
        }
    }
}

/// The episodes of the best policies reported, in order.
#[derive(Default)]
struct Bests(Vec<u64>);

impl marsnav::train::TrainObserver for Bests {
    fn on_best(&mut self, best: &marsnav::train::BestPolicy) -> marsnav::Result<()> {
        self.0.push(best.episode);
        Ok(())
    }
}

#[test]
fn a_stopped_run_resumes_as_if_it_had_never_stopped() {
    let spec = |dir: &std::path::Path| RunSpec {
        terrain: Terrain::bundled("paper-10x10").unwrap(),
        config: {
            // Small networks: what is tested is that every level's state resumes exactly.
            let mut c = TrainConfig { episodes: 2_000, eval_every: 500, seed: 9, ..TrainConfig::default() };
            (c.dqn.hidden, c.high.hidden) = (vec![128, 32], vec![64, 64]);
            c.resolve().unwrap()
        },
        out: dir.to_path_buf(),
    };
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let mut straight_bests = Bests::default();
    let (straight, straight_run) = train_to_dir(&spec(a.path()), &mut straight_bests, &AtomicBool::new(false)).unwrap();

    let stop = AtomicBool::new(false);
    let (stopped, _) = train_to_dir(&spec(b.path()), &mut StopAt(1_250, &stop), &stop).unwrap();
    assert!(stopped.interrupted);
    assert_eq!(stopped.episodes, 1_250);
    assert!(stopped.updates > 0 && straight.updates > stopped.updates, "learning must be under way when stopped");
    let mut resumed_bests = Bests::default();
    let (resumed, resumed_run) =
        marsnav::usecase::resume_dir(b.path(), None, &mut resumed_bests, &AtomicBool::new(false)).unwrap();

    let strip = |mut s: marsnav::output::Summary| {
        (s.wall_s, s.env_steps_per_s) = (0.0, 0.0);
        s
    };
    assert_eq!(strip(resumed), strip(straight.clone()));
    assert_eq!(resumed_run.net, straight_run.net, "weights identical bit for bit");
    assert_eq!(resumed_run.high, straight_run.high, "every level's");
    assert!(!straight_run.high.is_empty(), "the default learner is the hierarchy");
    assert_eq!(resumed_run.evals, straight_run.evals);
    assert_eq!(format!("{:?}", resumed_run.windows), format!("{:?}", straight_run.windows));
    let csv = |d: &std::path::Path| std::fs::read_to_string(d.join("curve.csv")).unwrap();
    assert_eq!(csv(a.path()), csv(b.path()));
    // The best policy too. The stopped run's last evaluation (at 1,250 episodes) was its best, and the
    // resumed run does not have it: it starts by restoring the best of the saved state (at most 1,000).
    assert_eq!(stopped.best_eval.map(|b| b.episode), Some(1_250));
    let (before, after): (Vec<u64>, Vec<u64>) = straight_bests.0.iter().partition(|&&e| e <= 1_000);
    assert_eq!(resumed_bests.0[0], *before.last().unwrap());
    assert_eq!(resumed_bests.0[1..], after[..]);
    let best = |d: &std::path::Path| Checkpoint::load(&d.join(marsnav::agent::BEST_POLICY_DIR)).unwrap();
    let (best_a, best_b) = (best(a.path()), best(b.path()));
    assert_eq!((best_a.net, best_a.high, best_a.meta.episodes), (best_b.net, best_b.high, best_b.meta.episodes));
    assert_eq!(Some(best_a.meta.episodes), straight.best_eval.map(|b| b.episode));

    // Extending a finished run, and refusing what cannot be resumed.
    let (longer, _) = marsnav::usecase::resume_dir(b.path(), Some(2_100), &mut Quiet, &AtomicBool::new(false)).unwrap();
    assert_eq!(longer.episodes, 2_100);
    let err = marsnav::usecase::resume_dir(b.path(), Some(1_000), &mut Quiet, &AtomicBool::new(false)).unwrap_err();
    assert!(err.to_string().contains("more than 1000"), "{err}");
    let empty = tempfile::tempdir().unwrap();
    let err = marsnav::usecase::resume_dir(empty.path(), None, &mut Quiet, &AtomicBool::new(false)).unwrap_err();
    assert!(err.to_string().contains("not a run folder to resume"), "{err}");

    // A state from another release is refused by its header, not misread.
    let state = b.path().join("state.bin");
    let bytes = std::fs::read(&state).unwrap();
    let resume =
        || marsnav::usecase::resume_dir(b.path(), Some(2_200), &mut Quiet, &AtomicBool::new(false)).unwrap_err();
    let f = marsnav::train::TrainState::FORMAT;
    let mut newer = bytes.clone();
    newer[8..12].copy_from_slice(&(f + 1).to_le_bytes());
    std::fs::write(&state, &newer).unwrap();
    let err = resume().to_string();
    assert!(err.contains(&format!("format {}, this release reads format {f}", f + 1)), "{err}");
    std::fs::write(&state, &bytes[12..]).unwrap();
    assert!(resume().to_string().contains("not a training state of this release"));
    std::fs::write(&state, &bytes[..10]).unwrap();
    assert!(resume().to_string().contains("truncated header"));
    std::fs::write(&state, &bytes[..bytes.len() / 2]).unwrap();
    assert!(resume().to_string().contains("not a training state:"));
    std::fs::write(&state, &bytes).unwrap();
    let (again, _) = marsnav::usecase::resume_dir(b.path(), Some(2_200), &mut Quiet, &AtomicBool::new(false)).unwrap();
    assert_eq!(again.episodes, 2_200);
}

#[test]
fn stopping_several_seeds_keeps_what_ran() {
    let d = tempfile::tempdir().unwrap();
    let spec = RunSpec {
        terrain: Terrain::bundled("paper-10x10").unwrap(),
        config: TrainConfig { episodes: 400, eval_every: 100, ..TrainConfig::default() }.resolve().unwrap(),
        out: d.path().to_path_buf(),
    };
    let stop = AtomicBool::new(false);
    let observer = |_: &marsnav::usecase::RunSpec| -> Box<dyn marsnav::train::TrainObserver + Send + '_> {
        Box::new(StopAt(150, &stop))
    };
    let s = marsnav::usecase::train_seeds(&spec, &[7, 8, 9], 1, &observer, &stop).unwrap();
    assert_eq!(s.seeds, vec![7, 8, 9], "the seeds planned");
    assert_eq!(s.per_seed.len(), 1, "one job: the first seed is stopped, the others never begin");
    assert!(s.interrupted);
    assert_eq!(s.per_seed[0].episodes, 150);
    assert!(d.path().join("seed-7/state.bin").is_file() && !d.path().join("seed-8").exists());
    assert!(d.path().join("curve.png").is_file());
    // The folder resumes as a whole: the stopped seed continues, the two never begun train, and the
    // aggregate is written again over all three.
    let quiet =
        |_: &marsnav::usecase::RunSpec| -> Box<dyn marsnav::train::TrainObserver + Send + '_> { Box::new(Quiet) };
    let go = AtomicBool::new(false);
    let done = marsnav::usecase::resume_seeds(d.path(), None, 2, &quiet, &go).unwrap();
    assert!(!done.interrupted);
    assert_eq!(done.per_seed.iter().map(|r| (r.seed, r.episodes)).collect::<Vec<_>>(), [(7, 400), (8, 400), (9, 400)]);
    let written: marsnav::output::SeedsSummary =
        serde_json::from_str(&std::fs::read_to_string(d.path().join("summary.json")).unwrap()).unwrap();
    assert_eq!(written, done);
    // Seed 7 ended as a run never stopped would have.
    let single = tempfile::tempdir().unwrap();
    let one = RunSpec { config: spec.config.with_seed(7), out: single.path().to_path_buf(), ..spec.clone() };
    marsnav::usecase::train_to_dir(&one, &mut Quiet, &go).unwrap();
    let curve = |dir: &std::path::Path| std::fs::read_to_string(dir.join("curve.csv")).unwrap();
    assert_eq!(curve(&d.path().join("seed-7")), curve(single.path()));
    // Again: nothing left to run, every seed kept as it is.
    let before = std::fs::read(d.path().join("seed-8/policy/model.safetensors")).unwrap();
    let again = marsnav::usecase::resume_seeds(d.path(), None, 2, &quiet, &go).unwrap();
    assert_eq!(again.per_seed, done.per_seed);
    assert_eq!(std::fs::read(d.path().join("seed-8/policy/model.safetensors")).unwrap(), before);
}

/// A policy whose levels carry value-propagation heads (the far recipe's settings on a small field)
/// loads with its heads, learned away from their start, and evaluates as it did in training.
#[test]
fn a_policy_with_value_propagation_heads_evaluates_as_it_did_in_training() {
    let d = tempfile::tempdir().unwrap();
    let mut cfg =
        TrainConfig::from_toml(&std::fs::read_to_string("configs/far-subgoals.toml").unwrap(), "far").unwrap();
    let sets = ["episodes=40", "eval_every=40", "dqn.propagation.enabled=true", "high.propagation.enabled=true"];
    for set in sets {
        cfg.set(set).unwrap();
    }
    let spec = RunSpec {
        terrain: GenSpec::parse("gen:gusev:12x12:0").unwrap().unwrap().terrain(&Default::default()).unwrap(),
        config: cfg.resolve().unwrap(),
        out: d.path().to_path_buf(),
    };
    let (summary, _) = train_to_dir(&spec, &mut Quiet, &AtomicBool::new(false)).unwrap();
    let (e, _) = eval_policy(d.path(), &EvalSpec::default()).unwrap();
    assert_eq!(e.eval, summary.eval);
    let c = Checkpoint::load(d.path()).unwrap();
    for net in std::iter::once(&c.net).chain(&c.high) {
        let head = net.head().expect("each level keeps its head");
        assert_eq!(head.side(), 15, "nodes of 3 cells to the second ring's 22");
        assert_ne!(net.head_params()[..3], [0.0; 3], "the costs learned: {:?}", net.head_params());
    }
}
