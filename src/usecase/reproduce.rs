//! The paper's experiments on the reference maps, run again: what `marsnav reproduce` does.
//!
//! - **Table 2** (single goal): DQN-HER, DQN and DQN-SHAPE on the 10×10 and 20×20 maps.
//! - **Table 3** (multi-goal): GDH-DQN, H-DQN and DQN-HER on the 10×10, 20×20 and 20×30 maps.
//!
//! Every (algorithm, map) pair trains several seeds with the defaults of [`TrainConfig`] (all pairs'
//! seeds share one pool of parallel jobs) into `OUT/table-N/ALGO-MAP/`; the results are our table beside
//! the paper's numbers as Markdown (`table-N.md`) and JSON (`table-N.json`), and one comparison plot per
//! map (`table-N-MAP.png`: mean training success with its min–max band over seeds, above the mean steps).
//! In both tables every episode draws its goal among all reachable cells, as in training everywhere in
//! marsnav; "multi-goal" in the paper's Table 3 is the same task, solved by chaining subgoals.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::run::{RunSpec, check_run};
use super::seeds::{ObserverFactory, aggregate_seeds, seed_specs, train_jobs};
use crate::error::{Error, io_error};
use crate::output::{self, SeedsSummary, Series};
use crate::train::{Algo, TrainConfig};
use crate::world::terrain::Terrain;

/// The paper's figures for one (map, algorithm): fractions 0–1, `None` where the paper gives none.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PaperFigures {
    /// Highest training success (best window).
    pub highest: Option<f64>,
    /// Average training success over all episodes.
    pub average: Option<f64>,
}

/// One of the paper's tables.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum PaperTable {
    /// Table 2: single goal, the flat learners.
    Two,
    /// Table 3: multi-goal, the hierarchy against its baselines.
    Three,
}

impl std::str::FromStr for PaperTable {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self, Error> {
        match s {
            "2" => Ok(Self::Two),
            "3" => Ok(Self::Three),
            _ => Err(Error::Unknown { what: "table", given: s.into(), valid: "2, 3".into() }),
        }
    }
}

impl PaperTable {
    /// The table's number.
    pub fn number(self) -> u8 {
        match self {
            Self::Two => 2,
            Self::Three => 3,
        }
    }

    /// Its algorithms, in the paper's column order.
    pub fn algos(self) -> &'static [Algo] {
        match self {
            Self::Two => &[Algo::DqnHer, Algo::Dqn, Algo::DqnShape],
            Self::Three => &[Algo::GdhDqn, Algo::HDqn, Algo::DqnHer],
        }
    }

    /// Its maps (bundled terrain names).
    pub fn maps(self) -> &'static [&'static str] {
        match self {
            Self::Two => &["paper-10x10", "paper-20x20"],
            Self::Three => &["paper-10x10", "paper-20x20", "paper-20x30"],
        }
    }

    /// Training episodes per seed on `map` at the default budget, for `reproduce --table 3` with its
    /// default five seeds to finish within half an hour on two cores (the paper trains 100,000 episodes;
    /// longer budgets are `--episodes N`).
    pub fn default_episodes(self, map: &str) -> u64 {
        match map {
            "paper-10x10" => 2_000,
            _ => 3_000,
        }
    }

    /// The paper's figures for `algo` on `map`.
    pub fn paper(self, map: &str, algo: Algo) -> PaperFigures {
        let f = |highest: f64, average: Option<f64>| PaperFigures { highest: Some(highest), average };
        match (self, map, algo) {
            (Self::Two, "paper-10x10", Algo::DqnHer) => f(0.94, Some(0.755)),
            (Self::Two, "paper-10x10", Algo::Dqn) => f(0.77, Some(0.208)),
            (Self::Two, "paper-10x10", Algo::DqnShape) => f(0.88, Some(0.673)),
            (Self::Two, "paper-20x20", Algo::DqnHer) => f(0.81, Some(0.636)),
            (Self::Two, "paper-20x20", Algo::Dqn) => f(0.43, Some(0.126)),
            (Self::Two, "paper-20x20", Algo::DqnShape) => f(0.61, Some(0.367)),
            (Self::Three, "paper-10x10", Algo::GdhDqn) => f(1.00, None),
            (Self::Three, "paper-10x10", Algo::HDqn) => f(0.99, None),
            (Self::Three, "paper-10x10", Algo::DqnHer) => f(0.77, None),
            (Self::Three, "paper-20x20", Algo::GdhDqn) => f(0.93, None),
            (Self::Three, "paper-20x20", Algo::HDqn) => f(0.81, None),
            (Self::Three, "paper-20x20", Algo::DqnHer) => f(0.64, None),
            (Self::Three, "paper-20x30", Algo::GdhDqn) => f(0.93, None),
            (Self::Three, "paper-20x30", Algo::HDqn) => f(0.74, None),
            (Self::Three, "paper-20x30", Algo::DqnHer) => f(0.51, None),
            _ => PaperFigures { highest: None, average: None },
        }
    }

    /// What the paper says beyond the table itself.
    pub fn paper_note(self) -> &'static str {
        match self {
            Self::Two => "Paper: Table 2, 100,000 training episodes, highest and average training success.",
            Self::Three => {
                "Paper: Table 3 gives the highest training success; on the large maps it reports average success \
                 69 / 50 / 28 %, collision 2 / 10 / 20 % and timeout 5 / 16 / 29 % (GDH-DQN / H-DQN / DQN-HER), \
                 100,000 training episodes."
            }
        }
    }
}

