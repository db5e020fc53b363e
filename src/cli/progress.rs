//! Progress on the terminal, and Ctrl-C.

use std::io::IsTerminal;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use indicatif::{ProgressBar, ProgressStyle};
use marsnav::output::eval_figures;
use marsnav::train::{Progress, TrainObserver};

/// Set by the first Ctrl-C (training stops after the episode, writing its checkpoint and results);
/// a second Ctrl-C exits at once.
pub(super) fn interrupt_flag() -> Arc<AtomicBool> {
    let flag = Arc::new(AtomicBool::new(false));
    let f = flag.clone();
    let _ = ctrlc::set_handler(move || {
        if f.swap(true, Ordering::SeqCst) {
            std::process::exit(130);
        }
        eprintln!("\nstopping after this episode (Ctrl-C again to quit at once)…");
    });
    flag
}

/// A progress bar on a terminal, a plain line every 5 % otherwise.
pub(super) struct ProgressDisplay {
    bar: Option<ProgressBar>,
    every: u64,
    /// Put before plain lines (the seed, in multi-seed runs).
    label: String,
    /// Print the periodic evaluations.
    evals: bool,
}

impl ProgressDisplay {
    pub(super) fn new(episodes: u64) -> Self {
        let bar = std::io::stderr().is_terminal().then(|| Self::bar(episodes, "{elapsed_precise} "));
        Self { bar, every: (episodes / 20).max(1), label: String::new(), evals: true }
    }

    /// One job's bar among others.
    pub(super) fn labelled(episodes: u64, label: &str, bars: &indicatif::MultiProgress) -> Self {
        let bar = std::io::stderr()
            .is_terminal()
            .then(|| bars.add(Self::bar(episodes, &format!("{label} {{elapsed_precise}} "))));
        Self { bar, every: (episodes / 20).max(1), label: format!("{label}: "), evals: true }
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
}

impl TrainObserver for ProgressDisplay {
    fn on_episode(&mut self, p: &Progress) {
        let msg = format!(
            "success {:5.1} %  ε {:.3}  {:.0} steps/s",
            100.0 * p.window_success,
            p.epsilon,
            p.env_steps as f64 / p.elapsed_s.max(1e-9)
        );
        match &self.bar {
            Some(bar) => {
                bar.set_position(p.episode);
                if p.episode.is_multiple_of(50) || p.episode == p.episodes {
                    bar.set_message(msg);
                }
            }
            None if p.episode.is_multiple_of(self.every) => {
                eprintln!("{}episode {}/{}  {msg}", self.label, p.episode, p.episodes)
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
