//! Running a benchmark suite ([`Suite`], the named ones in [`SUITES`]): any policies and both planners
//! on every set with the same goals and step limits, tabulated per set and pooled (`marsnav suite`).
//!
//! Each set runs every agent on the same goals (drawn by seed 0 + the field's index) with the fields'
//! own step limit (width + height); time per decision is the evaluation's wall time over the moves it
//! made, on the machine the report names.

use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::eval::{Agent, FieldSetSpec, eval_fields};
use super::fields::field_set;
use super::folder::listing;
use super::suites::Suite;
use crate::error::Error;
use crate::train::{
    DETOUR_BANDS, DetourStats, EnvKind, EpisodeResult, EvalStats, ReplacedMoves, SubgoalStats, by_detour,
};
use crate::world::physics::PhysicsConfig;

/// What a suite runs: which agents, in which world.
#[derive(Clone, Debug, Default)]
pub struct SuiteSpec {
    /// The agents (policies and planners), in the table's order.
    pub agents: Vec<Agent>,
    /// The world.
    pub env: EnvKind,
    /// The physics world's settings (and the rasterisation of generated fields).
    pub physics: PhysicsConfig,
    /// Whether the policies' moves that leave the belief's shortest way to their goal are replaced by
    /// the belief planner's ([`FieldSetSpec::teacher_moves`]; the planners run as always): a
    /// diagnostic of what their far levels are worth, whose figures are not the policies'.
    pub teacher_moves: bool,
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
    /// The set's fields that the policy trained on ([`TrainingFields`](super::TrainingFields)): its
    /// figures here are not held out. The pooled row lists them over every set.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub trained_on: Vec<String>,
    /// The moves the belief planner's replaced, in a run with [`SuiteSpec::teacher_moves`] (policies only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub teacher_moves: Option<ReplacedMoves>,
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
    /// Whether the policies ran with the belief planner's moves ([`SuiteSpec::teacher_moves`]): a
    /// diagnostic, not the policies' figures.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub teacher_moves: bool,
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
        trained_on: Vec<String>,
        teacher_moves: Option<ReplacedMoves>,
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
        let mut run = FieldSetSpec {
            fields: field_set(&specs, &spec.physics.raster)?.fields,
            env: spec.env,
            physics: spec.physics,
            goals: s.goals,
            named: Vec::new(),
            seed: 0,
            per_episode: false,
            // Not counted here: the search beside every move would add to the time per decision.
            agreement: false,
            settled_within: None,
            teacher_moves: false,
        };
        for (i, (agent, name)) in spec.agents.iter().zip(&names).enumerate() {
            progress(s.name, name);
            // The planners have no moves to replace.
            run.teacher_moves = spec.teacher_moves && matches!(agent, Agent::Policy(_));
            let clock = Instant::now();
            let (summary, reports) = eval_fields(agent, &run)?;
            let wall = clock.elapsed().as_secs_f64();
            let episodes: Vec<EpisodeResult> = reports.into_iter().flat_map(|r| r.episodes).collect();
            let moves: u64 = episodes.iter().map(|e| e.steps as u64).sum();
            let algo = summary.algo.name().to_string();
            if pooled.len() == i {
                pooled.push(Pooled {
                    episodes: Vec::new(),
                    wall: 0.0,
                    moves: 0,
                    algo: algo.clone(),
                    trained_on: Vec::new(),
                    teacher_moves: None,
                });
            }
            let p = &mut pooled[i];
            p.trained_on.extend(summary.trained_on.iter().cloned());
            if let Some(m) = &summary.teacher_moves {
                p.teacher_moves.get_or_insert_with(ReplacedMoves::default).add(m);
            }
            sets.push(SuiteRow {
                subgoals: summary.subgoals,
                by_detour: summary.by_detour,
                trained_on: summary.trained_on,
                teacher_moves: summary.teacher_moves,
                ..row(s.name, name, &algo, summary.pooled, moves, wall)
            });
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
            trained_on: p.trained_on.clone(),
            teacher_moves: p.teacher_moves,
            ..row("pooled", name, &p.algo, EvalStats::of(&p.episodes), p.moves, p.wall)
        })
        .collect();
    Ok(SuiteReport {
        suite: suite.name.to_string(),
        held_out: suite.held_out,
        marsnav_version: env!("CARGO_PKG_VERSION").to_string(),
        machine: crate::output::machine(),
        env: spec.env,
        teacher_moves: spec.teacher_moves,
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
        trained_on: Vec::new(),
        teacher_moves: None,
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
                 held-out figures from a standard suite).\n\n",
            );
        }
        if self.teacher_moves {
            t.push_str(
                "Diagnostic: every policy ran with the belief planner's move in place of each of its moves that \
                 left the belief's shortest way to its goal (the planners ran as always), so the policies' rows are \
                 not their own figures but what their far levels are worth (`marsnav suite --teacher-moves`).\n\n",
            );
            t.push_str(&self.teacher_moves_table());
        }
        t.push_str(&self.trained_on_note());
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

    /// The share of each policy's moves the belief planner's replaced, per set and pooled, in a run with
    /// [`SuiteSpec::teacher_moves`]; empty otherwise.
    pub fn teacher_moves_table(&self) -> String {
        let rows: Vec<&SuiteRow> = self.sets.iter().chain(&self.pooled).filter(|r| r.teacher_moves.is_some()).collect();
        if rows.is_empty() {
            return String::new();
        }
        let mut t = String::from("| set | agent | moves | replaced |\n|---|---|---:|---:|\n");
        for r in rows {
            let m = r.teacher_moves.expect("filtered on teacher_moves");
            let set = if r.set == "pooled" { "**pooled**".to_string() } else { r.set.clone() };
            let share = m.share().map_or("–".to_string(), |s| format!("{:.1} %", 100.0 * s));
            t.push_str(&format!("| {set} | {} ({}) | {} | {share} |\n", r.algo, r.agent, m.moves));
        }
        t.push('\n');
        t
    }

    /// A paragraph naming, per policy and set, the fields it trained on, whose figures are then not held
    /// out; empty when no policy trained on any of the suite's fields.
    pub fn trained_on_note(&self) -> String {
        let rows: Vec<&SuiteRow> = self.sets.iter().filter(|r| !r.trained_on.is_empty()).collect();
        if rows.is_empty() {
            return String::new();
        }
        let mut t = String::from(
            "Not held out: these policies trained on fields of these sets, so their rows there are not held-out figures.\n\n",
        );
        for r in rows {
            t.push_str(&format!(
                "- {} on {}: {} field{} ({})\n",
                r.agent,
                r.set,
                r.trained_on.len(),
                if r.trained_on.len() == 1 { "" } else { "s" },
                listing(&r.trained_on)
            ));
        }
        t.push('\n');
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
    fn the_subgoal_table_lists_the_hierarchies_only() {
        let stats = EvalStats { success_rate: 0.5, goals: 10, ..EvalStats::default() };
        let planner = row("gusev 30×30", "dstar-lite", "dstar-lite", stats, 100, 0.001);
        let mut report = SuiteReport {
            suite: "t-v1".into(),
            held_out: true,
            marsnav_version: "0".into(),
            machine: "m".into(),
            env: EnvKind::Grid,
            teacher_moves: false,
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
            teacher_moves: false,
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
        assert!(!report.markdown().contains("Not held out"), "no policy trained on these fields");
        // A policy that trained on fields of a set is named with them above the table.
        let mut trained = report.clone();
        trained.sets[1].trained_on = (0..8).map(|s| format!("gusev-30x30-s{s}")).collect();
        let t = trained.markdown();
        let (note, table) = t.split_once("| set | agent |").unwrap();
        assert!(note.contains("Not held out: these policies trained on fields of these sets"), "{t}");
        assert!(note.contains("- a on paper 20×30: 8 fields (gusev-30x30-s0, "), "{t}");
        assert!(note.contains("gusev-30x30-s5 and 2 more)\n") && !note.contains("- b on"), "{t}");
        assert!(!table.contains("Not held out"));
        let validation = SuiteReport { held_out: false, ..report.clone() };
        let t = validation.markdown();
        assert!(t.contains("Validation fields: choices are made on them"), "{t}");
        let mut json = serde_json::to_value(&validation).unwrap();
        json.as_object_mut().unwrap().remove("held_out");
        assert!(serde_json::from_value::<SuiteReport>(json).unwrap().held_out);
        let old = SuiteReport { sets: vec![], pooled: vec![SuiteRow { by_detour: vec![], ..planner }], ..report };
        assert_eq!(old.detour_table(), "", "a report without bands has no table");
    }
}
