//! Perception's hot paths: the sensor and the local encoding, the local network acting and learning, and
//! training throughput with the local observation.

use std::hint::black_box;
use std::sync::atomic::AtomicBool;

#[path = "common/adam.rs"]
mod adam;

use adam::bench_adam_step;
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use marsnav::agent::DqnConfig;
use marsnav::agent::nn::{EncoderSpec, Mlp, Propagation, PropagationConfig, PropagationSpec, Targets, argmax};
use marsnav::agent::symmetric::{ActionFrame, SymmetricValues};
use marsnav::train::{Algo, Quiet, TrainConfig, train};
use marsnav::world::Cell;
use marsnav::world::env::{Env, GridEnv, ObsEncoding, ResetOptions};
use marsnav::world::sensing::{Belief, GoalDistance, SensingConfig, View, local_dim, sense_grid, write_local};
use marsnav::world::symmetry::Symmetry;
use marsnav::world::terrain::GenSpec;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn gusev(cells: &str, seed: u64) -> marsnav::world::terrain::Terrain {
    GenSpec::parse(&format!("gen:gusev:{cells}:{seed}")).unwrap().unwrap().terrain(&Default::default()).unwrap()
}

/// The local network of the defaults: the window's inputs, `dqn.hidden`, four moves.
fn local_net() -> Mlp {
    let sizes = DqnConfig::default().layer_sizes(local_dim(SensingConfig::default().window), 4);
    Mlp::new(&sizes, &mut ChaCha8Rng::seed_from_u64(0))
}

fn sense_encode_act(c: &mut Criterion) {
    let t = gusev("30x30", 2000);
    let cfg = SensingConfig::default();
    let mut belief = Belief::new(30, 30);
    let at = Cell::new(15, 15);
    c.bench_function("grid sensor, range 5 with line of sight (one move)", |b| {
        b.iter(|| sense_grid(&t.grid, black_box(at), &cfg, &mut belief))
    });
    let net = local_net();
    let mut buf = net.single_buffer();
    let mut x = vec![0.0; net.n_inputs()];
    let name = format!("local net {:?}: window capture + encode + forward + argmax", net.sizes());
    c.bench_function(&name, |b| {
        b.iter(|| {
            let view = View::capture(&belief, black_box(at), cfg.layout());
            write_local(&view, at, Cell::new(29, 29), GoalDistance::Clipped, &mut x);
            argmax(net.forward_one(&x, &mut buf))
        })
    });
    // The view with the trace and the three coarse rings (blocks of 3, 9 and 27 cells).
    let full = SensingConfig { scales: 3, trace: true, ..cfg }.layout();
    let mut y = vec![0.0; full.dim()];
    c.bench_function("view capture + encode, window 4, trace and 3 coarse rings", |b| {
        b.iter(|| {
            let view = View::capture(&belief, black_box(at), full);
            write_local(&view, at, Cell::new(29, 29), GoalDistance::Clipped, &mut y);
            y[0]
        })
    });
    // What a local policy does at every decision: the values averaged over the eight symmetries, eight
    // single forward passes that skip the inputs ReLU zeroed.
    let mut sym = SymmetricValues::new(cfg.layout(), ActionFrame::Moves);
    let name = format!("local net {:?}: capture + encode + forward ×8 (symmetric) + argmax", net.sizes());
    c.bench_function(&name, |b| {
        b.iter(|| {
            let view = View::capture(&belief, black_box(at), cfg.layout());
            write_local(&view, at, Cell::new(29, 29), GoalDistance::Clipped, &mut x);
            argmax(sym.q_values(&net, &mut buf, &x))
        })
    });
    // The far recipe's high level (configs/far-subgoals.toml): the window with the trace and two coarse
    // rings in, the window's cells and the rings' blocks out, acting symmetrically.
    let far = SensingConfig { scales: 2, trace: true, ..cfg }.layout();
    let actions = ActionFrame::Rings { radius: far.window, scales: far.scales };
    let high = Mlp::new(&[far.dim(), 256, 128, actions.n_actions()], &mut ChaCha8Rng::seed_from_u64(0));
    let mut high_sym = SymmetricValues::new(far, actions);
    // The same with a value-propagation head (`high.propagation.enabled`): 15 × 15 nodes relaxed per pass.
    let spec = PropagationSpec {
        layout: far,
        distance: GoalDistance::Capped,
        targets: Targets::Subgoals { radius: far.window, scales: far.scales },
    };
    let headed = high.clone().with_head(Propagation::new(spec), &PropagationConfig::default());
    let mut z = vec![0.0; far.dim()];
    for (net, what) in [(&high, ""), (&headed, " with value propagation")] {
        let mut buf = net.single_buffer();
        let name =
            format!("far high level {:?}{what}: capture + encode + forward ×8 (symmetric) + argmax", net.sizes());
        c.bench_function(&name, |b| {
            b.iter(|| {
                let view = View::capture(&belief, black_box(at), far);
                write_local(&view, at, Cell::new(29, 29), GoalDistance::Capped, &mut z);
                argmax(high_sym.q_values(net, &mut buf, &z))
            })
        });
    }
    // The far recipe's low level with a crop of radius 20 read by the convolutional encoder
    // (`sensing.crop = 20`): 41 × 41 cells of three channels through three strided convolutions.
    let cropped = SensingConfig { scales: 2, trace: true, crop: 20, ..cfg }.layout();
    let encoded = cropped_net(cropped);
    let (mut buf, mut crop_sym, mut w) =
        (encoded.single_buffer(), SymmetricValues::new(cropped, ActionFrame::Moves), vec![0.0; cropped.dim()]);
    let name = format!(
        "local net {:?} with a 41 × 41 crop: capture + encode + forward ×8 (symmetric) + argmax",
        encoded.sizes()
    );
    c.bench_function(&name, |b| {
        b.iter(|| {
            let view = View::capture(&belief, black_box(at), cropped);
            write_local(&view, at, Cell::new(29, 29), GoalDistance::Capped, &mut w);
            argmax(crop_sym.q_values(&encoded, &mut buf, &w))
        })
    });
    // The same as one batch of eight rows, one matrix product per layer: measured slower (the dense
    // product cannot skip ReLU's zeros), kept here as the comparison.
    let (mut rows, mut mean, mut ws) = (vec![0.0; 8 * x.len()], [0.0f32; 4], net.workspace(8));
    let name = format!("local net {:?}: capture + encode + one batch of 8 rows (symmetric) + argmax", net.sizes());
    c.bench_function(&name, |b| {
        b.iter(|| {
            let view = View::capture(&belief, black_box(at), cfg.layout());
            write_local(&view, at, Cell::new(29, 29), GoalDistance::Clipped, &mut x);
            for (s, row) in Symmetry::ALL.into_iter().zip(rows.chunks_exact_mut(x.len())) {
                s.apply_local(cfg.layout(), &x, row);
            }
            let q = net.forward(&rows, 8, &mut ws);
            mean.fill(0.0);
            for (s, q) in Symmetry::ALL.into_iter().zip(q.chunks_exact(4)) {
                for (a, m) in mean.iter_mut().enumerate() {
                    *m += q[ActionFrame::Moves.apply(s, a)];
                }
            }
            argmax(&mean)
        })
    });
}

