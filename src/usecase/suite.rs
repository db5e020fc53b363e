//! A benchmark suite: fixed, versioned sets of fields that any policies and both planners run on with
//! the same goals and step limits, tabulated per set and pooled (`marsnav suite`).
//!
//! A suite's name carries its version (`standard-v1`): its sets, seeds and goal counts never change
//! under that name, so that figures from different releases and machines compare. The held-out
//! suite's seeds (7000 and up) lie outside every seed range the project trained, validated or reported
//! on before the suite existed. The validation suite holds the sets the project's choices are made on
//! (seeds 1000–1009 and 3000–3599), none of them a training field or a held-out one: choose on it,
//! report on the held-out one. Each set runs every agent on the same goals (drawn by seed 0 + the
//! field's index) with the fields' own step limit (width + height); time per decision is the
//! evaluation's wall time over the moves it made, on the machine the report names.

use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::eval::{Agent, FieldSetSpec, eval_fields};
use super::fields::field_set;
use crate::error::Error;
use crate::train::{DETOUR_BANDS, DetourStats, EnvKind, EpisodeResult, EvalStats, SubgoalStats, by_detour};
use crate::world::physics::PhysicsConfig;

/// One set of a suite: fields named as `--terrain` names them, goals per field.
#[derive(Clone, Copy, Debug)]
pub struct SuiteSet {
    /// The set's name in the table.
    pub name: &'static str,
    /// Its fields.
    pub specs: &'static [&'static str],
    /// Goals per field (`None`: every reachable goal).
    pub goals: Option<usize>,
}

/// A named, versioned suite.
#[derive(Clone, Copy, Debug)]
pub struct Suite {
    /// Its name, version included.
    pub name: &'static str,
    /// What it is for.
    pub about: &'static str,
    /// Whether its fields are held out: no choice of the project looked at them. A validation suite's
    /// are the fields choices are made on, so its figures are not held out.
    pub held_out: bool,
    /// Its sets, in the table's order.
    pub sets: &'static [SuiteSet],
}

const fn set(name: &'static str, specs: &'static [&'static str], goals: Option<usize>) -> SuiteSet {
    SuiteSet { name, specs, goals }
}

/// Every suite marsnav knows.
pub const SUITES: &[Suite] = &[
    Suite {
        name: "standard-v1",
        about: "every preset, 30×30 to 300×300, and the paper's three maps",
        held_out: true,
        sets: &[
            set("gusev 30×30", &["gen:gusev:30x30:7000-7009"], Some(100)),
            set("gusev 100×100", &["gen:gusev:100x100:7000-7002"], Some(200)),
            set("gusev 300×300", &["gen:gusev:300x300:7000-7002"], Some(200)),
            set("insight 40×40", &["gen:insight:40x40:7000-7004"], Some(100)),
            set("phoenix 60×60", &["gen:phoenix:60x60:7000-7004"], Some(100)),
            set("jezero 30×30", &["gen:jezero:30x30:7000-7009"], Some(100)),
            set("jezero 100×100", &["gen:jezero:100x100:7000-7002"], Some(200)),
            set("pathfinder 30×30", &["gen:pathfinder:30x30:7000-7009"], Some(100)),
            set("paper 10×10", &["paper-10x10"], None),
            set("paper 20×20", &["paper-20x20"], None),
            set("paper 20×30", &["paper-20x30"], None),
        ],
    },
    Suite {
        name: "validation-v1",
        about: "the validation fields the project's choices are made on: not held out",
        held_out: false,
        sets: &[
            set("gusev 30×30 1000–1004", &["gen:gusev:30x30:1000-1004"], Some(200)),
            set("jezero 30×30 1000–1009", &["gen:jezero:30x30:1000-1009"], Some(200)),
            set("gusev 100×100 3000–3001", &["gen:gusev:100x100:3000-3001"], Some(500)),
            set("jezero 100×100 3000–3001", &["gen:jezero:100x100:3000-3001"], Some(300)),
            set("gusev 300×300 3000", &["gen:gusev:300x300:3000"], Some(200)),
            set("insight 40×40 3000–3004", &["gen:insight:40x40:3000-3004"], Some(200)),
            set("jezero 100×100 3002–3006", &["gen:jezero:100x100:3002-3006"], Some(200)),
            set("insight 40×40 3005–3014", &["gen:insight:40x40:3005-3014"], Some(200)),
            set("gusev 80×80 3000–3009", &["gen:gusev:80x80:3000-3009"], Some(100)),
            set("insight 150×150 3000–3004", &["gen:insight:150x150:3000-3004"], Some(100)),
            set("phoenix 60×60 3000–3004", &["gen:phoenix:60x60:3000-3004"], Some(100)),
            // The insight fields of 3100–3599 where the most goals lie 10 or more moves beyond the
            // straight way (16–29 %, against under 5 % for nine in ten; A*'s paths, not a policy's figures):
            // craters and their ejecta between the start and much of the field, the held-out insight
            // set's hard case, which the seed ranges above hardly hold.
            set(
                "insight 40×40, craters in the way",
                &[
                    "gen:insight:40x40:3457",
                    "gen:insight:40x40:3118",
                    "gen:insight:40x40:3376",
                    "gen:insight:40x40:3484",
                    "gen:insight:40x40:3381",
                    "gen:insight:40x40:3145",
                    "gen:insight:40x40:3571",
                    "gen:insight:40x40:3481",
                    "gen:insight:40x40:3461",
                    "gen:insight:40x40:3423",
                    "gen:insight:40x40:3267",
                    "gen:insight:40x40:3140",
                ],
                Some(100),
            ),
        ],
    },
    Suite {
        name: "smoke-v1",
        about: "two small sets, for a quick check of the tooling",
        held_out: true,
        sets: &[
            set("gusev 12×12", &["gen:gusev:12x12:7000-7001"], Some(10)),
            set("paper 10×10", &["paper-10x10"], None),
        ],
    },
];

/// The suite named `name`; an unknown name is refused in one line naming the known ones.
pub fn suite(name: &str) -> Result<&'static Suite, Error> {
    SUITES.iter().find(|s| s.name == name).ok_or_else(|| {
        let known: Vec<&str> = SUITES.iter().map(|s| s.name).collect();
        Error::Config(format!("unknown suite '{name}': the suites are {}", known.join(", ")))
    })
}

