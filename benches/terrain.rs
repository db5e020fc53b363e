//! Generating and rasterising a 1,000 × 1,000-cell (3 km × 3 km) field at rock abundance k = 0.15.

use criterion::{Criterion, criterion_group, criterion_main};
use marsnav::world::terrain::{GeneratorConfig, generate};
use marsnav::world::terrain::{RasterConfig, rasterise};

fn big_field(c: &mut Criterion) {
    let mut cfg = GeneratorConfig::preset("jezero").unwrap();
    cfg.cells = [1000, 1000];
    let raster = RasterConfig::default();
    let mut group = c.benchmark_group("terrain");
    group.sample_size(10);
    group.bench_function("generate 1000x1000 cells, k = 0.15", |b| {
        b.iter(|| generate(&cfg, 1, &raster, "bench").unwrap().rocks.len())
    });
    let field = generate(&cfg, 1, &raster, "bench").unwrap();
    eprintln!("{} rocks, {} craters, {} sand patches", field.rocks.len(), field.craters.len(), field.sand.len());
    group.bench_function("write 1000x1000 field as JSON", |b| b.iter(|| field.to_json().len()));
    group.bench_function("rasterise 1000x1000 cells, k = 0.15", |b| b.iter(|| rasterise(&field, &raster).len()));
    group.finish();
}

criterion_group!(benches, big_field);
criterion_main!(benches);
