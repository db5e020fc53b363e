//! `curve.csv` and `eval.csv`: the training curve per window and the periodic evaluations.

use std::fmt::Write as _;

use crate::error::Error;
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

/// Reads what [`curve_csv`] wrote (`source` names it in errors); an empty field is NaN. Values come
/// back as written, to the digits of the file.
pub fn parse_curve_csv(text: &str, source: &str) -> Result<Vec<WindowStats>, Error> {
    let bad = |line: usize, why: String| Error::Config(format!("{source}: line {line}: {why}"));
    let mut lines = text.lines().enumerate();
    match lines.next() {
        Some((_, h)) if h.starts_with("episode,episodes,success_rate") => {}
        _ => return Err(bad(1, "not a training curve: the header is missing".into())),
    }
    let mut out = Vec::new();
    for (i, line) in lines.filter(|(_, l)| !l.trim().is_empty()) {
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != 10 {
            return Err(bad(i + 1, format!("expected 10 fields, got {}", f.len())));
        }
        let int = |k: usize| f[k].parse::<u64>().map_err(|e| bad(i + 1, format!("field {}: {e}", k + 1)));
        let num = |k: usize| -> Result<f64, Error> {
            if f[k].is_empty() {
                Ok(f64::NAN)
            } else {
                f[k].parse().map_err(|e| bad(i + 1, format!("field {}: {e}", k + 1)))
            }
        };
        out.push(WindowStats {
            episode: int(0)?,
            episodes: int(1)?,
            success_rate: num(2)?,
            collision_rate: num(3)?,
            timeout_rate: num(4)?,
            mean_steps: num(5)?,
            epsilon: num(6)?,
            loss: num(7)?,
            env_steps: int(8)?,
            subgoal_rate: num(9)?,
        });
    }
    Ok(out)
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

/// Reads what [`eval_csv`] wrote (`source` names it in errors): each evaluation's episode and figures,
/// to the digits of the file.
pub fn parse_eval_csv(text: &str, source: &str) -> Result<Vec<(u64, EvalStats)>, Error> {
    let bad = |line: usize, why: String| Error::Config(format!("{source}: line {line}: {why}"));
    let mut lines = text.lines().enumerate();
    match lines.next() {
        Some((_, h)) if h.starts_with("episode,success_rate,collision_rate") => {}
        _ => return Err(bad(1, "not an evaluation table: the header is missing".into())),
    }
    let mut out = Vec::new();
    for (i, line) in lines.filter(|(_, l)| !l.trim().is_empty()) {
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != 7 {
            return Err(bad(i + 1, format!("expected 7 fields, got {}", f.len())));
        }
        let num = |k: usize| f[k].parse::<f64>().map_err(|e| bad(i + 1, format!("field {}: {e}", k + 1)));
        let int = |k: usize| f[k].parse::<u64>().map_err(|e| bad(i + 1, format!("field {}: {e}", k + 1)));
        let stats = EvalStats {
            success_rate: num(1)?,
            collision_rate: num(2)?,
            timeout_rate: num(3)?,
            mean_steps: num(4)?,
            spl: num(5)?,
            goals: int(6)? as usize,
        };
        out.push((int(0)?, stats));
    }
    Ok(out)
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
    fn a_curve_reads_back_as_written() {
        let first = WindowStats { loss: f64::NAN, subgoal_rate: f64::NAN, ..w(100, 100, 0.25) };
        let second = WindowStats { loss: 0.125, subgoal_rate: 0.5, ..w(200, 100, 0.5) };
        let text = curve_csv(&[first, second]);
        let back = parse_curve_csv(&text, "c").unwrap();
        assert_eq!(curve_csv(&back), text);
        assert!(back[0].loss.is_nan() && back[1].loss == 0.125 && back[1].subgoal_rate == 0.5);
        let e = parse_curve_csv("episode,episodes,success_rate\n1,2\n", "c.csv").unwrap_err().to_string();
        assert!(e.contains("c.csv: line 2: expected 10 fields"), "{e}");
        assert!(parse_curve_csv("x", "c").is_err());
        assert!(parse_curve_csv(&text.replace("0.2500", "lots"), "c").is_err());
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
