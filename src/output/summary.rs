//! `summary.json`: a run's figures, and the table people read of it.

use std::fmt::Write as _;

use serde::{Deserialize, Serialize};

use crate::agent::Algo;
use crate::train::{Agreement, DetourStats, EvalStats, ReplacedMoves, TrainRun, WindowStats};
use crate::world::env::{EnvKind, EvalSet, ObsEncoding};

/// What a run trained on, as its summary, its policy and its folder name say it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrainedOn {
    /// The terrain as given: a file, a bundled name, or a generator spec (with a seed range: a pool).
    pub terrain: String,
    /// Fields trained on: 1, or the pool's (those without a reachable goal left out).
    pub fields: usize,
    /// The world trained in.
    pub env: EnvKind,
    /// The fields and goals of its evaluations.
    pub eval_set: EvalSet,
}

impl TrainedOn {
    /// A single terrain named `name` in world `env`, evaluated on every reachable goal.
    pub fn single(name: &str, env: EnvKind) -> Self {
        let eval_set = EvalSet { terrain: name.to_string(), fields: 1, goals: None, seed: 0 };
        Self { terrain: name.to_string(), fields: 1, env, eval_set }
    }

    /// `gen:gusev:30x30:0-199 (200 fields)`, or the terrain alone.
    pub fn terrain_label(&self) -> String {
        terrain_label(&self.terrain, self.fields)
    }
}

/// A terrain with its count of fields when it is a pool.
fn terrain_label(terrain: &str, fields: usize) -> String {
    if fields > 1 { format!("{terrain} ({fields} fields)") } else { terrain.to_string() }
}

/// The line a run's results start with: `gdh-dqn, local observation, on gen:gusev:30x30:0-199 (200
/// fields) in the grid world`.
pub fn run_header(algo: Algo, obs: Option<ObsEncoding>, terrain: &str, fields: usize, env: EnvKind) -> String {
    let obs = obs.map_or(String::new(), |o| format!(", {} observation", o.name()));
    format!("{algo}{obs}, on {} in the {env} world", terrain_label(terrain, fields))
}

/// The training figures of the paper's tables, rates as fractions 0–1.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrainFigures {
    /// Success rate of the best window ("highest success rate").
    pub highest_success_rate: f64,
    /// Episodes done at the end of the best window.
    pub best_window_episode: u64,
    /// All successes over all training episodes ("average success rate").
    pub average_success_rate: f64,
    /// Collision rate in the best window.
    pub collision_rate_at_best: f64,
    /// Timeout rate in the best window.
    pub timeout_rate_at_best: f64,
    /// Mean steps in the best window.
    pub mean_steps_at_best: f64,
    /// Success rate of the last window.
    pub final_window_success_rate: f64,
    /// Fraction of level 1's subgoals that the moves reached in the best window (absent for the flat
    /// algorithms, and before it was recorded).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub subgoal_rate_at_best: Option<f64>,
}

impl TrainFigures {
    /// The figures of a curve; the best window is the first with the highest success rate among the
    /// complete windows (the partial last window counts only when no window is complete).
    pub fn of(windows: &[WindowStats], window: u64, successes: u64, episodes: u64) -> Self {
        let complete: Vec<&WindowStats> = windows.iter().filter(|w| w.episodes == window).collect();
        let pool: Vec<&WindowStats> = if complete.is_empty() { windows.iter().collect() } else { complete };
        let best = pool.iter().fold(None::<&WindowStats>, |b, w| match b {
            Some(b) if b.success_rate >= w.success_rate => Some(b),
            _ => Some(w),
        });
        let (h, e, c, t, s) = best.map_or((0.0, 0, 0.0, 0.0, 0.0), |b| {
            (b.success_rate, b.episode, b.collision_rate, b.timeout_rate, b.mean_steps)
        });
        let subgoals = best.map(|b| b.subgoal_rate).filter(|r| !r.is_nan());
        Self {
            highest_success_rate: h,
            best_window_episode: e,
            average_success_rate: successes as f64 / episodes.max(1) as f64,
            collision_rate_at_best: c,
            timeout_rate_at_best: t,
            mean_steps_at_best: s,
            final_window_success_rate: windows.last().map_or(0.0, |w| w.success_rate),
            subgoal_rate_at_best: subgoals,
        }
    }
}

