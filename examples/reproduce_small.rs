//! The paper's Table 3 through the library, on a small budget: two seeds of 300 episodes per algorithm
//! and map, then our table beside the paper's (Markdown), as `marsnav reproduce --table 3` prints it.
//!
//! `cargo run --release --example reproduce_small -- /tmp/marsnav-table-3`

use std::sync::atomic::AtomicBool;

use marsnav::train::TrainConfig;
use marsnav::train::{Quiet, TrainObserver};
use marsnav::usecase::RunSpec;
use marsnav::usecase::{PaperTable, ReproduceSpec, reproduce};

fn main() -> anyhow::Result<()> {
    let out = std::env::args().nth(1).unwrap_or_else(|| "/tmp/marsnav-table-3".into());
    let spec = ReproduceSpec {
        table: PaperTable::Three,
        seeds: vec![0, 1],
        episodes: Some(300),
        jobs: 2,
        out: out.into(),
        config: TrainConfig { eval_every: 0, ..TrainConfig::default() },
        // Every map and algorithm of the table; `vec!["paper-10x10".into()]` would keep one map.
        maps: Vec::new(),
        algos: Vec::new(),
    };
    let quiet = |_: &RunSpec| -> Box<dyn TrainObserver + Send> { Box::new(Quiet) };
    let table = reproduce(&spec, &quiet, &AtomicBool::new(false))?;
    print!("{}", table.markdown());
    Ok(())
}
