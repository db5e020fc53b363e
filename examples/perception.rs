//! Train a local GDH-DQN policy on a pool of generated fields, then evaluate it on fields it never saw,
//! beside D* Lite with the same sensor, and on fields of its pool, which the evaluation says it trained on: what `marsnav train --obs local` and `marsnav eval` over a field
//! set do, through the library (small fields, so that it runs in a minute or two).
//!
//! `cargo run --release --example perception`

use std::sync::atomic::AtomicBool;

use marsnav::agent::planner::Planner;
use marsnav::output::eval_figures;
use marsnav::train::{Algo, Quiet, TrainConfig};
use marsnav::usecase::{self, Agent, FieldSetSpec, RunSpec};
use marsnav::world::env::ObsEncoding;

fn main() -> anyhow::Result<()> {
    let mut cfg = TrainConfig::defaults_for(ObsEncoding::Local);
    cfg.algo = Algo::GdhDqn;
    cfg.episodes = 1_500;
    cfg.record.enabled = false;
    // A pool of 50 generated 12×12 gusev fields and 25 dense 16×16 jezero ones, a new one every 10
    // episodes: a local observation is the same on every size.
    cfg.pool.fields = vec!["gen:gusev:12x12:0-49".into(), "gen:jezero:16x16:0-24".into()];
    cfg.pool.episodes_per_field = 10;
    let first = usecase::field_set(&cfg.pool.fields, &cfg.physics.raster)?.fields.swap_remove(0);
    let out = std::env::temp_dir().join("marsnav-perception-example");
    let spec = RunSpec { terrain: first, config: cfg.resolve()?, out: out.clone() };
    let (summary, _) = usecase::train_to_dir(&spec, &mut Quiet, &AtomicBool::new(false))?;
    println!("trained {} episodes in {:.0} s into {}", summary.episodes, summary.wall_s, out.display());

    // Held out: ten fields of seeds the pool never had, and one field twice as large; then five of the
    // pool's own, which the evaluation names as trained on.
    for fields in ["gen:gusev:12x12:500-509", "gen:gusev:24x24:900", "gen:gusev:12x12:0-4"] {
        let set = FieldSetSpec {
            fields: usecase::field_set(&[fields.into()], &cfg.physics.raster)?.fields,
            ..Default::default()
        };
        for agent in [Agent::Policy(out.clone()), Agent::Planner(Planner::DstarLite, cfg.sensing)] {
            let (s, _) = usecase::eval_fields(&agent, &set)?;
            println!("{fields:<24} {:<10} {}", s.algo, eval_figures(&s.pooled));
            if let Some(note) = s.trained_on_note() {
                println!("{:<24} {note}", "");
            }
        }
    }
    Ok(())
}
