//! The physics world: discrete actions per second of the physics env on a 20×20 field with 200 rocks,
//! and the cost of one control period of the continuous simulator (its rapier steps).

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use marsnav::world::env::{Env, PhysicsEnv, ResetOptions};
use marsnav::world::physics::{Command, PhysicsConfig, RoverSim};
use marsnav::world::terrain::Terrain;
use marsnav::world::terrain::{Field, Rock};
use marsnav::world::{Cell, Move};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// 20×20 cells, 200 irregular rocks (0.3–0.9 m across, four in each of 50 cells, kept inside their cell
/// so that the raster margin blocks only those cells).
fn rocky_field() -> Field {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut f = Field::empty("bench", 20, 20, 3.0, Cell::new(0, 0));
    let mut cells: Vec<(u16, u16)> = (0..400).map(|i| (i % 20, i / 20)).filter(|&c| c != (0, 0)).collect();
    for k in 0..50 {
        let j = rng.random_range(k..cells.len());
        cells.swap(k, j);
        let (cx, cy) = cells[k];
        for _ in 0..4 {
            let (x, y) = (cx as f32 * 3.0 + rng.random_range(1.0..2.0), cy as f32 * 3.0 + rng.random_range(1.0..2.0));
            let r = rng.random_range(0.15..0.45);
            let phase: f32 = rng.random_range(0.0..6.3);
            let vertices =
                (0..7).map(|v| phase + v as f32 * 0.9).map(|a: f32| [x + r * a.cos(), y + r * a.sin()]).collect();
            f.rocks.push(Rock { vertices, height: 0.5 });
        }
    }
    f
}

fn physics_env_step(c: &mut Criterion) {
    let cfg = PhysicsConfig::default();
    let terrain = Terrain::from_field(rocky_field(), &cfg.raster).unwrap();
    let grid = terrain.grid.clone();
    let mut env = PhysicsEnv::new(terrain, &cfg, 0).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut obs = env.reset(ResetOptions::default()).unwrap();
    // A random walk over free cells: every action is a whole move (turn and drive), as a policy's are.
    let mut act = move |env: &mut PhysicsEnv| {
        let free: Vec<usize> =
            (0..4).filter(|&a| grid.neighbour(obs.agent, Move::ALL[a]).is_some_and(|n| !grid.is_blocked(n))).collect();
        let s = env.step(free[rng.random_range(0..free.len())]);
        obs = if s.done() { env.reset(ResetOptions::default()).unwrap() } else { s.obs };
        s
    };
    // How long a move takes, for the rapier cost per action in docs/benchmarks.md.
    let (mut moves, mut periods) = (0u32, 0f64);
    for _ in 0..2_000 {
        let before = env.sim().time();
        let s = act(&mut env);
        if let Some(p) = s.info.physics {
            moves += 1;
            periods += ((p.sim_time - if s.info.steps == 1 { 0.0 } else { before }) / cfg.control_period) as f64;
        }
    }
    eprintln!(
        "physics env: {:.1} control periods ({} rapier steps each) per move on average",
        periods / moves as f64,
        cfg.substeps
    );
    let mut group = c.benchmark_group("physics");
    group.throughput(Throughput::Elements(1));
    group.bench_function("physics env discrete action (20x20, 200 rocks)", |b| b.iter(|| act(&mut env).reward));
    let field = rocky_field();
    let mut sim = RoverSim::new(&field, &cfg, 0).unwrap();
    let mut k = 0u32;
    group.bench_function("continuous sim control period (2 rapier steps, 200 rocks)", |b| {
        b.iter(|| {
            k += 1;
            if k.is_multiple_of(50) {
                sim.reset(marsnav::world::physics::Pose2d { x: 1.5, y: 1.5, heading: 0.0 }, [30.0, 30.0]).unwrap();
            }
            // Turning in place on the start cell: no contact ends the period early.
            black_box(sim.step(Command { forward: 0.0, turn: 1.0 }).slip)
        })
    });
    group.finish();
}

criterion_group!(benches, physics_env_step);
criterion_main!(benches);
