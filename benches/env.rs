//! The grid world's step, and end-to-end training throughput.

use std::hint::black_box;
use std::sync::atomic::AtomicBool;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use marsnav::train::{Algo, TrainConfig};
use marsnav::train::{Quiet, train};
use marsnav::world::env::{Env, GridEnv, ResetOptions};
use marsnav::world::terrain::Terrain;

fn grid_step(c: &mut Criterion) {
    let mut env = GridEnv::new(Terrain::bundled("paper-20x20").unwrap(), 0).unwrap();
    env.reset(ResetOptions::default()).unwrap();
    // A walk that bounces between two free cells and never ends the episode early.
    let mut i = 0usize;
    c.bench_function("grid env step (20x20)", |b| {
        b.iter(|| {
            i += 1;
            let s = env.step(black_box(i % 2));
            if s.done() {
                env.reset(ResetOptions::default()).unwrap();
            }
            s.reward
        })
    });
}

/// DQN-HER with one gradient step (batch 64) per environment step, from an empty buffer to the end of
/// training (including ε-greedy acting, HER sampling and target updates).
fn training_throughput(c: &mut Criterion) {
    let mut group = c.benchmark_group("training");
    group.sample_size(10);
    // The paper's network and the settings of a common Python DQN + HER stack (4-256-64-4 on the four
    // coordinates, plain DQN targets), then marsnav's defaults (one-hot input, double DQN).
    let settings = [
        ("paper net, DQN targets", vec!["obs=coords", "dqn.double_dqn=false", "dqn.hidden=[256, 64]"]),
        ("paper net, one-hot, double DQN", vec!["dqn.hidden=[256, 64]"]),
        ("defaults", vec![]),
    ];
    let terrain = "paper-10x10";
    for (name, sets) in settings {
        let mut cfg = TrainConfig { algo: Algo::DqnHer, episodes: 400, eval_every: 0, ..TrainConfig::default() };
        for s in sets {
            cfg.set(s).unwrap();
        }
        cfg.dqn.learning_starts = cfg.dqn.batch_size as u64;
        let t = Terrain::bundled(terrain).unwrap();
        let run = |cfg: &TrainConfig| {
            let mut env = GridEnv::new(t.clone(), cfg.seed).unwrap().with_encoding(cfg.obs);
            train(&mut env, cfg, &mut Quiet, &AtomicBool::new(false)).unwrap()
        };
        // Same seed, same run: every iteration takes exactly these environment steps.
        let steps = run(&cfg).env_steps;
        group.throughput(Throughput::Elements(steps));
        group.bench_function(format!("dqn-her {terrain} env steps: {name}"), |b| b.iter(|| run(&cfg).env_steps));
    }
    // GDH-DQN on the largest reference map: one low-level gradient step per move and one high-level
    // step (batch 64 over 600 subgoal cells, three quarters virtual options) per subgoal decision.
    let mut cfg = TrainConfig { algo: Algo::GdhDqn, episodes: 200, eval_every: 0, ..TrainConfig::default() };
    (cfg.dqn.learning_starts, cfg.high.learning_starts) = (64, 16);
    let t = Terrain::bundled("paper-20x30").unwrap();
    let run = |cfg: &TrainConfig| {
        let mut env = GridEnv::new(t.clone(), cfg.seed).unwrap();
        train(&mut env, cfg, &mut Quiet, &AtomicBool::new(false)).unwrap()
    };
    let steps = run(&cfg).env_steps;
    group.throughput(Throughput::Elements(steps));
    group.bench_function("gdh-dqn paper-20x30 env steps: defaults", |b| b.iter(|| run(&cfg).env_steps));
    group.finish();
}

criterion_group!(benches, grid_step, training_throughput);
criterion_main!(benches);
