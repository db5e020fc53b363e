//! GDH-DQN with far subgoals (`configs/far-subgoals.toml`): train it on a small mixed pool, follow one
//! greedy episode on a field ten times larger and print each subgoal its high level chose, the far ones
//! (blocks of the coarse rings beyond the window) marked, then evaluate it beside D* Lite there, with
//! how often each one's moves keep to the belief's shortest ways (D* Lite's always do), and once more with
//! the belief planner's moves in place of those that leave its way: what the far level is worth.
//!
//! `cargo run --release --example far_subgoals [-- EPISODES]` (1,500 by default: a few minutes; the
//! recipe's 4,000 on the full pools give the figures of docs/suite.md)

use std::sync::atomic::AtomicBool;

use marsnav::agent::Checkpoint;
use marsnav::agent::planner::Planner;
use marsnav::output::{agreement_figures, detour_figures, eval_figures, teacher_moves_note};
use marsnav::train::{Quiet, TrainConfig};
use marsnav::usecase::{self, Agent, FieldSetSpec, RunSpec};
use marsnav::world::env::{Env, ResetOptions};

fn main() -> anyhow::Result<()> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/configs/far-subgoals.toml");
    let text = std::fs::read_to_string(path).map_err(|e| marsnav::Error::Config(format!("{path}: {e}")))?;
    let mut cfg = TrainConfig::from_toml(&text, path)?;
    cfg.episodes = std::env::args().nth(1).map_or(Ok(1_500), |n| n.parse()).expect("a number of episodes");
    cfg.record.enabled = false;
    cfg.pool.fields = vec!["gen:gusev:30x30:0-49".into(), "gen:jezero:30x30:0-24".into()];
    cfg.pool.episodes_per_field = 20;
    let first = usecase::field_set(&cfg.pool.fields, &cfg.physics.raster)?.fields.swap_remove(0);
    let out = std::env::temp_dir().join("marsnav-far-subgoals-example");
    let spec = RunSpec { terrain: first, config: cfg.resolve()?, out: out.clone() };
    let (summary, _) = usecase::train_to_dir(&spec, &mut Quiet, &AtomicBool::new(false))?;
    println!("trained {} episodes in {:.0} s into {}", summary.episodes, summary.wall_s, out.display());

    // One greedy episode on a 100×100 field the pool never had, to a goal 100 moves away (the step
    // limit is 200).
    let big = "gen:gusev:100x100:4000";
    let terrain = usecase::field_set(&[big.into()], &cfg.physics.raster)?.fields.swap_remove(0);
    let saved = Checkpoint::load(&out)?;
    let mut env = usecase::grid_env(terrain.clone(), saved.meta.obs, &saved.meta.sensing(), 0)?;
    let task = env.task().clone();
    let goal = *task.goals.iter().min_by_key(|&&g| task.shortest_path(g).unwrap_or(0).abs_diff(100)).expect("a goal");
    let mut policy = saved.policy(task.terrain.grid.len());
    let mut obs = env.reset(ResetOptions::goal(goal))?;
    policy.reset();
    println!("{big}: from {} to {goal} ({} moves at best)", obs.agent, task.shortest_path(goal).unwrap_or(0));
    let (window, mut last) = (cfg.sensing.window, None);
    loop {
        let action = policy.act(&env, &obs);
        if let Some(&(_, subgoal)) = policy.subgoals().last()
            && last != Some(subgoal)
        {
            let far = if subgoal.chebyshev(obs.agent) > window { "far subgoal" } else { "subgoal" };
            println!("  at {} {far} {subgoal}, {} cells away", obs.agent, obs.agent.manhattan(subgoal));
            last = Some(subgoal);
        }
        let step = env.step(action);
        obs = step.obs;
        if let Some(outcome) = step.outcome() {
            println!("  {outcome:?} after {} moves", step.info.steps);
            break;
        }
    }

    let set = FieldSetSpec { fields: vec![terrain], goals: Some(100), agreement: true, ..Default::default() };
    for agent in [Agent::Policy(out.clone()), Agent::Planner(Planner::DstarLite, cfg.sensing)] {
        let (s, _) = usecase::eval_fields(&agent, &set)?;
        println!("{big} {:<10} {}", s.algo, eval_figures(&s.pooled));
        // Where the way round is longer than the window shows, a learned policy falls behind first.
        println!("  {}", detour_figures(&s.by_detour));
        if let Some(a) = &s.agreement {
            println!("  {}", agreement_figures(a));
        }
        if let Some(g) = s.subgoals {
            println!(
                "  level 1: {:.1} subgoals an episode, {:.0} % reached, {:.0} % interrupted; {:.0} % far, {:.0} % \
                 of those reached; {:.0} % of the missed given up back on a cell already stood on",
                g.per_episode,
                100.0 * g.reached,
                100.0 * g.interrupted,
                100.0 * g.far,
                100.0 * g.far_reached,
                100.0 * g.missed_on_return
            );
        }
    }
    // What the far level is worth when every move keeps to the belief's way (a diagnostic: the belief
    // planner's moves in place of the policy's where they part, so not the policy's figures).
    let taught = FieldSetSpec { teacher_moves: true, agreement: false, ..set };
    let (s, _) = usecase::eval_fields(&Agent::Policy(out.clone()), &taught)?;
    println!("{big} {:<10} {} with the belief planner's moves", s.algo, eval_figures(&s.pooled));
    if let Some(m) = &s.teacher_moves {
        println!("  {}", teacher_moves_note(m));
    }
    Ok(())
}
