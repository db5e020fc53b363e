//! Several seeds in parallel, and a run stopped and resumed: what `marsnav train --seeds` and
//! `marsnav train --resume` do, through the library.
//!
//! `cargo run --release --example seeds_and_resume -- /tmp/marsnav-example`

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};

use marsnav::train::TrainConfig;
use marsnav::train::{Progress, Quiet, TrainObserver};
use marsnav::usecase::{RunSpec, resume_dir, train_seeds, train_to_dir};
use marsnav::world::terrain::Terrain;

/// Asks training to stop once `at` episodes are done, as Ctrl-C does.
struct StopAt<'a>(u64, &'a AtomicBool);

impl TrainObserver for StopAt<'_> {
    fn on_episode(&mut self, p: &Progress) {
        if p.episode == self.0 {
            self.1.store(true, Ordering::SeqCst);
        }
    }
}

fn main() -> anyhow::Result<()> {
    let root = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "runs/example".into()));
    let terrain = Terrain::bundled("paper-10x10")?;
    let config = TrainConfig { episodes: 3_000, ..TrainConfig::default() }.resolve()?;

    // Three seeds, two at a time; each into root/seeds/seed-S, the aggregate into root/seeds.
    let spec = RunSpec { terrain: terrain.clone(), config: config.clone(), out: root.join("seeds") };
    let quiet = |_: &RunSpec| -> Box<dyn TrainObserver + Send> { Box::new(Quiet) };
    let summary = train_seeds(&spec, &[0, 1, 2], 2, &quiet, &AtomicBool::new(false))?;
    print!("{}", marsnav::output::seeds_table(&summary));

    // A run stopped after 1,500 episodes, then resumed to the end.
    let spec = RunSpec { terrain, config, out: root.join("resumed") };
    let stop = AtomicBool::new(false);
    let (stopped, _) = train_to_dir(&spec, &mut StopAt(1_500, &stop), &stop)?;
    println!("stopped after {} episodes (interrupted: {})", stopped.episodes, stopped.interrupted);
    let (done, _) = resume_dir(&spec.out, None, &mut Quiet, &AtomicBool::new(false))?;
    println!(
        "resumed to {} episodes: greedy success {:.1} %, the same as seed 0 above",
        done.episodes,
        100.0 * done.eval.success_rate
    );
    Ok(())
}
