//! The grid-to-physics transfer check: one policy, evaluated greedily in the grid world and in the
//! physics world on the same terrain and the same goals, side by side.
//!
//! [`transfer`] runs both evaluations and compares them episode by episode: `agreement` is the fraction
//! of goals whose outcome (success, collision, timeout) is the same in both worlds, and the goals where
//! one world succeeds and the other does not are listed both ways. [`write_transfer`] writes
//! `transfer.json` (objects `grid` and `physics` with the fields of `eval` in `summary.json`, and
//! `agreement`) and `transfer.png`, a map of where the worlds agree and where they do not.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::eval::{EvalSpec, load_for};
use super::held_out::{TrainingFields, trained_on_note};
use crate::agent::Algo;
use crate::error::{Error, io_error};
use crate::output::{plot_transfer, write_json};
use crate::train::{EnvKind, EpisodeResult, EvalStats, evaluate};
use crate::world::Cell;
use crate::world::env::Outcome;
use crate::world::env::draw_goals;
use crate::world::physics::PhysicsConfig;
use crate::world::terrain::Terrain;

/// Which goals the check runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Goals {
    /// Every reachable goal once.
    All,
    /// `n` goals: the goal set shuffled by `seed`, repeated as often as `n` needs.
    Sample {
        /// Episodes.
        n: usize,
        /// Seed of the shuffle.
        seed: u64,
    },
}

/// What [`transfer`] needs.
#[derive(Clone, Debug)]
pub struct TransferSpec {
    /// The policy folder.
    pub policy: PathBuf,
    /// The terrain (by default the policy's own).
    pub terrain: Option<Terrain>,
    /// Which goals.
    pub goals: Goals,
    /// The physics world's settings.
    pub physics: PhysicsConfig,
}

/// One goal in both worlds.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TransferEpisode {
    /// The goal.
    pub goal: Cell,
    /// Moves along a shortest path.
    pub shortest: u32,
    /// Moves of the straight way, the Manhattan distance from the start (0 in reports written before
    /// it was recorded).
    #[serde(default)]
    pub straight: u32,
    /// How it ended on the grid, and its moves.
    pub grid: Outcome,
    /// Moves taken on the grid.
    pub grid_steps: u32,
    /// How it ended in physics.
    pub physics: Outcome,
    /// Moves taken in physics.
    pub physics_steps: u32,
}

/// The transfer check's results (`transfer.json`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TransferReport {
    /// The policy folder.
    pub policy: PathBuf,
    /// The algorithm that trained it.
    pub algo: Algo,
    /// The terrain.
    pub terrain: String,
    /// The grid world's figures.
    pub grid: EvalStats,
    /// The physics world's figures.
    pub physics: EvalStats,
    /// Fraction of episodes with the same outcome in both worlds.
    pub agreement: f64,
    /// Goals where physics fails and the grid succeeds.
    pub physics_only_failures: Vec<Cell>,
    /// Goals where the grid fails and physics succeeds.
    pub grid_only_failures: Vec<Cell>,
    /// Every episode.
    pub episodes: Vec<TransferEpisode>,
    /// Whether the policy trained on this field ([`TrainingFields`]): the figures are then not held out.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub trained_on: bool,
}

impl TransferReport {
    /// Success in physics minus success on the grid, in percentage points.
    pub fn gap_pp(&self) -> f64 {
        100.0 * (self.physics.success_rate - self.grid.success_rate)
    }
}

/// Evaluates the policy of `spec` in both worlds on the same goals.
pub fn transfer(spec: &TransferSpec) -> Result<TransferReport, Error> {
    let eval = |env| EvalSpec { terrain: spec.terrain.clone(), env, physics: spec.physics };
    let (ckpt, mut grid) = load_for(&spec.policy, &eval(EnvKind::Grid))?;
    let (_, mut physics) = load_for(&spec.policy, &eval(EnvKind::Physics))?;
    let goals = match spec.goals {
        Goals::All => grid.task().goals.clone(),
        Goals::Sample { n, seed } => draw_goals(&grid.task().goals, Some(n), seed)?,
    };
    let cells = grid.task().terrain.grid.len();
    let g = evaluate(&mut *grid, ckpt.policy(cells).as_mut(), Some(&goals))?;
    let p = evaluate(&mut *physics, ckpt.policy(cells).as_mut(), Some(&goals))?;
    let episodes: Vec<TransferEpisode> = g
        .episodes
        .iter()
        .zip(&p.episodes)
        .map(|(a, b): (&EpisodeResult, &EpisodeResult)| TransferEpisode {
            goal: a.goal,
            shortest: a.shortest,
            straight: a.straight,
            grid: a.outcome,
            grid_steps: a.steps,
            physics: b.outcome,
            physics_steps: b.steps,
        })
        .collect();
    let n = episodes.len().max(1) as f64;
    let only = |fails: fn(&TransferEpisode) -> bool| episodes.iter().filter(|e| fails(e)).map(|e| e.goal).collect();
    let terrain = grid.task().terrain.name.clone();
    Ok(TransferReport {
        policy: spec.policy.clone(),
        algo: ckpt.meta.algo,
        trained_on: TrainingFields::of(&ckpt.meta.terrain).contains(&terrain),
        terrain,
        grid: g.stats,
        physics: p.stats,
        agreement: episodes.iter().filter(|e| e.grid == e.physics).count() as f64 / n,
        physics_only_failures: only(|e| e.grid == Outcome::Success && e.physics != Outcome::Success),
        grid_only_failures: only(|e| e.physics == Outcome::Success && e.grid != Outcome::Success),
        episodes,
    })
}

