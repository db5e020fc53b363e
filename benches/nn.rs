//! The Q-network's hot paths: acting (one forward + argmax) and learning (one Adam step on a batch).

#[path = "common/adam.rs"]
mod adam;

use adam::bench_adam_step;
use criterion::{Criterion, criterion_group, criterion_main};
use marsnav::agent::nn::{AdamConfig, Mlp, argmax};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;

fn paper_net() -> Mlp {
    Mlp::new(&[4, 256, 64, 4], &mut ChaCha8Rng::seed_from_u64(0))
}

fn forward_argmax(c: &mut Criterion) {
    let net = paper_net();
    let mut buf = net.single_buffer();
    let x = [0.1f32, -0.4, 0.7, 0.2];
    c.bench_function("net 4-256-64-4: forward + argmax, one observation", |b| {
        b.iter(|| argmax(net.forward_one(black_box(&x), &mut buf)))
    });
}

fn adam_step(c: &mut Criterion) {
    let name = "net 4-256-64-4: Adam step (forward, Huber, backward, clip, update), batch 64";
    bench_adam_step(c, name, paper_net(), AdamConfig::default(), false);
}

criterion_group!(benches, forward_argmax, adam_step);
criterion_main!(benches);
