//! Dense ground that can be driven: for every preset at 30×30 and larger, at least 95 % of seeds reach
//! at least 30 % of the field's cells from the start, and inside each unit of a dense field the rocks
//! follow the Golombek–Rapp model of that unit's abundance (within 10 %).

use marsnav::world::Cell;
use marsnav::world::terrain::{
    GeneratorConfig, PRESETS, RasterConfig, Terrain, cumulative_area_fraction, generate, polygon_area,
};

/// The share of the field's cells reachable from the start of preset `preset`'s field `seed` of
/// `n × n` cells.
fn reachable_share(preset: &str, n: u16, seed: u64) -> f64 {
    let mut cfg = GeneratorConfig::preset(preset).unwrap();
    cfg.cells = [n, n];
    let raster = RasterConfig::default();
    let t = Terrain::from_field(generate(&cfg, seed, &raster, "t").unwrap(), &raster).unwrap();
    t.grid.distances_from(t.start).reachable().count() as f64 / t.grid.len() as f64
}

#[test]
fn every_preset_reaches_a_third_of_its_field_from_the_start() {
    // Seeds 1000 on: none of the ones the units' settings were chosen on (0–99).
    let cases: Vec<(&str, u16, u64)> = PRESETS
        .iter()
        .flat_map(|p| [(30, 40), (60, 40), (100, 20), (300, 4)].map(|(n, seeds)| (p.name, n, seeds)))
        .collect();
    let results: Vec<(String, usize, u64)> = std::thread::scope(|s| {
        let halves: Vec<_> = [0, 1]
            .map(|half| {
                let cases = &cases;
                s.spawn(move || {
                    cases
                        .iter()
                        .skip(half)
                        .step_by(2)
                        .map(|&(preset, n, seeds)| {
                            let low = (1000..1000 + seeds).filter(|&s| reachable_share(preset, n, s) < 0.3).count();
                            (format!("{preset} {n}×{n}"), low, seeds)
                        })
                        .collect::<Vec<_>>()
                })
            })
            .into_iter()
            .collect();
        halves.into_iter().flat_map(|h| h.join().unwrap()).collect()
    });
    for (set, low, seeds) in results {
        assert!(low as f64 <= 0.05 * seeds as f64, "{set}: {low} of {seeds} seeds reach less than 30 % of the cells");
    }
}

/// Area of rocks of diameter ≥ each of `ds`, and area of ground, inside the rocky units and inside the
/// plains of preset `preset`'s field `seed` of `n × n` cells (craters off: they bring their own ejecta
/// rocks). Inside means on the cells whose neighbours within two cells (6 m, beyond the largest rock's
/// reach) lie in the same unit, so that no rock of the other unit is counted.
fn unit_rock_areas(preset: &str, n: u16, seed: u64, ds: &[f64]) -> [(Vec<f64>, f64); 2] {
    let mut cfg = GeneratorConfig::preset(preset).unwrap();
    cfg.cells = [n, n];
    cfg.craters.density = 0.0;
    let f = generate(&cfg, seed, &RasterConfig::default(), "t").unwrap();
    let units = cfg.unit_map(seed).expect("a dense preset comes in units");
    let n = n as i32;
    let unit = |x: i32, y: i32| units.is_rocky(Cell::new(x.clamp(0, n - 1) as u16, y.clamp(0, n - 1) as u16));
    let interior = |x: i32, y: i32| (-2..=2).all(|dy| (-2..=2).all(|dx| unit(x + dx, y + dy) == unit(x, y)));
    let inner: Vec<Option<bool>> = (0..n * n).map(|i| interior(i % n, i / n).then(|| unit(i % n, i / n))).collect();
    let cell_area = (cfg.cell_size as f64).powi(2);
    let mut out = [(vec![0.0; ds.len()], 0.0), (vec![0.0; ds.len()], 0.0)];
    for u in inner.iter().flatten() {
        out[!*u as usize].1 += cell_area;
    }
    for r in &f.rocks {
        let a = polygon_area(&r.vertices);
        let m = r.vertices.len() as f64;
        let c = r.vertices.iter().fold([0.0, 0.0], |s, v| [s[0] + v[0] as f64 / m, s[1] + v[1] as f64 / m]);
        let (x, y) = ((c[0] / 3.0) as i32, (c[1] / 3.0) as i32);
        if let Some(u) = inner[(y.clamp(0, n - 1) * n + x.clamp(0, n - 1)) as usize] {
            for (i, &d) in ds.iter().enumerate() {
                if (4.0 * a / std::f64::consts::PI).sqrt() >= d {
                    out[!u as usize].0[i] += a;
                }
            }
        }
    }
    out
}

#[test]
fn rocks_inside_each_unit_follow_golombek_rapp_at_its_abundance() {
    let ds = [0.5, 0.75, 1.0];
    for preset in ["jezero", "pathfinder"] {
        // Four 2.4 km fields, diameters up to 1 m: the plains' larger rocks are few, and the noise of
        // their count must stay well inside the 10 % asked (measured: within 2.2 %).
        let sums = std::thread::scope(|s| {
            let parts: Vec<_> = [21, 22, 23, 24]
                .map(|seed| s.spawn(move || unit_rock_areas(preset, 800, seed, &ds)))
                .into_iter()
                .collect();
            let mut sums = [(vec![0.0; ds.len()], 0.0), (vec![0.0; ds.len()], 0.0)];
            for p in parts {
                for (sum, part) in sums.iter_mut().zip(p.join().unwrap()) {
                    sum.1 += part.1;
                    sum.0.iter_mut().zip(part.0).for_each(|(a, b)| *a += b);
                }
            }
            sums
        });
        let cfg = GeneratorConfig::preset(preset).unwrap();
        let (k_rocky, k_plains) = cfg.units.abundances(cfg.rocks.abundance);
        for ((unit, k), (rock_area, ground)) in [("rocky", k_rocky), ("plains", k_plains)].into_iter().zip(&sums) {
            assert!(*ground > 1e6, "{preset} {unit}: only {ground} m² inside the unit");
            for (&d, &a) in ds.iter().zip(rock_area) {
                let measured = a / ground;
                let expected = cumulative_area_fraction(k, d) - cumulative_area_fraction(k, cfg.rocks.d_max);
                let err = (measured - expected).abs() / expected;
                assert!(err < 0.10, "{preset} {unit} (k = {k:.3}), D = {d} m: {measured:.3e} vs {expected:.3e}");
            }
        }
        // The field's mean abundance is the preset's.
        let f = cfg.units.rocky_fraction;
        assert!((f * k_rocky + (1.0 - f) * k_plains - cfg.rocks.abundance).abs() < 1e-9);
    }
}
