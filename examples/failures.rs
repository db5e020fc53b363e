//! Evaluates a saved policy and draws the map with each goal's outcome: `S` start, `#` obstacle,
//! `o` success, `x` collision, `t` timeout.
//!
//! `cargo run --release --example failures -- runs/gdh-dqn-one-hot-paper-10x10-s0`

use marsnav::usecase::{EvalSpec, eval_policy, policy_terrain};
use marsnav::world::Cell;
use marsnav::world::env::Outcome;

fn main() -> Result<(), marsnav::Error> {
    let dir = std::env::args().nth(1).unwrap_or_else(|| "runs/gdh-dqn-one-hot-paper-10x10-s0".into());
    let dir = std::path::Path::new(&dir);
    let terrain = policy_terrain(dir)?;
    let (summary, report) = eval_policy(dir, &EvalSpec { terrain: Some(terrain.clone()), ..EvalSpec::default() })?;
    let g = &terrain.grid;
    for y in (0..g.height()).rev() {
        let row: String = (0..g.width())
            .map(|x| {
                let c = Cell::new(x, y);
                if c == terrain.start {
                    'S'
                } else if g.is_blocked(c) {
                    '#'
                } else {
                    match report.episodes.iter().find(|e| e.goal == c).map(|e| e.outcome) {
                        Some(Outcome::Success) => 'o',
                        Some(Outcome::Collision) => 'x',
                        Some(Outcome::Timeout) => 't',
                        None => ' ',
                    }
                }
            })
            .collect();
        println!("{row}");
    }
    println!("success {:.1} %, SPL {:.3}", 100.0 * summary.eval.success_rate, summary.eval.spl);
    Ok(())
}
