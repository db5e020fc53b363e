//! `curve.csv` and `eval.csv`: the training curve per window and the periodic evaluations.

use std::fmt::Write as _;

use crate::train::{EvalStats, WindowStats};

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

/// A window of `episodes` episodes ending at `episode` with success rate `success`, the rest collisions
/// (for the tests of the files that read curves).
#[cfg(test)]
pub(super) fn test_window(episode: u64, episodes: u64, success: f64) -> WindowStats {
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

#[cfg(test)]
mod tests {
    use super::test_window as w;
    use super::*;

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
