//! Evaluates a saved policy and draws the map with each goal's outcome: `S` start, `#` obstacle,
//! `o` success, `x` collision, `t` timeout. Given a second path, it records the failed episodes there
//! for the viewer (named goals, as `marsnav record --goal X,Y` takes them), refusing a file that exists.
//!
//! `cargo run --release --example failures -- runs/gdh-dqn-one-hot-paper-10x10-s0 [failures.rrd]`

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
    let failed: Vec<Cell> = report.episodes.iter().filter(|e| e.outcome != Outcome::Success).map(|e| e.goal).collect();
    if let (Some(file), false) = (std::env::args().nth(2), failed.is_empty()) {
        record_failures(dir, terrain, failed, std::path::Path::new(&file))?;
    }
    Ok(())
}

#[cfg(feature = "rerun")]
fn record_failures(
    dir: &std::path::Path,
    terrain: marsnav::world::terrain::Terrain,
    goals: Vec<Cell>,
    file: &std::path::Path,
) -> Result<(), marsnav::Error> {
    use marsnav::output::recording::{Layout, Viewer, open};
    use marsnav::usecase::{RecordSpec, record_policy};
    if file.exists() {
        return Err(marsnav::Error::Exists { path: file.into() });
    }
    let n = goals.len();
    let spec =
        RecordSpec { eval: EvalSpec { terrain: Some(terrain), ..EvalSpec::default() }, episodes: None, seed: 0, goals };
    let rec = open(file, &Viewer::None, Layout::Episodes)?;
    record_policy(dir, &spec, &rec)?;
    let _ = rec.flush_blocking();
    println!("{n} failed episodes recorded in {} (rerun {})", file.display(), file.display());
    Ok(())
}

#[cfg(not(feature = "rerun"))]
fn record_failures(
    _: &std::path::Path,
    _: marsnav::world::terrain::Terrain,
    _: Vec<Cell>,
    _: &std::path::Path,
) -> Result<(), marsnav::Error> {
    Err(marsnav::Error::Config("recording needs the rerun feature (the default build)".into()))
}