/// The low level's network over `layout`, whose crop the convolutional encoder reads.
fn cropped_net(layout: marsnav::world::sensing::LocalLayout) -> Mlp {
    let sizes = DqnConfig::default().layer_sizes(layout.dim(), 4);
    Mlp::encoded(&sizes, EncoderSpec::of(layout).expect("a crop"), &mut ChaCha8Rng::seed_from_u64(0))
}

fn adam_step(c: &mut Criterion) {
    let net = local_net();
    let name = format!("local net {:?}: Adam step, batch 64", net.sizes());
    bench_adam_step(c, &name, net, DqnConfig::default().adam, true);
    let far = SensingConfig { scales: 2, trace: true, ..SensingConfig::default() };
    let plain = Mlp::new(&[far.layout().dim(), 512, 128, 4], &mut ChaCha8Rng::seed_from_u64(0));
    let name = format!("far low level {:?}: Adam step, batch 64", plain.sizes());
    bench_adam_step(c, &name, plain, DqnConfig::default().adam, true);
    let net = cropped_net(SensingConfig { crop: 20, ..far }.layout());
    let name = format!("far low level {:?} with a 41 × 41 crop: Adam step, batch 64", net.sizes());
    bench_adam_step(c, &name, net, DqnConfig::default().adam, true);
}

/// Training with the local observation's defaults on one generated 30×30 field, one gradient step per
/// move, from an empty buffer; DQN-HER also with `dqn.teacher`.
fn training_throughput(c: &mut Criterion) {
    let mut group = c.benchmark_group("training, local observation");
    group.sample_size(10);
    let t = gusev("30x30", 0);
    // The last: the moves taught by the belief planner (a search over the belief per move, the margin
    // loss per gradient step).
    for (algo, teacher) in [(Algo::DqnHer, 0.0), (Algo::GdhDqn, 0.0), (Algo::DqnHer, 0.25)] {
        let mut cfg = TrainConfig::defaults_for(ObsEncoding::Local);
        (cfg.algo, cfg.episodes, cfg.eval_every, cfg.dqn.teacher) = (algo, 50, 0, teacher);
        (cfg.dqn.learning_starts, cfg.high.learning_starts) = (64, 16);
        let run = |cfg: &TrainConfig| {
            let env = GridEnv::new(t.clone(), cfg.seed).unwrap().with_encoding(cfg.obs);
            let mut env = env.with_sensing(cfg.sensing).unwrap();
            env.reset(ResetOptions::default()).unwrap();
            train(&mut env, cfg, &mut Quiet, &AtomicBool::new(false)).unwrap()
        };
        let steps = run(&cfg).env_steps;
        group.throughput(Throughput::Elements(steps));
        let taught = if teacher > 0.0 { ", taught" } else { "" };
        group.bench_function(format!("{}{taught} gusev-30x30 env steps", algo.name()), |b| {
            b.iter(|| run(&cfg).env_steps)
        });
    }
    group.finish();
}

criterion_group!(benches, sense_encode_act, adam_step, training_throughput);
criterion_main!(benches);
