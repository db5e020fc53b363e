//! Several seeds of one run: the figures' bands over seeds, the multi-seed curve and summary.

use std::fmt::Write as _;

use serde::{Deserialize, Serialize};

use super::summary::{Summary, TrainFigures, run_header};
use crate::agent::Algo;
use crate::train::{EvalStats, WindowStats};
use crate::world::env::{EnvKind, EvalSet, ObsEncoding};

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
    pub algo: Algo,
    /// The terrain as given ([`Summary::terrain`]).
    pub terrain: String,
    /// Fields trained on ([`Summary::fields`]).
    #[serde(default = "one")]
    pub fields: usize,
    /// The observation (absent before it was recorded).
    #[serde(default)]
    pub obs: Option<ObsEncoding>,
    /// The world trained in.
    pub env: EnvKind,
    /// The fields and goals of the evaluations ([`Summary::eval_set`]).
    #[serde(default)]
    pub eval_set: Option<EvalSet>,
    /// The seeds planned, in order (those without a summary in `per_seed` have not run yet).
    pub seeds: Vec<u64>,
    /// Episodes planned per seed.
    pub episodes_planned: u64,
    /// Environment steps over all seeds.
    pub env_steps: u64,
    /// Wall-clock seconds of the whole multi-seed run.
    pub wall_s: f64,
    /// Whether any seed was stopped early or has not run yet.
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
    /// The summary of the single-seed summaries `runs` (at least one) of a run planned for `seeds`,
    /// which took `wall_s` in all; it is interrupted when a seed was, or when a seed has no run yet.
    pub fn of(seeds: &[u64], runs: Vec<Summary>, wall_s: f64) -> Self {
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
            algo: first.algo,
            terrain: first.terrain.clone(),
            fields: first.fields,
            obs: first.obs,
            env: first.env,
            eval_set: first.eval_set.clone(),
            seeds: seeds.to_vec(),
            episodes_planned: first.episodes_planned,
            env_steps: runs.iter().map(|s| s.env_steps).sum(),
            wall_s,
            interrupted: runs.iter().any(|s| s.interrupted) || runs.len() < seeds.len(),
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
    let header = run_header(s.algo, s.obs, &s.terrain, s.fields, s.env);
    let _ = writeln!(t, "{header}, {} seeds, {:.1} s", s.seeds.len(), s.wall_s);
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
        if r.interrupted {
            let _ = writeln!(t, "        (interrupted at episode {} of {})", r.episodes, r.episodes_planned);
        }
    }
    let missing: Vec<String> =
        s.seeds.iter().filter(|&&seed| s.per_seed.iter().all(|r| r.seed != seed)).map(u64::to_string).collect();
    if !missing.is_empty() {
        let _ = writeln!(t, "  {:<6}not run yet", missing.join(", "));
    }
    let label = if s.interrupted || !missing.is_empty() { "mean*" } else { "mean" };
    row(&mut t, label.into(), &s.train, &s.eval, s.best_eval.as_ref());
    if s.interrupted || !missing.is_empty() {
        let _ = writeln!(t, "  * over the seeds that ran, not all of them to their end");
    }
    t
}

fn one() -> usize {
    1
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
