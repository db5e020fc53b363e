//! The Q-network's hot paths: acting (one forward + argmax) and learning (one Adam step on a batch).

use criterion::{Criterion, criterion_group, criterion_main};
use marsnav::agent::nn::{Adam, AdamConfig, Mlp, argmax, clip_grad_norm, huber};
use rand::{RngExt, SeedableRng};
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
    let mut net = paper_net();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let batch = 64;
    let x: Vec<f32> = (0..batch * 4).map(|_| rng.random_range(-1.0..1.0)).collect();
    let targets: Vec<f32> = (0..batch).map(|_| rng.random_range(-1.0..1.0)).collect();
    let actions: Vec<usize> = (0..batch).map(|_| rng.random_range(0..4)).collect();
    let mut ws = net.workspace(batch);
    let mut grads = net.grads();
    let mut adam = Adam::new(&net, AdamConfig::default());
    let mut err = vec![0.0; batch];
    let mut derr = vec![0.0; batch];
    let mut d_out = vec![0.0; batch * 4];
    c.bench_function("net 4-256-64-4: Adam step (forward, Huber, backward, clip, update), batch 64", |b| {
        b.iter(|| {
            let q = net.forward(&x, batch, &mut ws);
            for i in 0..batch {
                err[i] = q[i * 4 + actions[i]] - targets[i];
            }
            let loss = huber(&err, 1.0, &mut derr);
            d_out.fill(0.0);
            for i in 0..batch {
                d_out[i * 4 + actions[i]] = derr[i];
            }
            net.backward(&x, batch, &mut ws, &d_out, &mut grads);
            clip_grad_norm(&mut grads, 10.0);
            adam.step(&mut net, &grads);
            loss
        })
    });
}

criterion_group!(benches, forward_argmax, adam_step);
criterion_main!(benches);