/// What a suite runs: which agents, in which world.
#[derive(Clone, Debug, Default)]
pub struct SuiteSpec {
    /// The agents (policies and planners), in the table's order.
    pub agents: Vec<Agent>,
    /// The world.
    pub env: EnvKind,
    /// The physics world's settings (and the rasterisation of generated fields).
    pub physics: PhysicsConfig,
}

/// One agent on one set.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SuiteRow {
    /// The set's name.
    pub set: String,
    /// The policy folder, or the planner's name.
    pub agent: String,
    /// The learner or the planner.
    pub algo: String,
    /// Its figures over the set's goals.
    #[serde(flatten)]
    pub stats: EvalStats,
    /// Moves made over the set.
    pub moves: u64,
    /// Wall time of the evaluation per move (a policy's decision, a planner's step), microseconds.
    pub us_per_move: f64,
    /// What a hierarchy's level-1 subgoals did (none for a flat policy or a planner).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub subgoals: Option<SubgoalStats>,
    /// Its figures per band of the way round ([`DETOUR_BANDS`](crate::train::DETOUR_BANDS)), the bands
    /// without goals left out.
    #[serde(default)]
    pub by_detour: Vec<DetourStats>,
}

/// A suite's report: every agent on every set, then every agent pooled over the sets.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SuiteReport {
    /// The suite's name, version included.
    pub suite: String,
    /// Whether its fields are held out ([`Suite::held_out`]; reports written before validation suites
    /// read as held out, which every suite then was).
    #[serde(default = "held_out_before")]
    pub held_out: bool,
    /// The release that ran it.
    pub marsnav_version: String,
    /// The machine it ran on.
    pub machine: String,
    /// The world.
    pub env: EnvKind,
    /// Per set, each agent in order.
    pub sets: Vec<SuiteRow>,
    /// Each agent over every goal of every set (`set` is `pooled`).
    pub pooled: Vec<SuiteRow>,
}

fn held_out_before() -> bool {
    true
}

