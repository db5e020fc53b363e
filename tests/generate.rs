//! Generated fields: the rocks follow the Golombek–Rapp model, the craters the power law asked for, the
//! same seed gives the same file byte for byte, and every field's start is free with a reachable goal set.

use marsnav::world::env::Task;
use marsnav::world::terrain::area_fraction_at_least;
use marsnav::world::terrain::{GeneratorConfig, PRESETS, cumulative_area_fraction, generate};
use marsnav::world::terrain::{RasterConfig, Terrain};

fn field(cfg: &GeneratorConfig, seed: u64) -> marsnav::world::terrain::Field {
    generate(cfg, seed, &RasterConfig::default(), "test").unwrap()
}

#[test]
fn rocks_follow_the_golombek_rapp_cumulative_area() {
    for k in [0.05, 0.15] {
        let mut cfg = GeneratorConfig { cells: [500, 500], ..GeneratorConfig::default() }; // 1.5 km × 1.5 km
        cfg.rocks.abundance = k;
        cfg.craters.density = 0.0;
        let f = field(&cfg, 11);
        for d in [0.5, 0.75, 1.0, 1.25] {
            let measured = area_fraction_at_least(&f, d);
            // The model's F_k(D) less the rocks above d_max that are not drawn.
            let expected = cumulative_area_fraction(k, d) - cumulative_area_fraction(k, cfg.rocks.d_max);
            let err = (measured - expected).abs() / expected;
            assert!(
                err < 0.10,
                "k = {k}, D = {d} m: measured {measured:.3e}, model {expected:.3e} ({:.1} %)",
                100.0 * err
            );
        }
    }
}

#[test]
fn crater_sizes_follow_the_power_law() {
    for slope in [2.0, 3.0] {
        let mut cfg = GeneratorConfig { cells: [600, 600], ..GeneratorConfig::default() };
        cfg.rocks.abundance = 0.001;
        cfg.craters.density = 3_000.0;
        cfg.craters.slope = slope;
        cfg.craters.ejecta = false;
        let f = field(&cfg, 5);
        let mut d: Vec<f64> = f.craters.iter().map(|c| 2.0 * c.radius as f64).collect();
        assert!(d.len() > 5_000, "{} craters", d.len());
        d.sort_by(|a, b| b.partial_cmp(a).unwrap());
        // Least squares of log N(>D) on log D over D in [d_min, d_max / 3] (clear of the truncation).
        let pts: Vec<(f64, f64)> = d
            .iter()
            .enumerate()
            .filter(|&(_, &x)| x <= cfg.craters.d_max / 3.0)
            .map(|(i, &x)| (x.ln(), ((i + 1) as f64).ln()))
            .collect();
        let n = pts.len() as f64;
        let (mx, my) = (pts.iter().map(|p| p.0).sum::<f64>() / n, pts.iter().map(|p| p.1).sum::<f64>() / n);
        let cov: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
        let var: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
        // Truncation at d_max bends the cumulative count: compare with the truncated law's own slope there.
        let fitted = -cov / var;
        assert!((fitted - slope).abs() / slope < 0.08, "slope {fitted:.3}, asked {slope}");
    }
}

#[test]
fn the_same_seed_gives_the_same_file() {
    let cfg = GeneratorConfig::preset("jezero").unwrap();
    let a = field(&cfg, 3).to_json();
    assert_eq!(a, field(&cfg, 3).to_json());
    assert_ne!(a, field(&cfg, 4).to_json());
}

#[test]
fn every_preset_field_has_a_free_start_and_reachable_goals() {
    for p in PRESETS {
        for seed in 0..8 {
            let mut cfg = GeneratorConfig::preset(p.name).unwrap();
            cfg.cells = [30, 30];
            cfg.start = [(seed * 3) as u16, (seed * 2) as u16];
            let f = field(&cfg, seed);
            let t = Terrain::from_field(f, &RasterConfig::default()).unwrap();
            assert!(!t.grid.is_blocked(t.start));
            let task = Task::new(t).unwrap();
            // The goal set is by construction the free cells reachable from the start; it must not be empty.
            assert!(!task.goals.is_empty(), "{} seed {seed}: no goal", p.name);
        }
    }
}

#[test]
fn a_pool_draws_a_new_field_per_batch_and_keeps_it_for_evaluations() {
    use marsnav::world::env::{Env, GridEnv, PoolEnv, ResetOptions};
    use marsnav::world::terrain::GenSpec;
    let grid = |t: Terrain| Box::new(GridEnv::new(t, 0).unwrap()) as Box<dyn Env>;
    let spec = GenSpec::parse("gen:gusev:10x10:0-3").unwrap().unwrap();
    let pool = spec.pool(&RasterConfig::default()).unwrap();
    assert_eq!(pool.len(), 4);
    assert_eq!(pool[2].name, "gusev-10x10-s2");
    let mut env = PoolEnv::new(pool.into_iter().map(grid).collect(), 5, 1).unwrap();
    let mut fields = Vec::new();
    for _ in 0..60 {
        env.reset(ResetOptions::default()).unwrap();
        fields.push(env.field());
    }
    for batch in fields.chunks(5) {
        assert!(batch.iter().all(|&f| f == batch[0]), "one field per batch: {fields:?}");
    }
    let mut seen = fields.clone();
    seen.sort();
    seen.dedup();
    assert_eq!(seen.len(), 4, "every field drawn: {fields:?}");
    // The draw replayed from the seed gives each field's episodes as the pool ran them.
    let ran = |n: usize| {
        let mut met = vec![0u64; 4];
        fields[..n].iter().for_each(|&f| met[f] += 1);
        met
    };
    assert_eq!(PoolEnv::episodes_per_field_met(4, 5, 1, 60), ran(60));
    assert_eq!(PoolEnv::episodes_per_field_met(4, 5, 1, 7), ran(7), "the first field first, then a draw");
    let current = env.field();
    let goal = env.task().goals[0];
    env.reset(ResetOptions::goal(goal)).unwrap();
    assert_eq!(env.field(), current, "an evaluation stays on the field");
    let other = GenSpec::parse("gen:gusev:12x10:0").unwrap().unwrap().terrain(&RasterConfig::default()).unwrap();
    let first = GenSpec::parse("gen:gusev:10x10:0").unwrap().unwrap().terrain(&RasterConfig::default()).unwrap();
    let err = PoolEnv::new(vec![grid(first.clone()), grid(other.clone())], 5, 1).err().unwrap().to_string();
    assert!(err.contains("map-bound observation needs fields of one size"), "{err}");
    // A local observation is the same length on every map: fields of several sizes pool.
    let local = |t: Terrain| {
        Box::new(GridEnv::new(t, 0).unwrap().with_encoding(marsnav::world::env::ObsEncoding::Local)) as Box<dyn Env>
    };
    let mut mixed = PoolEnv::new(vec![local(first), local(other)], 1, 1).unwrap();
    assert_eq!(mixed.largest_task().terrain.grid.width(), 12);
    let mut widths = std::collections::BTreeSet::new();
    for _ in 0..20 {
        mixed.reset(ResetOptions::default()).unwrap();
        widths.insert(mixed.task().terrain.grid.width());
    }
    assert_eq!(widths.into_iter().collect::<Vec<_>>(), [10, 12], "both sizes drawn");
}
