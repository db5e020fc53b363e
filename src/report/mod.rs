//! Results as files a script can read: `summary.json`, the per-window `curve.csv`, `eval.csv` of the
//! periodic evaluations, and the `curve.png` plot.

mod plot;

pub use plot::{Series, plot_bands, plot_comparison, plot_curve, plot_field, plot_transfer};

use std::fmt::Write as _;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::{Error, io_error};
use crate::eval::EvalStats;
use crate::train::{TrainRun, WindowStats};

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
    pub algo: String,
    /// The terrain's name.
    pub terrain: String,
    /// The world trained in: `grid` or `physics`.
    pub env: String,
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
    /// The summary of `run` on terrain `terrain` in world `env`.
    pub fn of(run: &TrainRun, terrain: &str, env: &str) -> Self {
        Self {
            marsnav_version: env!("CARGO_PKG_VERSION").to_string(),
            algo: run.config.algo.name().to_string(),
            terrain: terrain.to_string(),
            env: env.to_string(),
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
        }
    }
}

/// Writes `value` as pretty JSON to `path`.
pub fn write_json(path: &Path, value: &impl Serialize) -> Result<(), Error> {
    let text = serde_json::to_string_pretty(value).expect("results serialise");
    std::fs::write(path, text + "\n").map_err(|e| io_error(path, e))
}

/// The training curve as CSV, one row per window.
pub fn curve_csv(windows: &[WindowStats]) -> String {
    let mut s = String::from(
        "episode,episodes,success_rate,collision_rate,timeout_rate,mean_steps,epsilon,loss,env_steps,subgoal_rate\n",
    );
    // NaN (no gradient step yet; no subgoals for a flat learner) as an empty field.
    let field = |v: f64, digits: usize| if v.is_nan() { String::new() } else { format!("{v:.digits$}") };
    for w in windows {
        writeln!(
            s,
            "{},{},{:.4},{:.4},{:.4},{:.3},{:.4},{},{},{}",
            w.episode,
            w.episodes,
            w.success_rate,
            w.collision_rate,
            w.timeout_rate,
            w.mean_steps,
            w.epsilon,
            field(w.loss, 6),
            w.env_steps,
            field(w.subgoal_rate, 4)
        )
        .expect("writing to a string");
    }
    s
}

/// The periodic greedy evaluations as CSV.
pub fn eval_csv(evals: &[(u64, EvalStats)]) -> String {
    let mut s = String::from("episode,success_rate,collision_rate,timeout_rate,mean_steps,spl,goals\n");
    for (e, v) in evals {
        writeln!(
            s,
            "{e},{:.4},{:.4},{:.4},{:.3},{:.4},{}",
            v.success_rate, v.collision_rate, v.timeout_rate, v.mean_steps, v.spl, v.goals
        )
        .expect("writing to a string");
    }
    s
}

/// Writes `text` to `path`.
pub fn write_text(path: &Path, text: &str) -> Result<(), Error> {
    std::fs::write(path, text).map_err(|e| io_error(path, e))
}

/// A table of a summary for people.
pub fn summary_table(s: &Summary) -> String {
    let pct = |v: f64| format!("{:5.1} %", 100.0 * v);
    let mut t = String::new();
    let _ = writeln!(t, "{} on {} ({} world), seed {}", s.algo, s.terrain, s.env, s.seed);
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
    t.push_str(&eval_table(&s.eval));
    if let Some(b) = s.best_eval.filter(|b| b.episode != s.episodes) {
        let _ = writeln!(t, "  best eval, at episode {} (policy-best/): {}", b.episode, eval_figures(&b.stats));
    }
    t
}

/// A table line of greedy-evaluation figures for people.
pub fn eval_table(e: &EvalStats) -> String {
    format!("  greedy eval over {} goals: {}\n", e.goals, eval_figures(e))
}

/// The transfer check side by side, for people.
pub fn transfer_table(r: &crate::transfer::TransferReport) -> String {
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
    t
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

#[cfg(test)]
mod tests {
    use super::*;

    fn w(episode: u64, episodes: u64, success: f64) -> WindowStats {
        WindowStats {
            episode,
            episodes,
            success_rate: success,
            collision_rate: 1.0 - success,
            timeout_rate: 0.0,
            mean_steps: 5.0,
            epsilon: 0.1,
            loss: f64::NAN,
            env_steps: episode * 5,
            subgoal_rate: f64::NAN,
        }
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
    fn csv_has_a_header_and_a_row_per_window() {
        let csv = curve_csv(&[w(100, 100, 0.5), w(200, 100, 0.75)]);
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines.len(), 3);
        assert!(lines[0].starts_with("episode,episodes,success_rate"));
        assert!(lines[2].starts_with("200,100,0.7500,0.2500,"));
        assert!(lines[0].ends_with(",loss,env_steps,subgoal_rate"));
        // NaN figures (no gradient step yet, no subgoals) are empty fields.
        assert!(lines[1].ends_with(",,500,"), "{}", lines[1]);
        let hier = curve_csv(&[WindowStats { subgoal_rate: 0.625, ..w(100, 100, 0.5) }]);
        assert!(hier.lines().nth(1).unwrap().ends_with(",500,0.6250"));
    }
}

/// Mean, minimum and maximum of one figure over seeds.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Band {
    /// Mean over seeds.
    pub mean: f64,
    /// Lowest seed.
    pub min: f64,
    /// Highest seed.
    pub max: f64,
}

