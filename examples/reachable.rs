//! How much of a generated field the rover can reach from its start, per preset and size: the median
//! and lowest share of reachable cells over a range of seeds, and how many seeds reach less than 30 %.
//!
//! ```sh
//! cargo run --release --example reachable -- 30,50,100 0-99 jezero,pathfinder
//! ```

use anyhow::Context;
use marsnav::world::terrain::{GenSpec, PRESETS, RasterConfig};

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let sizes: Vec<u16> =
        args.first().map_or("30,60,100", String::as_str).split(',').map(str::parse).collect::<Result<_, _>>()?;
    let (first, last) = args.get(1).map_or("0-39", String::as_str).split_once('-').context("seeds: A-B")?;
    let (first, last): (u64, u64) = (first.parse()?, last.parse()?);
    let all = PRESETS.map(|p| p.name).join(",");
    let presets = args.get(2).map_or(all.as_str(), String::as_str).split(',').map(String::from).collect::<Vec<_>>();
    println!("| preset | size | median | lowest | seeds below 30 % |\n|---|---|---|---|---|");
    for preset in &presets {
        for &n in &sizes {
            let mut shares = Vec::new();
            for seed in first..=last {
                let t = GenSpec::parse(&format!("gen:{preset}:{n}x{n}:{seed}"))?
                    .context("not a gen: spec")?
                    .terrain(&RasterConfig::default())?;
                shares.push(t.grid.distances_from(t.start).reachable().count() as f64 / t.grid.len() as f64);
            }
            shares.sort_by(f64::total_cmp);
            let below = shares.iter().filter(|&&s| s < 0.3).count();
            let pct = |x: f64| format!("{:.0} %", 100.0 * x);
            println!(
                "| {preset} | {n}×{n} | {} | {} | {below} of {} |",
                pct(shares[shares.len() / 2]),
                pct(shares[0]),
                shares.len()
            );
        }
    }
    Ok(())
}