/// `summary.json` of a training run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Version of marsnav that wrote it.
    pub marsnav_version: String,
    /// The algorithm.
    pub algo: Algo,
    /// The terrain as given: a file, a bundled name, or a generator spec (with a seed range: a pool).
    pub terrain: String,
    /// Fields trained on: 1, or the pool's (absent before it was recorded: 1).
    #[serde(default = "one")]
    pub fields: usize,
    /// The observation (absent before it was recorded).
    #[serde(default)]
    pub obs: Option<ObsEncoding>,
    /// The world trained in.
    pub env: EnvKind,
    /// The fields and goals of the evaluations (absent before it was recorded: every goal of the
    /// terrain).
    #[serde(default)]
    pub eval_set: Option<EvalSet>,
    /// The seed.
    pub seed: u64,
    /// Episodes run.
    pub episodes: u64,
    /// Episodes planned (more than run when interrupted).
    pub episodes_planned: u64,
    /// Practice episodes among `episodes`, which the training figures leave out (absent before practice
    /// existed).
    #[serde(default)]
    pub practice_episodes: u64,
    /// Environment steps run.
    pub env_steps: u64,
    /// Gradient steps taken by the low level.
    pub updates: u64,
    /// Levels of the learner (1: the low level alone).
    pub levels: usize,
    /// Gradient steps taken by each level above the low one, level 1 first.
    pub high_updates: Vec<u64>,
    /// Wall-clock seconds of training and evaluation.
    pub wall_s: f64,
    /// Environment steps per wall-clock second.
    pub env_steps_per_s: f64,
    /// Whether training was stopped early.
    pub interrupted: bool,
    /// Training figures.
    pub train: TrainFigures,
    /// The final greedy evaluation over every reachable goal.
    pub eval: EvalStats,
    /// The best of the periodic and final evaluations, whose policy the run folder keeps in
    /// `policy-best/` (absent before it was kept).
    #[serde(default)]
    pub best_eval: Option<BestEval>,
    /// The machine it ran on: processor and cores (absent before it was recorded).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub machine: Option<String>,
    /// The pool's fields the run trained on, each with the training episodes it held, in the pool's
    /// order (empty for a single terrain, and in summaries written before it was recorded).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub fields_met: Vec<FieldMet>,
}

/// A field of a pool that a run trained on.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct FieldMet {
    /// The field's name.
    pub field: String,
    /// Training episodes on it (practice episodes, which stay on the field drawn, left out).
    pub episodes: u64,
}

/// The best greedy evaluation of a run ([`BestPolicy`](crate::train::BestPolicy)).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BestEval {
    /// Training episodes done when it was taken.
    pub episode: u64,
    /// Its figures.
    pub stats: EvalStats,
}

impl Summary {
    /// The summary of `run`, which trained on `on`.
    pub fn of(run: &TrainRun, on: &TrainedOn) -> Self {
        Self {
            marsnav_version: env!("CARGO_PKG_VERSION").to_string(),
            algo: run.config.algo,
            terrain: on.terrain.clone(),
            fields: on.fields,
            obs: Some(run.config.obs),
            env: on.env,
            eval_set: Some(on.eval_set.clone()),
            seed: run.config.seed,
            episodes: run.episodes,
            episodes_planned: run.config.episodes,
            env_steps: run.env_steps,
            updates: run.updates,
            levels: run.spec.levels,
            high_updates: run.high_updates.clone(),
            wall_s: run.wall_s,
            env_steps_per_s: run.env_steps as f64 / run.wall_s.max(1e-9),
            interrupted: run.interrupted,
            practice_episodes: run.practice_episodes,
            train: TrainFigures::of(
                &run.windows,
                run.config.window,
                run.successes,
                run.episodes - run.practice_episodes,
            ),
            eval: run.final_eval.stats,
            best_eval: run.best.as_ref().map(|b| BestEval { episode: b.episode, stats: b.stats }),
            machine: Some(machine()),
            fields_met: Vec::new(),
        }
    }
}

fn one() -> usize {
    1
}

/// This machine, as summaries record it: the processor's model name, CPU family and model (as `lscpu`
/// names them), and the cores a run can use.
pub fn machine() -> String {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let cpuinfo = std::fs::read_to_string("/proc/cpuinfo").unwrap_or_default();
    machine_of(&cpuinfo, cores)
}