impl Band {
    /// The band of `values` (at least one); NaN throughout if any is NaN.
    pub fn of(values: impl IntoIterator<Item = f64>) -> Self {
        let (mut n, mut sum, mut min, mut max) = (0usize, 0.0, f64::INFINITY, f64::NEG_INFINITY);
        for v in values {
            n += 1;
            sum += v;
            min = min.min(v);
            max = max.max(v);
        }
        if sum.is_nan() {
            // A seed without the figure: the band has none either (min and max would skip the NaN).
            return Self { mean: f64::NAN, min: f64::NAN, max: f64::NAN };
        }
        Self { mean: sum / n.max(1) as f64, min, max }
    }
}

/// One window of the training curve over seeds.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct WindowBand {
    /// Episodes done at the end of the window.
    pub episode: u64,
    /// Success rate.
    pub success: Band,
    /// Collision rate.
    pub collision: Band,
    /// Timeout rate.
    pub timeout: Band,
    /// Mean steps per episode.
    pub mean_steps: Band,
    /// Fraction of level 1's subgoals reached (NaN throughout for the flat algorithms).
    pub subgoal: Band,
}

/// The curves of several seeds, window by window, as far as every seed got.
pub fn aggregate_windows(curves: &[&[WindowStats]]) -> Vec<WindowBand> {
    let n = curves.iter().map(|c| c.len()).min().unwrap_or(0);
    (0..n)
        .map(|i| {
            let col = |f: fn(&WindowStats) -> f64| Band::of(curves.iter().map(|c| f(&c[i])));
            WindowBand {
                episode: curves[0][i].episode,
                success: col(|w| w.success_rate),
                collision: col(|w| w.collision_rate),
                timeout: col(|w| w.timeout_rate),
                mean_steps: col(|w| w.mean_steps),
                subgoal: col(|w| w.subgoal_rate),
            }
        })
        .collect()
}

/// The curve over seeds as CSV: mean, min and max of every rate and of the mean steps, per window
/// (the subgoal rate's fields empty for the flat algorithms).
pub fn band_csv(bands: &[WindowBand]) -> String {
    let mut s = String::from("episode");
    for name in ["success_rate", "collision_rate", "timeout_rate", "mean_steps", "subgoal_rate"] {
        let _ = write!(s, ",{name}_mean,{name}_min,{name}_max");
    }
    s.push('\n');
    for b in bands {
        let _ = write!(s, "{}", b.episode);
        for band in [b.success, b.collision, b.timeout, b.mean_steps, b.subgoal] {
            if band.mean.is_nan() {
                s.push_str(",,,");
            } else {
                let _ = write!(s, ",{:.4},{:.4},{:.4}", band.mean, band.min, band.max);
            }
        }
        s.push('\n');
    }
    s
}

/// `summary.json` of a multi-seed run: the fields of a single run's [`Summary`] holding the mean over
/// seeds (counts summed), plus every seed's own summary.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SeedsSummary {
    /// Version of marsnav that wrote it.
    pub marsnav_version: String,
    /// The algorithm.
    pub algo: String,
    /// The terrain's name.
    pub terrain: String,
    /// The world trained in.
    pub env: String,
    /// The seeds, in order.
    pub seeds: Vec<u64>,
    /// Episodes planned per seed.
    pub episodes_planned: u64,
    /// Environment steps over all seeds.
    pub env_steps: u64,
    /// Wall-clock seconds of the whole multi-seed run.
    pub wall_s: f64,
    /// Whether any seed was stopped early.
    pub interrupted: bool,
    /// Training figures, mean over seeds.
    pub train: TrainFigures,
    /// Greedy evaluation figures, mean over seeds.
    pub eval: EvalStats,
    /// Each seed's best evaluation ([`Summary::best_eval`]), mean over seeds.
    #[serde(default)]
    pub best_eval: Option<EvalStats>,
    /// Every seed's summary.
    pub per_seed: Vec<Summary>,
}

