//! Generate a Mars-like field from a site preset, survey it, draw it, and train GDH-DQN on it: what
//! `marsnav terrain generate`, `terrain show` and `train --terrain gen:…` do, as library calls.
//!
//! `cargo run --release --example generate -- [PRESET] [OUT.png]`

use std::sync::atomic::AtomicBool;

use marsnav::output::plot_field;
use marsnav::train::TrainConfig;
use marsnav::train::{Quiet, train};
use marsnav::world::env::GridEnv;
use marsnav::world::terrain::survey;
use marsnav::world::terrain::{GeneratorConfig, Placement, generate};
use marsnav::world::terrain::{RasterConfig, Terrain};

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let preset = args.next().unwrap_or_else(|| "gusev".into());
    let png = args.next().unwrap_or_else(|| std::env::temp_dir().join("marsnav-field.png").display().to_string());

    // The preset, then any change: here 20×20 cells and clustered rocks.
    let mut cfg = GeneratorConfig::preset(&preset)?;
    cfg.cells = [20, 20];
    cfg.rocks.placement = Placement::Clustered;
    let raster = RasterConfig::default();
    let field = generate(&cfg, 7, &raster, &format!("{preset}-example"))?;
    let terrain = Terrain::from_field(field, &raster)?;

    let s = survey(&terrain, raster.hazard_height);
    println!(
        "{}: {} rocks ({} obstacles), k ≈ {:.3}, {:.1} % blocked, {} reachable cells",
        s.name,
        s.rocks,
        s.hazard_rocks,
        s.estimated_abundance.unwrap_or(0.0),
        100.0 * s.obstacle_fraction,
        s.reachable_cells
    );
    plot_field(std::path::Path::new(&png), &s.name, &terrain, raster.hazard_height)?;
    println!("picture in {png}");

    let config = TrainConfig { episodes: 3_000, seed: 1, ..TrainConfig::default() };
    let mut env = GridEnv::new(terrain, config.seed)?;
    let run = train(&mut env, &config, &mut Quiet, &AtomicBool::new(false))?;
    println!(
        "GDH-DQN after {} episodes: greedy success {:.1} %",
        run.episodes,
        100.0 * run.final_eval.stats.success_rate
    );
    Ok(())
}