/// [`machine`] from the text of `/proc/cpuinfo` and the cores: the model name, then its CPU family and
/// model when the text gives them (machines of one model name can differ several times in speed, and
/// the family tells them apart), then the cores.
fn machine_of(cpuinfo: &str, cores: usize) -> String {
    // The first processor's fields: `key<tabs>: value`.
    let field = |key: &str| {
        cpuinfo.lines().find_map(|l| {
            let (k, v) = l.split_once(':')?;
            (k.trim() == key).then(|| v.trim().to_string())
        })
    };
    let model = field("model name").unwrap_or_else(|| std::env::consts::ARCH.to_string());
    match (field("cpu family"), field("model")) {
        (Some(f), Some(m)) => format!("{model} (CPU family {f}, model {m}), {cores} cores"),
        _ => format!("{model}, {cores} cores"),
    }
}

/// A table of a summary for people.
pub fn summary_table(s: &Summary) -> String {
    let pct = |v: f64| format!("{:5.1} %", 100.0 * v);
    let mut t = String::new();
    let _ = writeln!(t, "{}, seed {}", run_header(s.algo, s.obs, &s.terrain, s.fields, s.env), s.seed);
    let _ = writeln!(
        t,
        "  {} episodes{}, {} env steps in {:.1} s ({:.0} steps/s)",
        s.episodes,
        if s.interrupted { format!(" of {} (interrupted)", s.episodes_planned) } else { String::new() },
        s.env_steps,
        s.wall_s,
        s.env_steps_per_s
    );
    let _ = writeln!(
        t,
        "  training   highest success {}  (window ending at episode {})",
        pct(s.train.highest_success_rate),
        s.train.best_window_episode
    );
    let _ = writeln!(t, "             average success {}", pct(s.train.average_success_rate));
    let _ = writeln!(
        t,
        "             at best window: collision {}  timeout {}{}",
        pct(s.train.collision_rate_at_best),
        pct(s.train.timeout_rate_at_best),
        s.train.subgoal_rate_at_best.map_or(String::new(), |r| format!("  subgoals reached {}", pct(r)))
    );
    match &s.eval_set {
        Some(set) if set.fields > 1 || set.goals.is_some() => {
            let _ = writeln!(
                t,
                "  greedy eval over {} goals of {}: {}",
                s.eval.goals,
                set.describe(),
                eval_figures(&s.eval)
            );
        }
        _ => t.push_str(&eval_table(&s.eval)),
    }
    if !s.fields_met.is_empty() {
        let _ = writeln!(
            t,
            "  trained on {} of the pool's {} fields (fields_met in summary.json)",
            s.fields_met.len(),
            s.fields
        );
    }
    if let Some(b) = s.best_eval.filter(|b| b.episode != s.episodes) {
        let _ = writeln!(t, "  best eval, at episode {} (policy-best/): {}", b.episode, eval_figures(&b.stats));
    }
    t
}

/// A table line of greedy-evaluation figures for people.
pub fn eval_table(e: &EvalStats) -> String {
    format!("  greedy eval over {} goals: {}\n", e.goals, eval_figures(e))
}

/// Greedy-evaluation figures on one line: success, collision, timeout, mean steps, SPL.
pub fn eval_figures(e: &EvalStats) -> String {
    let pct = |v: f64| format!("{:5.1} %", 100.0 * v);
    format!(
        "success {}  collision {}  timeout {}  mean steps {:.1}  SPL {:.3}",
        pct(e.success_rate),
        pct(e.collision_rate),
        pct(e.timeout_rate),
        e.mean_steps,
        e.spl
    )
}

/// Success per band of the way round on one line, each band's goals beside it:
/// `way round: none 99.1 % of 812, 2-8 95.0 % of 150, 10+ 60.0 % of 38`.
pub fn detour_figures(bands: &[DetourStats]) -> String {
    let each: Vec<String> = bands
        .iter()
        .map(|b| format!("{} {:.1} % of {}", b.band, 100.0 * b.stats.success_rate, b.stats.goals))
        .collect();
    format!("way round: {}", each.join(", "))
}

/// The line that says an evaluation's moves were kept to the belief's way ([`TeacherMoves`]):
/// `the belief planner's moves in place of 12.3 % of 4567 (a diagnostic: not the policy's figures)`.
///
/// [`TeacherMoves`]: crate::train::TeacherMoves
pub fn teacher_moves_note(m: &ReplacedMoves) -> String {
    let share = m.share().map_or("none".to_string(), |s| format!("{:.1} %", 100.0 * s));
    format!("the belief planner's moves in place of {share} of {} (a diagnostic: not the policy's figures)", m.moves)
}

