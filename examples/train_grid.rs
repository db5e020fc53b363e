//! Train DQN-HER on a bundled map with the library, evaluate it greedily and save the policy:
//! what `marsnav train` does, without the command line.
//!
//! `cargo run --release --example train_grid`

use std::sync::atomic::AtomicBool;

use marsnav::train::evaluate;
use marsnav::train::{Algo, TrainConfig};
use marsnav::train::{Progress, TrainObserver, train};
use marsnav::world::env::{Env, GridEnv};
use marsnav::world::terrain::Terrain;

/// Prints a line every 1,000 episodes.
struct Every1000;

impl TrainObserver for Every1000 {
    fn on_episode(&mut self, p: &Progress) {
        if p.episode.is_multiple_of(1000) {
            println!("episode {:>6}  window success {:5.1} %  ε {:.2}", p.episode, 100.0 * p.window_success, p.epsilon);
        }
    }
}

fn main() -> anyhow::Result<()> {
    let terrain = Terrain::bundled("paper-10x10")?;
    let mut cfg = TrainConfig { algo: Algo::DqnHer, episodes: 8_000, seed: 0, ..TrainConfig::default() };
    cfg.set("her.strategy=future")?; // any setting by its dotted name, as `--set` does
    let mut env = GridEnv::new(terrain, cfg.seed)?.with_encoding(cfg.obs);
    let run = train(&mut env, &cfg, &mut Every1000, &AtomicBool::new(false))?;

    // The returned networks make a greedy policy for any env of the same map.
    let mut policy = run.policy(env.task().terrain.grid.len());
    let report = evaluate(&mut env, policy.as_mut(), None)?;
    let s = report.stats;
    println!(
        "{} episodes, {} env steps in {:.1} s; greedy success {:.1} % over {} goals, SPL {:.3}",
        run.episodes,
        run.env_steps,
        run.wall_s,
        100.0 * s.success_rate,
        s.goals,
        s.spl
    );
    let worst = report.episodes.iter().filter(|e| e.outcome != marsnav::world::env::Outcome::Success).count();
    println!(
        "{worst} goal(s) missed; the map is {}×{}",
        env.task().terrain.grid.width(),
        env.task().terrain.grid.height()
    );

    // The run also keeps its best evaluation's networks (`policy-best/` in a run folder).
    if let Some(best) = &run.best {
        let mut policy = run.best_policy(env.task().terrain.grid.len());
        let again = evaluate(&mut env, policy.as_mut(), None)?.stats;
        println!(
            "best evaluation at episode {}: greedy success {:.1} % (evaluated again: {:.1} %)",
            best.episode,
            100.0 * best.stats.success_rate,
            100.0 * again.success_rate
        );
    }
    Ok(())
}