impl SeedsSummary {
    /// The summary of the single-seed summaries `runs` (at least one), which took `wall_s` in all.
    pub fn of(runs: Vec<Summary>, wall_s: f64) -> Self {
        let mean = |f: fn(&Summary) -> f64| Band::of(runs.iter().map(f)).mean;
        let first = &runs[0];
        let train = TrainFigures {
            highest_success_rate: mean(|s| s.train.highest_success_rate),
            best_window_episode: mean(|s| s.train.best_window_episode as f64).round() as u64,
            average_success_rate: mean(|s| s.train.average_success_rate),
            collision_rate_at_best: mean(|s| s.train.collision_rate_at_best),
            timeout_rate_at_best: mean(|s| s.train.timeout_rate_at_best),
            mean_steps_at_best: mean(|s| s.train.mean_steps_at_best),
            final_window_success_rate: mean(|s| s.train.final_window_success_rate),
            subgoal_rate_at_best: runs
                .iter()
                .map(|s| s.train.subgoal_rate_at_best)
                .collect::<Option<Vec<f64>>>()
                .map(|r| Band::of(r).mean),
        };
        let mean_eval = |of: &[EvalStats]| {
            let mean = |f: fn(&EvalStats) -> f64| Band::of(of.iter().map(f)).mean;
            EvalStats {
                success_rate: mean(|e| e.success_rate),
                collision_rate: mean(|e| e.collision_rate),
                timeout_rate: mean(|e| e.timeout_rate),
                mean_steps: mean(|e| e.mean_steps),
                spl: mean(|e| e.spl),
                goals: of[0].goals,
            }
        };
        let eval = mean_eval(&runs.iter().map(|s| s.eval).collect::<Vec<_>>());
        let best: Option<Vec<EvalStats>> = runs.iter().map(|s| s.best_eval.map(|b| b.stats)).collect();
        let best_eval = best.map(|b| mean_eval(&b));
        Self {
            marsnav_version: first.marsnav_version.clone(),
            algo: first.algo.clone(),
            terrain: first.terrain.clone(),
            env: first.env.clone(),
            seeds: runs.iter().map(|s| s.seed).collect(),
            episodes_planned: first.episodes_planned,
            env_steps: runs.iter().map(|s| s.env_steps).sum(),
            wall_s,
            interrupted: runs.iter().any(|s| s.interrupted),
            train,
            eval,
            best_eval,
            per_seed: runs,
        }
    }
}

/// A table of a multi-seed summary for people: one line per seed, then the mean.
pub fn seeds_table(s: &SeedsSummary) -> String {
    let pct = |v: f64| format!("{:5.1} %", 100.0 * v);
    let mut t = String::new();
    let _ = writeln!(t, "{} on {} ({} world), {} seeds, {:.1} s", s.algo, s.terrain, s.env, s.seeds.len(), s.wall_s);
    let _ = writeln!(
        t,
        "  {:<6}{:>9}{:>10}{:>12}{:>14}{:>15}{:>8}{:>12}",
        "seed", "highest", "average", "coll@best", "timeout@best", "eval success", "SPL", "best eval"
    );
    let row = |t: &mut String, label: String, tr: &TrainFigures, e: &EvalStats, best: Option<&EvalStats>| {
        let _ = writeln!(
            t,
            "  {label:<6}{:>9}{:>10}{:>12}{:>14}{:>15}{:>8.3}{:>12}",
            pct(tr.highest_success_rate),
            pct(tr.average_success_rate),
            pct(tr.collision_rate_at_best),
            pct(tr.timeout_rate_at_best),
            pct(e.success_rate),
            e.spl,
            best.map_or("—".into(), |b| pct(b.success_rate))
        );
    };
    for r in &s.per_seed {
        row(&mut t, r.seed.to_string(), &r.train, &r.eval, r.best_eval.as_ref().map(|b| &b.stats));
    }
    row(&mut t, "mean".into(), &s.train, &s.eval, s.best_eval.as_ref());
    t
}

#[cfg(test)]
mod band_tests {
    use super::*;

    #[test]
    fn bands_cover_the_seeds_and_stop_at_the_shortest_curve() {
        let w = |episode, s| WindowStats {
            episode,
            episodes: 100,
            success_rate: s,
            collision_rate: 1.0 - s,
            timeout_rate: 0.0,
            mean_steps: 10.0 * s,
            epsilon: 0.1,
            loss: 0.0,
            env_steps: 0,
            subgoal_rate: f64::NAN,
        };
        let a = [w(100, 0.2), w(200, 0.6)];
        let b = [w(100, 0.4)];
        let bands = aggregate_windows(&[&a, &b]);
        assert_eq!(bands.len(), 1);
        let s = bands[0].success;
        assert!((s.mean - 0.3).abs() < 1e-12 && s.min == 0.2 && s.max == 0.4);
        assert!((bands[0].mean_steps.mean - 3.0).abs() < 1e-12);
        // Flat learners have no subgoal rate: its fields stay empty.
        assert!(bands[0].subgoal.mean.is_nan() && bands[0].subgoal.min.is_nan());
        let row = band_csv(&bands).lines().nth(1).unwrap().to_string();
        assert!(row.ends_with(",,,"), "{row}");
        let h = |g| WindowStats { subgoal_rate: g, ..w(100, 0.5) };
        let bands = aggregate_windows(&[&[h(0.5)], &[h(0.7)]]);
        let g = bands[0].subgoal;
        assert!((g.mean - 0.6).abs() < 1e-12 && g.min == 0.5 && g.max == 0.7);
        assert!(band_csv(&bands).lines().nth(1).unwrap().ends_with(",0.6000,0.5000,0.7000"));
    }
}