/// Runs every agent of `spec` on every set of `suite`; `progress` hears of each (set, agent) as it
/// starts.
pub fn run_suite(suite: &Suite, spec: &SuiteSpec, progress: &mut dyn FnMut(&str, &str)) -> Result<SuiteReport, Error> {
    if spec.agents.is_empty() {
        return Err(Error::Config("a suite needs at least one policy or planner to run".into()));
    }
    // Each agent's episodes, wall time and moves over every set, for its pooled row.
    struct Pooled {
        episodes: Vec<EpisodeResult>,
        wall: f64,
        moves: u64,
        algo: String,
    }
    let names: Vec<String> = spec
        .agents
        .iter()
        .map(|agent| match agent {
            Agent::Policy(dir) => dir.display().to_string(),
            Agent::Planner(p, _) => p.name().to_string(),
        })
        .collect();
    let mut pooled: Vec<Pooled> = Vec::new();
    let mut sets = Vec::new();
    for s in suite.sets {
        let specs: Vec<String> = s.specs.iter().map(|x| x.to_string()).collect();
        let run = FieldSetSpec {
            fields: field_set(&specs, &spec.physics.raster)?.fields,
            env: spec.env,
            physics: spec.physics,
            goals: s.goals,
            named: Vec::new(),
            seed: 0,
            per_episode: false,
        };
        for (i, (agent, name)) in spec.agents.iter().zip(&names).enumerate() {
            progress(s.name, name);
            let clock = Instant::now();
            let (summary, reports) = eval_fields(agent, &run)?;
            let wall = clock.elapsed().as_secs_f64();
            let episodes: Vec<EpisodeResult> = reports.into_iter().flat_map(|r| r.episodes).collect();
            let moves: u64 = episodes.iter().map(|e| e.steps as u64).sum();
            let algo = summary.algo.name().to_string();
            sets.push(SuiteRow {
                subgoals: summary.subgoals,
                by_detour: summary.by_detour,
                ..row(s.name, name, &algo, summary.pooled, moves, wall)
            });
            if pooled.len() == i {
                pooled.push(Pooled { episodes: Vec::new(), wall: 0.0, moves: 0, algo });
            }
            let p = &mut pooled[i];
            p.episodes.extend(episodes);
            (p.wall, p.moves) = (p.wall + wall, p.moves + moves);
        }
    }
    let pooled = pooled
        .iter()
        .zip(&names)
        .map(|(p, name)| SuiteRow {
            subgoals: SubgoalStats::of(p.episodes.iter().map(|e| (e.subgoals, e.steps))),
            by_detour: by_detour(&p.episodes),
            ..row("pooled", name, &p.algo, EvalStats::of(&p.episodes), p.moves, p.wall)
        })
        .collect();
    Ok(SuiteReport {
        suite: suite.name.to_string(),
        held_out: suite.held_out,
        marsnav_version: env!("CARGO_PKG_VERSION").to_string(),
        machine: crate::output::machine(),
        env: spec.env,
        sets,
        pooled,
    })
}

fn row(set: &str, agent: &str, algo: &str, stats: EvalStats, moves: u64, wall: f64) -> SuiteRow {
    let us_per_move = if moves > 0 { 1e6 * wall / moves as f64 } else { 0.0 };
    SuiteRow {
        set: set.into(),
        agent: agent.into(),
        algo: algo.into(),
        stats,
        moves,
        us_per_move,
        subgoals: None,
        by_detour: Vec::new(),
    }
}

impl SuiteReport {
    /// The report as a Markdown table, one row per set and agent, then the pooled rows, with the
    /// suite, release and machine above it; with several policies of one learner, [`SuiteReport::by_algo`]
    /// after it.
    pub fn markdown(&self) -> String {
        let mut t = format!(
            "Suite {} ({} world), marsnav {}, {}:\n\n",
            self.suite, self.env, self.marsnav_version, self.machine
        );
        if !self.held_out {
            t.push_str(
                "Validation fields: choices are made on them, so these figures are not held out (report \
                 held-out figures from standard-v1).\n\n",
            );
        }
        t.push_str("| set | agent | goals | success | collision | timeout | SPL | µs per move |\n");
        t.push_str("|---|---|---:|---:|---:|---:|---:|---:|\n");
        for r in self.sets.iter().chain(&self.pooled) {
            let s = &r.stats;
            let set = if r.set == "pooled" { "**pooled**".to_string() } else { r.set.clone() };
            let agent = if r.agent == r.algo { r.algo.clone() } else { format!("{} ({})", r.algo, r.agent) };
            t.push_str(&format!(
                "| {set} | {agent} | {} | {:.1} % | {:.1} % | {:.1} % | {:.3} | {:.1} |\n",
                s.goals,
                100.0 * s.success_rate,
                100.0 * s.collision_rate,
                100.0 * s.timeout_rate,
                s.spl,
                r.us_per_move
            ));
        }
        t.push_str(&self.subgoal_table());
        t.push_str(&self.detour_table());
        let algos = self.pooled.iter().map(|r| &r.algo).collect::<std::collections::BTreeSet<_>>().len();
        if algos < self.pooled.len() {
            t.push_str("\nPer learner, the mean over its policies (lowest–highest success):\n\n");
            t.push_str(&self.by_algo());
        }
        t
    }

