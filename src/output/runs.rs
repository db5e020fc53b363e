//! A table over run folders (`marsnav report DIR…`): one row per run, each figure from its
//! `summary.json`, with the release and machine that produced it.

use std::fmt::Write as _;

use serde::{Deserialize, Serialize};

use super::seeds::SeedsSummary;
use super::summary::{Summary, TrainFigures};
use crate::agent::Algo;
use crate::train::EvalStats;
use crate::world::env::{EnvKind, EvalSet, ObsEncoding};

/// One run folder's figures, a single seed or the mean over several.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunRow {
    /// The folder, as given.
    pub run: String,
    /// The algorithm.
    pub algo: Algo,
    /// The observation (`None` for a summary written before it was recorded).
    pub obs: Option<ObsEncoding>,
    /// The terrain trained on, as given.
    pub terrain: String,
    /// Fields trained on (a pool's count, or 1).
    pub fields: usize,
    /// The world trained in.
    pub env: EnvKind,
    /// The fields and goals of its evaluations, when the summary says.
    pub eval_set: Option<EvalSet>,
    /// The seeds (one for a single run).
    pub seeds: Vec<u64>,
    /// Episodes planned per seed.
    pub episodes: u64,
    /// Training figures, mean over seeds.
    pub train: TrainFigures,
    /// The final greedy evaluation, mean over seeds.
    pub eval: EvalStats,
    /// The best evaluation (the policy in `policy-best/`), mean over seeds.
    pub best_eval: Option<EvalStats>,
    /// Wall-clock seconds of the whole run (all seeds).
    pub wall_s: f64,
    /// Whether any seed stopped early.
    pub interrupted: bool,
    /// The release that wrote the summary.
    pub release: String,
    /// The machine it ran on, when the summary says (summaries from before it was recorded do not).
    pub machine: Option<String>,
}

impl RunRow {
    /// The row of a single run's summary.
    pub fn of_summary(run: &str, s: &Summary) -> Self {
        Self {
            run: run.to_string(),
            algo: s.algo,
            obs: s.obs,
            terrain: s.terrain.clone(),
            fields: s.fields,
            env: s.env,
            eval_set: s.eval_set.clone(),
            seeds: vec![s.seed],
            episodes: s.episodes_planned,
            train: s.train,
            eval: s.eval,
            best_eval: s.best_eval.map(|b| b.stats),
            wall_s: s.wall_s,
            interrupted: s.interrupted,
            release: s.marsnav_version.clone(),
            machine: s.machine.clone(),
        }
    }

    /// The row of a multi-seed run's summary: the means over its seeds.
    pub fn of_seeds(run: &str, s: &SeedsSummary) -> Self {
        Self {
            run: run.to_string(),
            algo: s.algo,
            obs: s.obs,
            terrain: s.terrain.clone(),
            fields: s.fields,
            env: s.env,
            eval_set: s.eval_set.clone(),
            seeds: s.seeds.clone(),
            episodes: s.episodes_planned,
            train: s.train,
            eval: s.eval,
            best_eval: s.best_eval,
            wall_s: s.wall_s,
            interrupted: s.interrupted,
            release: s.marsnav_version.clone(),
            machine: s.per_seed.iter().find_map(|p| p.machine.clone()),
        }
    }
}

/// The rows as a Markdown table, followed by where they came from: the releases and machines the runs
/// name, and `command`, the command that made the table.
pub fn runs_markdown(rows: &[RunRow], command: &str) -> String {
    let pct = |v: f64| format!("{:.1} %", 100.0 * v);
    let mut s = String::from(
        "| run | algorithm | observation | terrain | fields | world | seeds | episodes | highest | average | collision / timeout at best | greedy success | evaluated on | SPL | best eval | wall time |\n\
         |---|---|---|---|---:|---|---:|---:|---:|---:|---:|---:|---|---:|---:|---:|\n",
    );
    for r in rows {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} / {} | {} | {} | {:.3} | {} | {:.0} s{} |",
            r.run,
            r.algo,
            r.obs.map_or("—", |o| o.name()),
            r.terrain,
            r.fields,
            r.env,
            r.seeds.len(),
            r.episodes,
            pct(r.train.highest_success_rate),
            pct(r.train.average_success_rate),
            pct(r.train.collision_rate_at_best),
            pct(r.train.timeout_rate_at_best),
            pct(r.eval.success_rate),
            r.eval_set.as_ref().map_or("every goal of the terrain".to_string(), EvalSet::describe),
            r.eval.spl,
            r.best_eval.map_or("—".to_string(), |b| pct(b.success_rate)),
            r.wall_s,
            if r.interrupted { " (interrupted)" } else { "" },
        );
    }
    let distinct = |f: fn(&RunRow) -> String| {
        let mut v: Vec<String> = rows.iter().map(f).collect();
        v.sort();
        v.dedup();
        v.join("; ")
    };
    let _ = writeln!(
        s,
        "\nmarsnav {}, on {}; made by `{command}`.",
        distinct(|r| r.release.clone()),
        distinct(|r| r.machine.clone().unwrap_or_else(|| "a machine the summary does not name".into())),
    );
    s
}

/// The rows as an aligned table for a terminal.
pub fn runs_table(rows: &[RunRow]) -> String {
    let pct = |v: f64| format!("{:.1} %", 100.0 * v);
    let head = [
        "run",
        "algorithm",
        "obs",
        "terrain",
        "world",
        "seeds",
        "episodes",
        "highest",
        "average",
        "greedy",
        "SPL",
        "wall",
    ];
    let cells: Vec<[String; 12]> = rows
        .iter()
        .map(|r| {
            [
                r.run.clone(),
                r.algo.to_string(),
                r.obs.map_or("—", |o| o.name()).to_string(),
                if r.fields > 1 { format!("{} ({} fields)", r.terrain, r.fields) } else { r.terrain.clone() },
                r.env.to_string(),
                r.seeds.len().to_string(),
                r.episodes.to_string(),
                pct(r.train.highest_success_rate),
                pct(r.train.average_success_rate),
                pct(r.eval.success_rate),
                format!("{:.3}", r.eval.spl),
                format!("{:.0} s", r.wall_s),
            ]
        })
        .collect();
    let width = |i: usize| cells.iter().map(|c| c[i].chars().count()).chain([head[i].len()]).max().unwrap_or(0);
    let widths: Vec<usize> = (0..head.len()).map(width).collect();
    let line = |c: &[String]| {
        let mut s = String::new();
        for (i, (v, w)) in c.iter().zip(&widths).enumerate() {
            // Names left, figures right.
            let _ = if i < 5 { write!(s, "{v:<w$}  ") } else { write!(s, "{v:>w$}  ") };
        }
        s.trim_end().to_string() + "\n"
    };
    let mut s = line(&head.map(String::from));
    for c in &cells {
        s.push_str(&line(c));
    }
    s
}