/// The transfer check over a set of fields: each field's report, and the figures of every episode of
/// every field pooled.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TransferSetReport {
    /// The policy folder.
    pub policy: PathBuf,
    /// The algorithm that trained it.
    pub algo: Algo,
    /// The grid world's figures over all fields.
    pub grid: EvalStats,
    /// The physics world's figures over all fields.
    pub physics: EvalStats,
    /// Fraction of all episodes with the same outcome in both worlds.
    pub agreement: f64,
    /// Each field's report, in order.
    pub fields: Vec<TransferReport>,
    /// The fields the policy trained on, in order: its figures over them are not held out.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub trained_on: Vec<String>,
}

impl TransferSetReport {
    /// Success in physics minus success on the grid over all fields, in percentage points.
    pub fn gap_pp(&self) -> f64 {
        100.0 * (self.physics.success_rate - self.grid.success_rate)
    }
}

/// [`transfer`] on each of `fields` (the goals of `spec.goals` drawn on each), pooled.
pub fn transfer_fields(spec: &TransferSpec, fields: &[Terrain]) -> Result<TransferSetReport, Error> {
    if fields.is_empty() {
        return Err(Error::Config("the field set is empty: name at least one terrain".into()));
    }
    let reports = fields
        .iter()
        .map(|t| transfer(&TransferSpec { terrain: Some(t.clone()), ..spec.clone() }))
        .collect::<Result<Vec<_>, _>>()?;
    let result = |e: &TransferEpisode, physics: bool| EpisodeResult {
        goal: e.goal,
        outcome: if physics { e.physics } else { e.grid },
        steps: if physics { e.physics_steps } else { e.grid_steps },
        shortest: e.shortest,
        straight: e.straight,
        subgoals: Default::default(),
    };
    let all: Vec<&TransferEpisode> = reports.iter().flat_map(|r| &r.episodes).collect();
    let of = |physics| EvalStats::of(&all.iter().map(|e| result(e, physics)).collect::<Vec<_>>());
    let agreement = all.iter().filter(|e| e.grid == e.physics).count() as f64 / all.len().max(1) as f64;
    Ok(TransferSetReport {
        policy: spec.policy.clone(),
        algo: reports[0].algo,
        grid: of(false),
        physics: of(true),
        agreement,
        trained_on: reports.iter().filter(|r| r.trained_on).map(|r| r.terrain.clone()).collect(),
        fields: reports,
    })
}

/// Records the episodes where the worlds disagree into `rec`, in both worlds (`world/grid/…` and
/// `world/physics/…` on the `eval_episode` timeline; the same number is the same goal).
#[cfg(feature = "rerun")]
pub fn record_disagreements(
    spec: &TransferSpec,
    report: &TransferReport,
    rec: &re_sdk::RecordingStream,
) -> Result<usize, Error> {
    use crate::output::recording::{EpisodeLogger, log_terrain};
    let goals: Vec<Cell> = report.episodes.iter().filter(|e| e.grid != e.physics).map(|e| e.goal).collect();
    let eval = |env| EvalSpec { terrain: spec.terrain.clone(), env, physics: spec.physics };
    let (ckpt, mut grid) = load_for(&spec.policy, &eval(EnvKind::Grid))?;
    let (_, mut physics) = load_for(&spec.policy, &eval(EnvKind::Physics))?;
    let terrain = grid.task().terrain.clone();
    log_terrain(rec, &terrain, spec.physics.raster.hazard_height)?;
    if goals.is_empty() {
        return Ok(0);
    }
    let cells = terrain.grid.len();
    for (env, prefix) in [(&mut grid, "grid"), (&mut physics, "physics")] {
        let mut logger = EpisodeLogger::new(rec.clone(), prefix, terrain.cell_size, spec.physics.rover).numbered();
        crate::train::evaluate_with(&mut **env, ckpt.policy(cells).as_mut(), Some(&goals), Some(&mut logger))?;
    }
    Ok(goals.len())
}

/// Writes `transfer.json` and `transfer.png` (on `terrain`) into `out`.
pub fn write_transfer(out: &Path, report: &TransferReport, terrain: &Terrain) -> Result<(), Error> {
    std::fs::create_dir_all(out).map_err(|e| io_error(out, e))?;
    write_json(&out.join("transfer.json"), report)?;
    let title = format!("{} on {}: grid vs physics", report.algo, report.terrain);
    let outcomes: Vec<_> = report.episodes.iter().map(|e| (e.goal, e.grid, e.physics)).collect();
    plot_transfer(&out.join("transfer.png"), &title, terrain, &outcomes)
}

