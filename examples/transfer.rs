//! Train DQN-HER on the grid of the 10×10 reference map, save it, and check how it transfers to the
//! physics world: what `marsnav train` followed by `marsnav transfer` does, as library calls.
//!
//! `cargo run --release --example transfer`

use std::sync::atomic::AtomicBool;

use marsnav::train::Quiet;
use marsnav::train::{Algo, TrainConfig};
use marsnav::usecase::transfer_table;
use marsnav::usecase::{Goals, TransferSpec, transfer, write_transfer};
use marsnav::usecase::{RunSpec, train_to_dir};
use marsnav::world::physics::PhysicsConfig;
use marsnav::world::terrain::Terrain;

fn main() -> anyhow::Result<()> {
    let terrain = Terrain::bundled("paper-10x10")?;
    let out = std::env::temp_dir().join("marsnav-transfer-example");
    let config = TrainConfig { algo: Algo::DqnHer, episodes: 6_000, seed: 1, ..TrainConfig::default() };
    let spec = RunSpec { terrain: terrain.clone(), config: config.resolve()?, out: out.clone() };
    train_to_dir(&spec, &mut Quiet, &AtomicBool::new(false))?;

    let check =
        TransferSpec { policy: out.clone(), terrain: None, goals: Goals::All, physics: PhysicsConfig::default() };
    let report = transfer(&check)?;
    write_transfer(&out.join("transfer"), &report, &terrain)?;
    print!("{}", transfer_table(&report));
    println!("transfer.json and transfer.png in {}", out.join("transfer").display());
    Ok(())
}
