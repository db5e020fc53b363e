//! One Adam step of a Q-network on a batch of 64, as the learner takes it: forward, Huber loss on the
//! taken actions' values, backward, gradient clipping, update. Shared by the benchmarks of each network.

use criterion::Criterion;
use marsnav::agent::nn::{Adam, AdamConfig, Mlp, clip_grad_norm, huber};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Benchmarks `name`: Adam steps of `net` under `adam` on random inputs in [−1, 1] (or 0/1 when
/// `binary`, as a local window's are) and random targets.
pub fn bench_adam_step(c: &mut Criterion, name: &str, mut net: Mlp, adam: AdamConfig, binary: bool) {
    let (dim, n_out, batch) = (net.n_inputs(), net.n_outputs(), 64);
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let x: Vec<f32> = (0..batch * dim)
        .map(|_| if binary { rng.random_range(0..2) as f32 } else { rng.random_range(-1.0..1.0) })
        .collect();
    let targets: Vec<f32> = (0..batch).map(|_| rng.random_range(-1.0..1.0)).collect();
    let actions: Vec<usize> = (0..batch).map(|_| rng.random_range(0..n_out)).collect();
    let mut ws = net.workspace(batch);
    let mut grads = net.grads();
    let (mut opt, lr) = (Adam::new(&net), adam.lr);
    let (mut err, mut derr, mut d_out) = (vec![0.0; batch], vec![0.0; batch], vec![0.0; batch * n_out]);
    c.bench_function(name, |b| {
        b.iter(|| {
            let q = net.forward(&x, batch, &mut ws);
            for i in 0..batch {
                err[i] = q[i * n_out + actions[i]] - targets[i];
            }
            let loss = huber(&err, 1.0, &mut derr);
            d_out.fill(0.0);
            for i in 0..batch {
                d_out[i * n_out + actions[i]] = derr[i];
            }
            net.backward(&x, batch, &mut ws, &d_out, &mut grads);
            clip_grad_norm(&mut grads, 10.0);
            opt.step(&mut net, &grads, &adam, lr);
            loss
        })
    });
}