    /// What the hierarchies' level-1 subgoals did, one row per set and hierarchical policy, then pooled:
    /// subgoals per episode, the share reached, the share interrupted, the share beyond the window and
    /// the share of those reached, the share of moves made towards subgoals then missed, and the share
    /// of the missed ones given up back on a cell stood on under them. Empty without a hierarchy.
    pub fn subgoal_table(&self) -> String {
        let rows: Vec<&SuiteRow> = self.sets.iter().chain(&self.pooled).filter(|r| r.subgoals.is_some()).collect();
        if rows.is_empty() {
            return String::new();
        }
        let mut t = String::from(
            "\nLevel 1's subgoals (moves to missed: the share of all moves made towards a subgoal the rover then missed; \
             missed on a return: the share of the missed ones given up back on a cell the rover stood on under it):\n\n",
        );
        t.push_str(
            "| set | agent | per episode | reached | interrupted | beyond the window | of those reached | moves to missed \
             | missed on a return |\n",
        );
        t.push_str("|---|---|---:|---:|---:|---:|---:|---:|---:|\n");
        for r in rows {
            let g = r.subgoals.expect("filtered on subgoals");
            let set = if r.set == "pooled" { "**pooled**".to_string() } else { r.set.clone() };
            t.push_str(&format!(
                "| {set} | {} ({}) | {:.1} | {:.1} % | {:.1} % | {:.1} % | {:.1} % | {:.1} % | {:.1} % |\n",
                r.algo,
                r.agent,
                g.per_episode,
                100.0 * g.reached,
                100.0 * g.interrupted,
                100.0 * g.far,
                100.0 * g.far_reached,
                100.0 * g.missed_moves,
                100.0 * g.missed_on_return
            ));
        }
        t
    }

    /// Success per set and band of the way round ([`DETOUR_BANDS`](crate::train::DETOUR_BANDS)), then
    /// pooled, one column per learner or planner: the mean over its policies, with the lowest and
    /// highest in brackets for more than one. Empty when no row has bands (a report written before
    /// them).
    pub fn detour_table(&self) -> String {
        let algos = self.algos();
        let rows: Vec<&SuiteRow> = self.sets.iter().chain(&self.pooled).collect();
        if rows.iter().all(|r| r.by_detour.is_empty()) {
            return String::new();
        }
        let mut t = String::from(
            "\nSuccess by the way round (moves the shortest path takes beyond the straight way; the window sees \
             a way round of up to about 8):\n\n",
        );
        t.push_str(&format!(
            "| set | way round | goals | {} |\n|---|---|---:|{}\n",
            algos.join(" | "),
            "---:|".repeat(algos.len())
        ));
        for set in self.set_names().into_iter().chain(["pooled"]) {
            let of_set: Vec<&SuiteRow> = rows.iter().copied().filter(|r| r.set == set).collect();
            for band in DETOUR_BANDS {
                let of = |a: &str| -> Vec<&EvalStats> {
                    of_set
                        .iter()
                        .filter(|r| r.algo == a)
                        .filter_map(|r| r.by_detour.iter().find(|d| d.band == band.name))
                        .map(|d| &d.stats)
                        .collect()
                };
                let Some(goals) = algos.iter().find_map(|a| of(a).first().map(|s| s.goals)) else { continue };
                let cells: Vec<String> = algos.iter().map(|a| success_spread(&of(a))).collect();
                let name = if set == "pooled" { "**pooled**" } else { set };
                t.push_str(&format!("| {name} | {} | {goals} | {} |\n", band.name, cells.join(" | ")));
            }
        }
        t
    }

    /// The learners and planners of the report, in the table's order.
    fn algos(&self) -> Vec<&str> {
        let mut algos: Vec<&str> = Vec::new();
        for r in &self.pooled {
            if !algos.contains(&r.algo.as_str()) {
                algos.push(&r.algo);
            }
        }
        algos
    }

    /// The sets of the report, in the suite's order.
    fn set_names(&self) -> Vec<&str> {
        let mut names: Vec<&str> = Vec::new();
        for r in &self.sets {
            if !names.contains(&r.set.as_str()) {
                names.push(&r.set);
            }
        }
        names
    }