/// What to run.
#[derive(Clone, Debug)]
pub struct ReproduceSpec {
    /// The table.
    pub table: PaperTable,
    /// Seeds per (algorithm, map).
    pub seeds: Vec<u64>,
    /// Episodes per seed on every map (`None`: [`PaperTable::default_episodes`]).
    pub episodes: Option<u64>,
    /// Training runs at once.
    pub jobs: usize,
    /// The output folder; results go into `OUT/table-N/`, the tables and plots into `OUT/`.
    pub out: PathBuf,
    /// The configuration every run starts from (its `algo`, `episodes` and `seed` are set per run).
    pub config: TrainConfig,
}

/// One row of a reproduced table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// Bundled terrain name.
    pub map: String,
    /// The algorithm.
    pub algo: Algo,
    /// Episodes per seed.
    pub episodes: u64,
    /// Our figures over the seeds (mean) and per seed.
    pub ours: SeedsSummary,
    /// The paper's.
    pub paper: PaperFigures,
}

/// A reproduced table: `table-N.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Reproduction {
    /// The table's number.
    pub table: u8,
    /// Seeds per row.
    pub seeds: Vec<u64>,
    /// Wall-clock seconds of the whole reproduction.
    pub wall_s: f64,
    /// Whether it was stopped early (rows then cover the seeds that ran).
    pub interrupted: bool,
    /// The rows, map by map in the table's algorithm order.
    pub rows: Vec<Row>,
    /// The paper's remarks beyond the table.
    pub paper_note: String,
    /// The release that ran it (absent in tables from before it was recorded).
    #[serde(default)]
    pub release: String,
    /// The machine it ran on ([`machine`](crate::output::machine); absent likewise).
    #[serde(default)]
    pub machine: String,
}

