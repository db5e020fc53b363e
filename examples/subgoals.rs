//! Trains GDH-DQN on the 10×10 map through the library, then follows one greedy episode towards the
//! farthest goal and prints the subgoals the high level chose on the way (and the goals it handed down
//! to the low level unchanged, in the adaptive mode).
//!
//! `cargo run --release --example subgoals [-- LEVELS]` (`auto` by default, or a number of levels)

use std::sync::atomic::AtomicBool;

use marsnav::agent::Policy;
use marsnav::agent::hierarchy::HierPolicy;
use marsnav::train::{Algo, TrainConfig};
use marsnav::train::{Quiet, train};
use marsnav::world::env::{Env, GridEnv, ResetOptions};
use marsnav::world::terrain::Terrain;

fn main() -> anyhow::Result<()> {
    let mut cfg = TrainConfig { algo: Algo::GdhDqn, episodes: 5_000, ..TrainConfig::default() };
    cfg.hier.levels = std::env::args().nth(1).as_deref().unwrap_or("auto").parse()?;
    let mut env = GridEnv::new(Terrain::bundled("paper-10x10")?, cfg.seed)?.with_encoding(cfg.obs);
    let run = train(&mut env, &cfg, &mut Quiet, &AtomicBool::new(false))?;
    println!(
        "{} levels, {} episodes in {:.1} s: greedy success {:.1} % over {} goals",
        run.spec.levels,
        run.episodes,
        run.wall_s,
        100.0 * run.final_eval.stats.success_rate,
        run.final_eval.stats.goals
    );
    if run.spec.levels < 2 {
        return Ok(());
    }

    // The farthest goal from the start, and the greedy hierarchy's way there.
    let task = env.task().clone();
    let goal = *task.goals.iter().max_by_key(|&&g| task.shortest_path(g)).expect("a goal");
    let nets = std::iter::once(run.net.clone()).chain(run.high.iter().cloned()).collect();
    let mut policy = HierPolicy::new(run.spec.clone(), nets, task.terrain.grid.len());
    let mut obs = env.reset(ResetOptions::goal(goal))?;
    policy.reset();
    println!("from {} to {goal} ({} moves at best):", obs.agent, task.shortest_path(goal).unwrap_or(0));
    let mut last = None;
    loop {
        let action = policy.act(&env, &obs);
        let frame = *policy.frames().last().expect("an option under way");
        if last != Some((frame.start, frame.subgoal)) {
            let how = if frame.handed_down { "goal handed down" } else { "subgoal" };
            println!(
                "  at {} level {} gives level {}: {how} {}",
                frame.start,
                frame.level,
                frame.level - 1,
                frame.subgoal
            );
            last = Some((frame.start, frame.subgoal));
        }
        let step = env.step(action);
        obs = step.obs;
        if let Some(outcome) = step.outcome() {
            println!("  {outcome:?} after {} moves", step.info.steps);
            return Ok(());
        }
    }
}