    /// Per set and pooled, each learner or planner over its policies: success, timeout and SPL as the
    /// mean with the lowest and highest in brackets (a planner's one figure alone), for a suite run on
    /// several seeds of a learner. Every policy's own figures are in [`SuiteReport::markdown`].
    pub fn by_algo(&self) -> String {
        let algos = self.algos();
        let mut t = format!("| set | {} |\n|---|{}\n", algos.join(" | "), "---|".repeat(algos.len()));
        let set_names = self.set_names();
        let rows =
            |set: &str| -> Vec<&SuiteRow> { self.sets.iter().chain(&self.pooled).filter(|r| r.set == set).collect() };
        for set in set_names.into_iter().chain(["pooled"]) {
            let rows = rows(set);
            let cells: Vec<String> = algos
                .iter()
                .map(|a| {
                    let of: Vec<&EvalStats> = rows.iter().filter(|r| r.algo == *a).map(|r| &r.stats).collect();
                    spread(&of)
                })
                .collect();
            let name = if set == "pooled" { "**pooled**" } else { set };
            t.push_str(&format!("| {name} | {} |\n", cells.join(" | ")));
        }
        t
    }
}

/// `success % (lo–hi)` over `of`, the brackets only for more than one; `–` for none.
fn success_spread(of: &[&EvalStats]) -> String {
    if of.is_empty() {
        return "–".into();
    }
    let mean = 100.0 * of.iter().map(|s| s.success_rate).sum::<f64>() / of.len() as f64;
    let (lo, hi) = of.iter().fold((f64::MAX, f64::MIN), |(l, h), s| (l.min(s.success_rate), h.max(s.success_rate)));
    match of.len() {
        1 => format!("{mean:.1} %"),
        _ => format!("{mean:.1} % ({:.1}–{:.1})", 100.0 * lo, 100.0 * hi),
    }
}