/// The moves' agreement with the belief planner on one line, each class's moves beside it:
/// `moves on the belief's way: 94.1 % of 12345, lost episodes 87.0 % of 1234, …, not settled within 4
/// cells 75.8 % of 4508`; a class without moves is left out.
pub fn agreement_figures(a: &Agreement) -> String {
    let unsettled = format!("not settled within {} cells ", a.settled_within);
    let classes = [
        ("", a.all),
        ("lost episodes ", a.lost),
        ("beyond the window ", a.far),
        ("bending ways ", a.bending),
        (unsettled.as_str(), a.unsettled),
    ];
    let each: Vec<String> = classes
        .iter()
        .filter_map(|(name, c)| c.share().map(|s| format!("{name}{:.1} % of {}", 100.0 * s, c.moves)))
        .collect();
    if each.is_empty() {
        return "moves on the belief's way: none with a way to their goal".into();
    }
    format!("moves on the belief's way: {}", each.join(", "))
}

#[cfg(test)]
mod tests {
    use super::super::curve::test_window as w;
    use super::*;
    use crate::train::AgreementCount;

    #[test]
    fn the_machine_names_its_cpu_family() {
        let text = "processor\t: 0\nvendor_id\t: AuthenticAMD\ncpu family\t: 26\nmodel\t\t: 2\nmodel name\t: AMD EPYC\n\
                    processor\t: 1\ncpu family\t: 26\nmodel\t\t: 2\n";
        assert_eq!(machine_of(text, 2), "AMD EPYC (CPU family 26, model 2), 2 cores");
        assert_eq!(machine_of("model name\t: Some CPU\n", 4), "Some CPU, 4 cores", "no family given");
        assert!(machine_of("", 1).ends_with(", 1 cores") && !machine_of("", 1).contains("family"));
    }

    #[test]
    fn best_window_is_the_first_highest_complete_one() {
        let f =
            TrainFigures::of(&[w(100, 100, 0.5), w(200, 100, 0.9), w(300, 100, 0.9), w(350, 50, 1.0)], 100, 230, 350);
        assert_eq!((f.highest_success_rate, f.best_window_episode), (0.9, 200));
        assert!((f.collision_rate_at_best - 0.1).abs() < 1e-12);
        assert!((f.average_success_rate - 230.0 / 350.0).abs() < 1e-12);
        assert_eq!(f.final_window_success_rate, 1.0);
        let partial = TrainFigures::of(&[w(50, 50, 0.3)], 100, 15, 50);
        assert_eq!(partial.highest_success_rate, 0.3);
        // A flat learner has no subgoals; a hierarchy's rate is the best window's.
        assert_eq!(f.subgoal_rate_at_best, None);
        let hier = |e, s, g| WindowStats { subgoal_rate: g, ..w(e, 100, s) };
        let f = TrainFigures::of(&[hier(100, 0.5, 0.4), hier(200, 0.9, 0.8), hier(300, 0.7, 0.9)], 100, 210, 300);
        assert_eq!(f.subgoal_rate_at_best, Some(0.8));
    }

    #[test]
    fn detour_figures_name_each_band_with_its_goals() {
        let band = |band: &str, success_rate, goals| DetourStats {
            band: band.into(),
            stats: EvalStats { success_rate, goals, ..EvalStats::default() },
        };
        let line = detour_figures(&[band("none", 0.991, 812), band("10+", 0.6, 38)]);
        assert_eq!(line, "way round: none 99.1 % of 812, 10+ 60.0 % of 38");
    }

    #[test]
    fn the_teacher_moves_note_gives_the_share_replaced() {
        let m = crate::train::ReplacedMoves { moves: 4567, replaced: 562 };
        assert_eq!(
            teacher_moves_note(&m),
            "the belief planner's moves in place of 12.3 % of 4567 (a diagnostic: not the policy's figures)"
        );
        assert!(teacher_moves_note(&Default::default()).contains("in place of none of 0"));
    }

    #[test]
    fn agreement_figures_name_each_class_with_its_moves() {
        let c = |moves, agreed| AgreementCount { moves, agreed };
        let (far, bending, unsettled) = (c(40, 30), c(8, 2), c(5, 1));
        let a = Agreement { all: c(200, 190), lost: c(0, 0), far, bending, unsettled, settled_within: 4 };
        assert_eq!(
            agreement_figures(&a),
            "moves on the belief's way: 95.0 % of 200, beyond the window 75.0 % of 40, bending ways 25.0 % of 8, \
             not settled within 4 cells 20.0 % of 5"
        );
        assert_eq!(
            agreement_figures(&Agreement::default()),
            "moves on the belief's way: none with a way to their goal"
        );
    }
}
