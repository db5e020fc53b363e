//! Progress on the terminal, and Ctrl-C (SIGINT) and SIGTERM.

use std::io::IsTerminal;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicI32, Ordering};

use indicatif::{ProgressBar, ProgressStyle};
use marsnav::output::eval_figures;
use marsnav::train::{Progress, TrainObserver};

/// The signal that stopped the command (its number), 0 while none has.
static STOPPED_BY: AtomicI32 = AtomicI32::new(0);

/// Set by the first Ctrl-C or SIGTERM (what schedulers send before they kill a job): training stops after
/// the episode, writing its checkpoint and results; a second signal exits at once.
pub(super) fn interrupt_flag() -> Arc<AtomicBool> {
    let flag = Arc::new(AtomicBool::new(false));
    let f = flag.clone();
    #[cfg(unix)]
    {
        use signal_hook::consts::{SIGINT, SIGTERM};
        if let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM]) {
            std::thread::spawn(move || {
                for signal in signals.forever() {
                    if f.swap(true, Ordering::SeqCst) {
                        std::process::exit(128 + signal);
                    }
                    STOPPED_BY.store(signal, Ordering::SeqCst);
                    let what = if signal == SIGTERM { "terminated" } else { "Ctrl-C" };
                    eprintln!("\n{what}: stopping after this episode (again to quit at once)…");
                }
            });
        }
    }
    flag
}

/// The signal that stopped the command, if one did: the command then exits with 128 + its number
/// (130 for Ctrl-C, 143 for SIGTERM), the shells' convention, after writing what it writes.
pub(super) fn stopped_by() -> Option<i32> {
    Some(STOPPED_BY.load(Ordering::SeqCst)).filter(|&s| s != 0)
}

/// A long step under way (a large field being generated): a spinner with the elapsed time on a terminal,
/// one note line otherwise; cleared when dropped.
pub(super) struct Working(Option<ProgressBar>);

impl Working {
    /// Says that `what` has begun.
    pub(super) fn start(what: &str) -> Self {
        if !std::io::stderr().is_terminal() {
            eprintln!("note: {what} …");
            return Self(None);
        }
        let bar = ProgressBar::new_spinner();
        bar.set_style(ProgressStyle::with_template("{spinner} {msg} {elapsed}").expect("a valid template"));
        bar.set_message(what.to_string());
        bar.enable_steady_tick(std::time::Duration::from_millis(120));
        Self(Some(bar))
    }

    /// Says what the step is at now: the spinner's message on a terminal, nothing otherwise.
    pub(super) fn say(&self, what: &str) {
        if let Some(bar) = &self.0 {
            bar.set_message(what.to_string());
        }
    }
}

impl Drop for Working {
    fn drop(&mut self) {
        if let Some(bar) = &self.0 {
            bar.finish_and_clear();
        }
    }
}

/// A progress bar on a terminal, a plain line every 5 % otherwise: episodes, their rate and the time
/// left, the training success over the last 100 episodes, the latest greedy evaluation, ε and env steps
/// per second.
pub(super) struct ProgressDisplay {
    bar: Option<ProgressBar>,
    every: u64,
    /// Put before plain lines (the seed, in multi-seed runs).
    label: String,
    /// Print the periodic evaluations.
    evals: bool,
    /// The last 100 task episodes' successes, oldest first.
    recent: std::collections::VecDeque<bool>,
    /// The latest evaluation: episode and success.
    last_eval: Option<(u64, f64)>,
    /// Episodes done and seconds elapsed when this display started (a resumed run's earlier part).
    start: Option<(u64, f64)>,
}

/// Episodes in the moving training success.
const RECENT: usize = 100;

impl ProgressDisplay {
    pub(super) fn new(episodes: u64) -> Self {
        let bar = std::io::stderr().is_terminal().then(|| Self::bar(episodes, "{elapsed_precise} "));
        Self::with(bar, episodes, String::new())
    }

    /// One job's bar among others.
    pub(super) fn labelled(episodes: u64, label: &str, bars: &indicatif::MultiProgress) -> Self {
        let bar = std::io::stderr()
            .is_terminal()
            .then(|| bars.add(Self::bar(episodes, &format!("{label} {{elapsed_precise}} "))));
        Self::with(bar, episodes, format!("{label}: "))
    }

    fn with(bar: Option<ProgressBar>, episodes: u64, label: String) -> Self {
        let recent = std::collections::VecDeque::with_capacity(RECENT);
        Self { bar, every: (episodes / 20).max(1), label, evals: true, recent, last_eval: None, start: None }
    }

    /// Without a line per periodic evaluation (many jobs at once).
    pub(super) fn quiet_evals(mut self) -> Self {
        self.evals = false;
        self.every = self.every.max(self.every * 4);
        self
    }

