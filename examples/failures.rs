//! Evaluates a saved policy and draws the map with each goal's outcome: `S` start, `#` obstacle,
//! `o` success, `x` collision, `t` timeout. Given a second path, it records the failed episodes there
//! for the viewer (named goals, as `marsnav record --goal X,Y` takes them), refusing a file that exists
//! or a name not ending in `.rrd`.
//!
//! `cargo run --release --example failures -- runs/gdh-dqn-one-hot-paper-10x10-s0 [failures.rrd]`

use marsnav::usecase::{EvalSpec, eval_policy, policy_terrain};
use marsnav::world::Cell;
use marsnav::world::env::Outcome;

fn main() -> anyhow::Result<()> {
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
    match std::env::args().nth(2) {
        Some(_) if failed.is_empty() => println!("no failed episode to record"),
        Some(file) => record_failures(dir, terrain, failed, std::path::Path::new(&file))?,
        None => {}
    }
    Ok(())
}

/// Records the episodes to `goals` into `file`, as `marsnav record --goal` does: the name is claimed
/// first (a `.rrd`, nothing there), and the file is written whole or not at all.
fn record_failures(
    dir: &std::path::Path,
    terrain: marsnav::world::terrain::Terrain,
    goals: Vec<Cell>,
    file: &std::path::Path,
) -> Result<(), marsnav::Error> {
    #[cfg(not(feature = "rerun"))]
    {
        let _ = (dir, terrain, goals, file);
        Err(marsnav::Error::Config("recording needs the rerun feature (the default build)".into()))
    }
    #[cfg(feature = "rerun")]
    {
        use marsnav::output::recording::{Layout, Viewer, open};
        use marsnav::output::{FileKind, claim_file};
        use marsnav::usecase::{RecordSpec, record_policy};
        claim_file(file, FileKind::Recording, false)?;
        let n = goals.len();
        let eval = EvalSpec { terrain: Some(terrain), ..EvalSpec::default() };
        let spec = RecordSpec { eval, episodes: None, seed: 0, goals };
        marsnav::durable::write_via(file, |at| {
            let rec = open(at, &Viewer::None, Layout::Episodes)?;
            record_policy(dir, &spec, &rec)?;
            let _ = rec.flush_blocking();
            Ok(())
        })?;
        println!("{n} failed episodes recorded in {} (rerun {})", file.display(), file.display());
        Ok(())
    }
}
