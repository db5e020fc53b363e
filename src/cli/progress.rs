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
}

impl Drop for Working {
    fn drop(&mut self) {
        if let Some(bar) = &self.0 {
            bar.finish_and_clear();
        }
    }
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