    fn bar(episodes: u64, prefix: &str) -> ProgressBar {
        let bar = ProgressBar::new(episodes);
        bar.set_style(
            ProgressStyle::with_template(&format!("{prefix}[{{bar:30}}] {{pos}}/{{len}} episodes  {{msg}}"))
                .expect("valid template")
                .progress_chars("=> "),
        );
        bar
    }

    pub(super) fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }

    /// The figures after `p`: success over the last episodes, the latest evaluation, ε, the rates and
    /// the time left.
    fn message(&self, p: &Progress) -> String {
        let recent = if self.recent.is_empty() {
            "—".to_string()
        } else {
            let ok = self.recent.iter().filter(|&&s| s).count();
            format!("{:.1} %", 100.0 * ok as f64 / self.recent.len() as f64)
        };
        let eval = self.last_eval.map_or("—".to_string(), |(e, s)| format!("{:.1} % at {e}", 100.0 * s));
        let (e0, t0) = self.start.unwrap_or((0, 0.0));
        let per_s = (p.episode - e0) as f64 / (p.elapsed_s - t0).max(1e-9);
        let eta = if per_s > 0.0 { duration((p.episodes - p.episode) as f64 / per_s) } else { "—".into() };
        format!(
            "success {recent} (last {})  eval {eval}  ε {:.3}  {:.1} episodes/s  {:.0} steps/s  ETA {eta}",
            self.recent.len().max(1),
            p.epsilon,
            per_s,
            p.env_steps as f64 / p.elapsed_s.max(1e-9)
        )
    }
}

/// Seconds as `1h02m`, `3m07s` or `42s`.
fn duration(s: f64) -> String {
    let s = s.round() as u64;
    match (s / 3600, s / 60 % 60, s % 60) {
        (0, 0, sec) => format!("{sec}s"),
        (0, m, sec) => format!("{m}m{sec:02}s"),
        (h, m, _) => format!("{h}h{m:02}m"),
    }
}

impl TrainObserver for ProgressDisplay {
    fn on_episode(&mut self, p: &Progress) {
        if self.start.is_none() {
            // Rates count from where this display began: the run's start, or where a resumed run was.
            self.start = Some(if p.episode <= 1 { (0, 0.0) } else { (p.episode, p.elapsed_s) });
        }
        if !p.practice {
            if self.recent.len() == RECENT {
                self.recent.pop_front();
            }
            self.recent.push_back(p.success);
        }
        match &self.bar {
            Some(bar) => {
                bar.set_position(p.episode);
                if p.episode.is_multiple_of(10) || p.episode == p.episodes {
                    bar.set_message(self.message(p));
                }
            }
            None if p.episode.is_multiple_of(self.every) => {
                eprintln!("{}episode {}/{}  {}", self.label, p.episode, p.episodes, self.message(p))
            }
            None => {}
        }
    }

    fn on_eval(
        &mut self,
        episode: u64,
        r: &marsnav::train::EvalReport,
        _nets: &[marsnav::agent::nn::Mlp],
    ) -> marsnav::Result<()> {
        self.last_eval = Some((episode, r.stats.success_rate));
        if !self.evals {
            return Ok(());
        }
        let line =
            format!("{}eval at episode {episode} ({} goals): {}", self.label, r.stats.goals, eval_figures(&r.stats));
        match &self.bar {
            Some(bar) => bar.println(line),
            None => eprintln!("{line}"),
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_line_says_the_moving_success_the_eval_the_rate_and_the_time_left() {
        let mut d = ProgressDisplay::with(None, 1000, String::new());
        let p = |episode: u64, success: bool| Progress {
            episode,
            episodes: 1000,
            env_steps: 10 * episode,
            epsilon: 0.5,
            window_success: 0.0,
            elapsed_s: episode as f64 / 10.0,
            success,
            practice: false,
        };
        for e in 1..=150 {
            d.on_episode(&p(e, e > 100));
        }
        let m = d.message(&p(150, true));
        assert!(m.starts_with("success 50.0 % (last 100)  eval —"), "{m}");
        assert!(m.contains("10.0 episodes/s") && m.contains("100 steps/s") && m.contains("ETA 1m25s"), "{m}");
        let report = marsnav::train::EvalReport {
            stats: marsnav::train::EvalStats { success_rate: 0.9, goals: 10, ..Default::default() },
            episodes: Vec::new(),
        };
        d.on_eval(150, &report, &[]).unwrap();
        assert!(d.message(&p(150, true)).contains("eval 90.0 % at 150"));
        assert_eq!((duration(42.0), duration(187.0), duration(3725.0)), ("42s".into(), "3m07s".into(), "1h02m".into()));
    }
}
