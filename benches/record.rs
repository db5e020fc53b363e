//! What recording costs training: DQN-HER on the 10×10 map, 2,000 episodes, without a recording and
//! with every 100th training episode recorded (the default), its metrics and its final evaluation.

use std::sync::atomic::AtomicBool;

use criterion::{Criterion, criterion_group, criterion_main};
use marsnav::output::recording::{Layout, RecordSetup, RunRecorder, Viewer, open};
use marsnav::train::{Algo, RecordConfig, TrainConfig};
use marsnav::train::{Quiet, train};
use marsnav::world::env::GridEnv;
use marsnav::world::terrain::Terrain;

fn recording_overhead(c: &mut Criterion) {
    let cfg = TrainConfig { algo: Algo::DqnHer, episodes: 2_000, eval_every: 0, ..TrainConfig::default() };
    let terrain = Terrain::bundled("paper-10x10").unwrap();
    let dir = tempfile::tempdir().unwrap();
    let mut group = c.benchmark_group("recording");
    group.sample_size(10);
    group.bench_function("dqn-her 10x10 2000 episodes, no recording", |b| {
        b.iter(|| {
            let mut env = GridEnv::new(terrain.clone(), cfg.seed).unwrap();
            train(&mut env, &cfg, &mut Quiet, &AtomicBool::new(false)).unwrap().env_steps
        })
    });
    group.bench_function("dqn-her 10x10 2000 episodes, every 100th recorded", |b| {
        b.iter(|| {
            let rec = open(&dir.path().join("bench.rrd"), &Viewer::None, Layout::Training).unwrap();
            let setup = RecordSetup { hazard_height: 0.35, rover: Default::default(), encoding: cfg.obs };
            let record = RecordConfig { every: 100, ..RecordConfig::default() };
            let mut recorder = RunRecorder::new(rec, &terrain, setup, record, Quiet).unwrap();
            let mut env = GridEnv::new(terrain.clone(), cfg.seed).unwrap();
            train(&mut env, &cfg, &mut recorder, &AtomicBool::new(false)).unwrap().env_steps
        })
    });
    group.finish();
}

criterion_group!(benches, recording_overhead);
criterion_main!(benches);