/// Runs the table's experiments as `spec` says and writes their results; returns the table.
pub fn reproduce(spec: &ReproduceSpec, observer: &ObserverFactory, stop: &AtomicBool) -> Result<Reproduction, Error> {
    if spec.seeds.is_empty() {
        return Err(Error::Config("at least one seed is needed".into()));
    }
    let started = Instant::now();
    let n = spec.table.number();
    let root = spec.out.join(format!("table-{n}"));
    let mut groups = Vec::new();
    let mut jobs = Vec::new();
    for &map in spec.table.maps() {
        let terrain = Terrain::bundled(map)?;
        for &algo in spec.table.algos() {
            let episodes = spec.episodes.unwrap_or_else(|| spec.table.default_episodes(map));
            let config = TrainConfig { algo, episodes, ..spec.config.clone() };
            let group = RunSpec { terrain: terrain.clone(), config, out: root.join(format!("{algo}-{map}")) };
            check_run(&group)?;
            let seeds = seed_specs(&group, &spec.seeds);
            groups.push((group, jobs.len()..jobs.len() + seeds.len()));
            jobs.extend(seeds);
        }
    }
    let mut results: Vec<_> = train_jobs(&jobs, spec.jobs, observer, stop).into_iter().map(Some).collect();
    let wall_s = started.elapsed().as_secs_f64();
    let mut rows = Vec::new();
    let mut curves = Vec::new();
    for (group, range) in groups {
        let mine: Vec<_> = results[range].iter_mut().map(|r| r.take().flatten()).collect();
        if mine.iter().all(Option::is_none) {
            continue; // stopped before this row began
        }
        let agg = aggregate_seeds(&group, mine, wall_s)?;
        let map = group.terrain.name.clone();
        rows.push(Row {
            paper: spec.table.paper(&map, group.config.algo),
            map,
            algo: group.config.algo,
            episodes: group.config.episodes,
            ours: agg.summary,
        });
        curves.push(agg.bands);
    }
    let interrupted = stop.load(std::sync::atomic::Ordering::SeqCst) || rows.iter().any(|r| r.ours.interrupted);
    let table = Reproduction {
        table: n,
        seeds: spec.seeds.clone(),
        wall_s,
        interrupted,
        rows,
        paper_note: spec.table.paper_note().to_string(),
        release: env!("CARGO_PKG_VERSION").to_string(),
        machine: output::machine(),
    };
    std::fs::create_dir_all(&spec.out).map_err(|e| io_error(&spec.out, e))?;
    output::write_json(&spec.out.join(format!("table-{n}.json")), &table)?;
    output::write_text(&spec.out.join(format!("table-{n}.md")), &table.markdown())?;
    for &map in spec.table.maps() {
        let series: Vec<Series> = (table.rows.iter().zip(&curves))
            .filter(|(r, _)| r.map == map)
            .map(|(r, bands)| Series { name: r.algo.name(), bands })
            .collect();
        if !series.is_empty() {
            let title = format!("Table {n}: {map}, {} seeds", table.seeds.len());
            output::plot_comparison(&plot_path(&spec.out, n, map), &title, &series)?;
        }
    }
    Ok(table)
}

/// Where the comparison plot of `map` goes.
fn plot_path(out: &Path, table: u8, map: &str) -> PathBuf {
    out.join(format!("table-{table}-{}.png", map.trim_start_matches("paper-")))
}

impl Reproduction {
    /// The table as Markdown: our figures (mean over seeds) beside the paper's.
    pub fn markdown(&self) -> String {
        let t = self;
        let pct = |v: f64| format!("{:.1} %", 100.0 * v);
        let paper = |v: Option<f64>| v.map_or("—".to_string(), |v| format!("{:.1} %", 100.0 * v));
        let mut s = String::new();
        let _ = writeln!(
            s,
            "Table {}: mean over {} seed(s) ({}), {:.0} s on {} with marsnav {}{}.\n",
            t.table,
            t.seeds.len(),
            t.seeds.iter().map(u64::to_string).collect::<Vec<_>>().join(", "),
            t.wall_s,
            if t.machine.is_empty() { "a machine the table does not name" } else { &t.machine },
            if t.release.is_empty() { "of an earlier release" } else { &t.release },
            if t.interrupted { ", interrupted" } else { "" }
        );
        let _ = writeln!(
            s,
            "| map | algorithm | episodes | highest | paper highest | average | paper average | collision at best | timeout at best | eval success | eval SPL |"
        );
        let _ = writeln!(s, "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
        for r in &t.rows {
            let (tr, ev) = (&r.ours.train, &r.ours.eval);
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {:.3} |",
                r.map.trim_start_matches("paper-"),
                r.algo,
                r.episodes,
                pct(tr.highest_success_rate),
                paper(r.paper.highest),
                pct(tr.average_success_rate),
                paper(r.paper.average),
                pct(tr.collision_rate_at_best),
                pct(tr.timeout_rate_at_best),
                pct(ev.success_rate),
                ev.spl
            );
        }
        let _ = writeln!(s, "\n{}", t.paper_note);
        s
    }
}