/// Writes the set's `transfer.json` into `out`, and each field's report and map into `out/FIELD/`.
pub fn write_transfer_set(out: &Path, report: &TransferSetReport, fields: &[Terrain]) -> Result<(), Error> {
    std::fs::create_dir_all(out).map_err(|e| io_error(out, e))?;
    write_json(&out.join("transfer.json"), report)?;
    for (r, t) in report.fields.iter().zip(fields) {
        write_transfer(&out.join(&t.name), r, t)?;
    }
    Ok(())
}

/// The transfer check over a field set, for people: one line per field, then the pooled figures.
pub fn transfer_set_table(r: &TransferSetReport) -> String {
    let line = |name: &str, g: &EvalStats, p: &EvalStats, agreement: f64| {
        format!(
            "  {name:<22}{:>6}{:>10.1} %{:>10.1} %{:>9.1} pp{:>11.1} %\n",
            g.goals,
            100.0 * g.success_rate,
            100.0 * p.success_rate,
            100.0 * (p.success_rate - g.success_rate),
            100.0 * agreement
        )
    };
    let mut t = format!("{} policy over {} fields, grid vs physics\n", r.algo, r.fields.len());
    t.push_str(&format!(
        "  {:<22}{:>6}{:>12}{:>12}{:>12}{:>13}\n",
        "field", "goals", "grid", "physics", "gap", "agreement"
    ));
    for f in &r.fields {
        t.push_str(&line(&f.terrain, &f.grid, &f.physics, f.agreement));
    }
    t.push_str(&line("pooled", &r.grid, &r.physics, r.agreement));
    if let Some(note) = trained_on_note(&r.trained_on, r.fields.len()) {
        t.push_str(&format!("  {note}\n"));
    }
    t
}

/// The transfer check side by side, for people.
pub fn transfer_table(r: &TransferReport) -> String {
    let pct = |v: f64| format!("{:6.1} %", 100.0 * v);
    let mut t = format!("{} policy on {}: {} episodes per world\n", r.algo, r.terrain, r.grid.goals);
    t.push_str(&format!(
        "  {:<10}{:>10}{:>10}{:>10}{:>12}{:>8}\n",
        "world", "success", "collision", "timeout", "mean steps", "SPL"
    ));
    for (name, e) in [("grid", &r.grid), ("physics", &r.physics)] {
        t.push_str(&format!(
            "  {:<10}{:>10}{:>10}{:>10}{:>12.1}{:>8.3}\n",
            name,
            pct(e.success_rate),
            pct(e.collision_rate),
            pct(e.timeout_rate),
            e.mean_steps,
            e.spl
        ));
    }
    t.push_str(&format!(
        "  agreement {:.1} %, transfer gap {:+.1} pp; physics fails where the grid succeeds on {} goal(s), the reverse on {}\n",
        100.0 * r.agreement,
        r.gap_pp(),
        r.physics_only_failures.len(),
        r.grid_only_failures.len()
    ));
    if r.trained_on {
        t.push_str(&format!("  {}\n", trained_on_note(std::slice::from_ref(&r.terrain), 1).expect("one field")));
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    fn field(name: &str, grid: f64, physics: f64, trained_on: bool) -> TransferReport {
        let stats = |success_rate| EvalStats { success_rate, goals: 10, ..EvalStats::default() };
        TransferReport {
            policy: "run".into(),
            algo: Algo::GdhDqn,
            terrain: name.into(),
            grid: stats(grid),
            physics: stats(physics),
            agreement: 0.9,
            physics_only_failures: Vec::new(),
            grid_only_failures: Vec::new(),
            episodes: Vec::new(),
            trained_on,
        }
    }

    #[test]
    fn the_set_table_gives_each_field_the_pool_and_the_fields_trained_on() {
        let fields = vec![field("gusev-30x30-s3", 1.0, 0.9, true), field("gusev-30x30-s2000", 0.8, 0.8, false)];
        let stats = |success_rate| EvalStats { success_rate, goals: 20, ..EvalStats::default() };
        let report = TransferSetReport {
            policy: "run".into(),
            algo: Algo::GdhDqn,
            grid: stats(0.9),
            physics: stats(0.85),
            agreement: 0.9,
            trained_on: vec!["gusev-30x30-s3".into()],
            fields,
        };
        let t = transfer_set_table(&report);
        assert!(t.starts_with("gdh-dqn policy over 2 fields, grid vs physics\n"), "{t}");
        assert!(t.contains("  gusev-30x30-s3            10     100.0 %      90.0 %    -10.0 pp       90.0 %\n"), "{t}");
        assert!(t.contains("  pooled                    20      90.0 %      85.0 %     -5.0 pp       90.0 %\n"), "{t}");
        assert!(t.ends_with("  not held out: 1 of 2 fields is one the policy trained on (gusev-30x30-s3)\n"), "{t}");
        assert!(!transfer_set_table(&TransferSetReport { trained_on: vec![], ..report }).contains("held out"));
        assert!(transfer_table(&field("f", 1.0, 1.0, true)).contains("not held out: the field is one"));
        assert!(!transfer_table(&field("f", 1.0, 1.0, false)).contains("held out"));
    }
}