/// `success % (lo–hi), SPL s` over `of`, the brackets only for more than one.
fn spread(of: &[&EvalStats]) -> String {
    if of.is_empty() {
        return String::new();
    }
    let spl = of.iter().map(|s| s.spl).sum::<f64>() / of.len() as f64;
    format!("{}, SPL {spl:.3}", success_spread(of))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn suites_are_found_by_name_and_an_unknown_one_is_named() {
        assert_eq!(suite("smoke-v1").unwrap().sets.len(), 2);
        let e = suite("standard").unwrap_err().to_string();
        assert!(e.contains("unknown suite 'standard'") && e.contains("standard-v1, validation-v1, smoke-v1"), "{e}");
        assert!(!e.contains('\n'));
        // Every set of every suite names fields that parse (generating them is the suite's run).
        for s in SUITES {
            for set in s.sets {
                for spec in set.specs {
                    assert!(
                        crate::world::terrain::GenSpec::parse(spec).unwrap().is_some()
                            || crate::world::terrain::Terrain::bundled(spec).is_ok(),
                        "{spec}"
                    );
                }
            }
        }
    }

    /// The fields of a generator spec, as (preset, size, seed).
    fn fields_of(spec: &str) -> Vec<(String, [u16; 2], u64)> {
        match crate::world::terrain::GenSpec::parse(spec).unwrap() {
            Some(g) => (g.seed..=g.last_seed.unwrap_or(g.seed)).map(|s| (g.preset.clone(), g.cells, s)).collect(),
            None => Vec::new(),
        }
    }

    /// Held out means held out: no field of the validation suite is in the held-out suite or in a
    /// training pool the project ships (the recipe's pool file, the default gusev 30×30 pool), and set
    /// names are unique within a suite.
    #[test]
    fn validation_fields_are_neither_held_out_nor_trained_on() {
        let of_suite = |name: &str| -> Vec<_> {
            let s = suite(name).unwrap();
            s.sets.iter().flat_map(|set| set.specs.iter().flat_map(|spec| fields_of(spec))).collect()
        };
        let (validation, held_out) = (of_suite("validation-v1"), of_suite("standard-v1"));
        assert_eq!((validation.len(), held_out.len()), (72, 49), "generated fields of each suite");
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        let mut trained = fields_of("gen:gusev:30x30:0-199");
        for spec in crate::usecase::read_pool_file(&root.join("configs/far-subgoals-pool.toml")).unwrap() {
            trained.extend(fields_of(&spec));
        }
        for f in &validation {
            assert!(!held_out.contains(f), "{f:?} is a validation field and a held-out one");
            assert!(!trained.contains(f), "{f:?} is a validation field and a training one");
        }
        for f in &held_out {
            assert!(!trained.contains(f), "{f:?} is a held-out field and a training one");
        }
        for s in SUITES {
            let mut names: Vec<&str> = s.sets.iter().map(|set| set.name).collect();
            names.sort();
            names.dedup();
            assert_eq!(names.len(), s.sets.len(), "{}: set names repeat", s.name);
        }
        assert!(suite("standard-v1").unwrap().held_out && !suite("validation-v1").unwrap().held_out);
    }

    #[test]
    fn the_subgoal_table_lists_the_hierarchies_only() {
        let stats = EvalStats { success_rate: 0.5, goals: 10, ..EvalStats::default() };
        let planner = row("gusev 30×30", "dstar-lite", "dstar-lite", stats, 100, 0.001);
        let mut report = SuiteReport {
            suite: "t-v1".into(),
            held_out: true,
            marsnav_version: "0".into(),
            machine: "m".into(),
            env: EnvKind::Grid,
            sets: vec![planner.clone()],
            pooled: vec![SuiteRow { set: "pooled".into(), ..planner.clone() }],
        };
        assert_eq!(report.subgoal_table(), "", "no hierarchy, no table");
        let subgoals = SubgoalStats {
            per_episode: 3.0,
            reached: 0.5,
            far: 0.25,
            far_reached: 1.0,
            interrupted: 0.1,
            missed_moves: 0.125,
            missed_on_return: 0.75,
        };
        let hier = SuiteRow { agent: "runs/far".into(), algo: "gdh-dqn".into(), subgoals: Some(subgoals), ..planner };
        report.sets.push(hier);
        let t = report.markdown();
        assert!(
            t.contains(
                "| gusev 30×30 | gdh-dqn (runs/far) | 3.0 | 50.0 % | 10.0 % | 25.0 % | 100.0 % | 12.5 % | 75.0 % |"
            ),
            "{t}"
        );
        assert_eq!(t.matches("dstar-lite (dstar-lite)").count(), 0, "{t}");
    }

    #[test]
    fn the_detour_table_splits_each_set_by_the_way_round_per_learner() {
        let band = |band: &str, success_rate, goals| DetourStats {
            band: band.into(),
            stats: EvalStats { success_rate, goals, ..EvalStats::default() },
        };
        let stats = EvalStats { success_rate: 0.5, goals: 10, ..EvalStats::default() };
        let planner = SuiteRow {
            by_detour: vec![band("none", 1.0, 6), band("10+", 0.75, 4)],
            ..row("paper 20×30", "dstar-lite", "dstar-lite", stats, 100, 0.001)
        };
        let seed = |agent: &str, far: f64| SuiteRow {
            agent: agent.into(),
            algo: "gdh-dqn".into(),
            by_detour: vec![band("none", 1.0, 6), band("10+", far, 4)],
            ..planner.clone()
        };
        let sets = vec![planner.clone(), seed("a", 0.25), seed("b", 0.5)];
        let pooled = sets.iter().map(|r| SuiteRow { set: "pooled".into(), ..r.clone() }).collect();
        let report = SuiteReport {
            suite: "t-v1".into(),
            held_out: true,
            marsnav_version: "0".into(),
            machine: "m".into(),
            env: EnvKind::Grid,
            sets,
            pooled,
        };
        let t = report.detour_table();
        assert!(t.contains("| set | way round | goals | dstar-lite | gdh-dqn |"), "{t}");
        assert!(t.contains("| paper 20×30 | none | 6 | 100.0 % | 100.0 % (100.0–100.0) |"), "{t}");
        assert!(t.contains("| paper 20×30 | 10+ | 4 | 75.0 % | 37.5 % (25.0–50.0) |"), "{t}");
        assert!(t.contains("| **pooled** | 10+ | 4 |"), "{t}");
        assert!(!t.contains("| 2-8 |"), "a band without goals has no row: {t}");
        assert!(report.markdown().contains(&t));
        // A validation suite's table says its figures are not held out; a report written before
        // validation suites reads as held out.
        assert!(!report.markdown().contains("not held out"));
        let validation = SuiteReport { held_out: false, ..report.clone() };
        assert!(validation.markdown().contains("Validation fields: choices are made on them"));
        let mut json = serde_json::to_value(&validation).unwrap();
        json.as_object_mut().unwrap().remove("held_out");
        assert!(serde_json::from_value::<SuiteReport>(json).unwrap().held_out);
        let old = SuiteReport { sets: vec![], pooled: vec![SuiteRow { by_detour: vec![], ..planner }], ..report };
        assert_eq!(old.detour_table(), "", "a report without bands has no table");
    }
}
