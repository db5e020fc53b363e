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
use super::seeds::{ObserverFactory, SeedRun, aggregate_seeds, continue_run, run_jobs, seed_specs};
use crate::error::{Error, io_error};
use crate::names::named;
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

named! {
    /// One of the paper's tables, by its number.
    pub enum PaperTable ("table") {
        /// Table 2: single goal, the flat learners.
        Two = "2",
        /// Table 3: multi-goal, the hierarchy against its baselines.
        Three = "3",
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
    /// Only these of the table's maps (empty: all), in the table's order.
    pub maps: Vec<String>,
    /// Only these of the table's algorithms (empty: all), in the table's order.
    pub algos: Vec<Algo>,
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
    /// The settings that set this row's runs apart beyond map, algorithm and episodes (a sweep's
    /// `key=value` assignments; empty for `marsnav reproduce`).
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub settings: String,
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
    for m in &spec.maps {
        if !spec.table.maps().contains(&m.as_str()) {
            return Err(Error::Unknown {
                what: "map of this table",
                given: m.clone(),
                valid: spec.table.maps().join(", "),
            });
        }
    }
    for a in &spec.algos {
        if !spec.table.algos().contains(a) {
            let valid: Vec<&str> = spec.table.algos().iter().map(|a| a.name()).collect();
            return Err(Error::Unknown {
                what: "algorithm of this table",
                given: a.name().into(),
                valid: valid.join(", "),
            });
        }
    }
    let mut groups = Vec::new();
    let mut jobs = Vec::new();
    let maps = spec.table.maps().iter().filter(|m| spec.maps.is_empty() || spec.maps.iter().any(|x| x == *m));
    for &map in maps {
        let terrain = Terrain::bundled(map)?;
        for &algo in spec.table.algos().iter().filter(|a| spec.algos.is_empty() || spec.algos.contains(a)) {
            let episodes = spec.episodes.unwrap_or_else(|| spec.table.default_episodes(map));
            let config = TrainConfig { algo, episodes, ..spec.config.clone() }.resolve()?;
            let group = RunSpec { terrain: terrain.clone(), config, out: root.join(format!("{algo}-{map}")) };
            check_run(&group)?;
            let seeds = seed_specs(&group, &spec.seeds);
            groups.push((group, jobs.len()..jobs.len() + seeds.len()));
            jobs.extend(seeds);
        }
    }
    // A rerun keeps the runs that ended and continues those that did not (continue_run).
    let results = run_jobs(jobs.len(), spec.jobs, stop, |i| continue_run(&jobs[i], observer(&jobs[i]).as_mut(), stop));
    let mut results: Vec<_> = results.into_iter().map(Some).collect();
    let wall_s = started.elapsed().as_secs_f64();
    let mut rows = Vec::new();
    for (group, range) in groups {
        let mine: Vec<_> = results[range].iter_mut().map(|r| r.take().flatten()).collect();
        if mine.iter().all(Option::is_none) {
            continue; // stopped before this row began
        }
        let agg = aggregate_seeds(&group, &spec.seeds, mine, wall_s)?;
        rows.push((row(spec.table, &group, agg.summary, String::new()), agg.bands));
    }
    let stopped = stop.load(std::sync::atomic::Ordering::SeqCst);
    write_table(spec.table, &spec.seeds, wall_s, stopped, rows, &spec.out)
}

/// The row of `group`'s runs, beside the paper's figures for its map and algorithm.
fn row(table: PaperTable, group: &RunSpec, ours: SeedsSummary, settings: String) -> Row {
    let map = group.terrain.name.clone();
    Row {
        paper: table.paper(&map, group.config.algo),
        map,
        algo: group.config.algo,
        episodes: group.config.episodes,
        ours,
        settings,
    }
}

/// The table of `rows` (each with its curve over seeds): `table-N.json`, `table-N.md` and one comparison
/// plot per map in `out`.
fn write_table(
    table: PaperTable,
    seeds: &[u64],
    wall_s: f64,
    stopped: bool,
    rows: Vec<(Row, Vec<output::WindowBand>)>,
    out: &Path,
) -> Result<Reproduction, Error> {
    let n = table.number();
    let interrupted = stopped || rows.iter().any(|(r, _)| r.ours.interrupted);
    let (rows, curves): (Vec<Row>, Vec<_>) = rows.into_iter().unzip();
    let result = Reproduction {
        table: n,
        seeds: seeds.to_vec(),
        wall_s,
        interrupted,
        rows,
        paper_note: table.paper_note().to_string(),
        release: env!("CARGO_PKG_VERSION").to_string(),
        machine: output::machine(),
    };
    std::fs::create_dir_all(out).map_err(|e| io_error(out, e))?;
    output::write_json(&out.join(format!("table-{n}.json")), &result)?;
    output::write_text(&out.join(format!("table-{n}.md")), &result.markdown())?;
    let mut maps: Vec<&str> = Vec::new();
    for r in &result.rows {
        if !maps.contains(&r.map.as_str()) {
            maps.push(&r.map);
        }
    }
    let labels: Vec<String> = result.rows.iter().map(Row::label).collect();
    for map in maps {
        let series: Vec<Series> = (result.rows.iter().zip(&curves).zip(&labels))
            .filter(|((r, _), _)| r.map == map)
            .map(|((_, bands), name)| Series { name, bands })
            .collect();
        let title = format!("Table {n}: {map}, {} seeds", result.seeds.len());
        output::plot_comparison(&plot_path(out, n, map), &title, &series)?;
    }
    Ok(result)
}

/// One row's runs on disk: a folder of `seed-S/` run folders, each as [`train_to_dir`](super::train_to_dir)
/// wrote it (what `marsnav reproduce` and a sweep lay out).
#[derive(Clone, Debug, PartialEq)]
pub struct RowRuns {
    /// The folder.
    pub dir: PathBuf,
    /// What sets the row apart beyond map, algorithm and episodes ([`Row::settings`]).
    pub settings: String,
}

/// The table of runs already trained, as [`reproduce`] tabulates its own: every group's `seed-S/`
/// folders read back, their aggregate written into the group's folder, the table into `out`. `wall_s`
/// is the wall time of the whole (the table's header).
pub fn tabulate(table: PaperTable, groups: &[RowRuns], out: &Path, wall_s: f64) -> Result<Reproduction, Error> {
    let mut rows = Vec::new();
    let mut all_seeds: Vec<u64> = Vec::new();
    for g in groups {
        let runs = read_seed_runs(&g.dir)?;
        let (first_dir, first) = runs.first().expect("read_seed_runs finds at least one");
        let config = TrainConfig::from_file(&first_dir.join("config.toml"))?;
        let terrain = super::run::read_terrain(first_dir, first.terrain.clone())?;
        let seeds: Vec<u64> = runs.iter().map(|(_, s)| s.seed).collect();
        if all_seeds.is_empty() {
            all_seeds = seeds;
        } else if all_seeds != seeds {
            return Err(Error::Config(format!(
                "{}: the rows of one table need the same seeds; this one has {seeds:?}, the first {all_seeds:?}",
                g.dir.display()
            )));
        }
        let group = RunSpec { terrain, config: TrainConfig { seed: 0, ..config }.resolve()?, out: g.dir.clone() };
        let results = runs.iter().map(|(dir, _)| SeedRun::read(dir)).collect::<Result<Vec<_>, _>>()?;
        let agg = super::seeds::aggregate_runs(&group, &all_seeds, results, wall_s)?;
        rows.push((row(table, &group, agg.summary, g.settings.clone()), agg.bands));
    }
    if rows.is_empty() {
        return Err(Error::Config("a table needs at least one row of runs".into()));
    }
    // In the table's order, as `reproduce` writes it: map by map, then the table's algorithm order; rows
    // the table does not name after, as given.
    let rank = |r: &Row| {
        let map = table.maps().iter().position(|m| *m == r.map).unwrap_or(usize::MAX);
        (map, table.algos().iter().position(|a| *a == r.algo).unwrap_or(usize::MAX))
    };
    rows.sort_by_key(|(r, _)| rank(r));
    write_table(table, &all_seeds, wall_s, false, rows, out)
}

/// The `seed-S/` run folders in `dir` with their summaries, by seed.
fn read_seed_runs(dir: &Path) -> Result<Vec<(PathBuf, crate::output::Summary)>, Error> {
    let entries = std::fs::read_dir(dir).map_err(|e| io_error(dir, e))?;
    let mut runs = Vec::new();
    for entry in entries {
        let path = entry.map_err(|e| io_error(dir, e))?.path();
        let is_seed = path.file_name().and_then(|n| n.to_str()).is_some_and(|n| n.starts_with("seed-"));
        if is_seed && path.join("summary.json").exists() {
            let file = path.join("summary.json");
            let text = std::fs::read_to_string(&file).map_err(|e| io_error(&file, e))?;
            let summary: crate::output::Summary = serde_json::from_str(&text)
                .map_err(|e| Error::Config(format!("{}: not a run's summary: {e}", file.display())))?;
            runs.push((path, summary));
        }
    }
    if runs.is_empty() {
        return Err(Error::Config(format!("{}: no seed-S run folder with a summary.json", dir.display())));
    }
    runs.sort_by_key(|(_, s)| s.seed);
    Ok(runs)
}

/// Where the comparison plot of `map` goes.
fn plot_path(out: &Path, table: u8, map: &str) -> PathBuf {
    out.join(format!("table-{table}-{}.png", map.trim_start_matches("paper-")))
}

impl Row {
    /// The algorithm, with the row's settings when it has any.
    pub fn label(&self) -> String {
        if self.settings.is_empty() {
            self.algo.name().to_string()
        } else {
            format!("{} ({})", self.algo, self.settings)
        }
    }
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
                r.label(),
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
