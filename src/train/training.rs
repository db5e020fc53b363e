//! The training loop, top to bottom: restore or start, run episodes, evaluate now and then, finish.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use super::config::TrainConfig;
use super::curve::WindowStats;
use super::eval::{EvalReport, EvalStats};
use super::observer::TrainObserver;
use super::resolved::RunConfig;
use super::state::{BestPolicy, TrainState};
use super::trainer::Trainer;
use crate::agent::Acting;
use crate::agent::hierarchy::{HierSpec, greedy_policy};
use crate::agent::nn::Mlp;
use crate::agent::{Dqn, Policy};
use crate::error::Error;
use crate::world::env::Env;

/// Trains `cfg.algo` in `env` for `cfg.episodes` episodes, or until `stop` is set (checked between
/// episodes; the run then ends with its final evaluation, marked interrupted). The configuration is
/// checked and resolved first ([`TrainConfig::resolve`]).
pub fn train(
    env: &mut dyn Env,
    cfg: &TrainConfig,
    observer: &mut dyn TrainObserver,
    stop: &AtomicBool,
) -> Result<TrainRun, Error> {
    train_from(env, &cfg.resolve()?, None, observer, stop)
}

/// [`train`] with a resolved configuration, continuing from `state` when given (a run stopped early, or
/// one to extend: `cfg` must be the state's configuration, but for a larger `episodes`).
pub fn train_from(
    env: &mut dyn Env,
    cfg: &RunConfig,
    state: Option<TrainState>,
    observer: &mut dyn TrainObserver,
    stop: &AtomicBool,
) -> Result<TrainRun, Error> {
    let started = Instant::now();
    let mut t = Trainer::new(cfg, hierarchy_of(cfg, &*env)?, &*env)?;
    let elapsed_before = match state {
        Some(s) => t.restore(s, env, observer)?,
        None => 0.0,
    };
    let elapsed = || elapsed_before + started.elapsed().as_secs_f64();
    let mut interrupted = false;

    while t.st.episodes < cfg.episodes {
        if stop.load(Ordering::Relaxed) {
            interrupted = true;
            observer.on_state(&t.snapshot(&*env, elapsed()))?;
            break;
        }
        let epsilons = t.epsilons();
        let (practice, reset) = t.draw_reset(&*env);
        let sink = observer.train_sink(t.st.episodes + 1);
        let (outcome, steps, goal) = t.run_episode(env, reset, epsilons, sink)?;
        if let Some(level) = t.diverged {
            // Nothing of this run is saved past its last evaluation: that checkpoint stays the good one.
            let kept = t.st.evals.last().map(|&(episode, _)| episode);
            return Err(Error::Diverged { level, episode: t.st.episodes, kept });
        }
        if let Some(window) = t.count(practice, outcome, steps, goal, epsilons.0) {
            observer.on_window(&window);
        }
        observer.on_episode(&t.progress(epsilons.0, elapsed(), outcome, practice));
        let episodes = t.st.episodes;
        if cfg.eval_every > 0 && episodes.is_multiple_of(cfg.eval_every) && episodes < cfg.episodes {
            t.evaluate_and_note(env, observer)?;
            observer.on_state(&t.snapshot(&*env, elapsed()))?;
        }
    }
    if !interrupted {
        // The state where the run ended, before its last partial window closes and its final evaluation:
        // `--resume --episodes N` extends it exactly as a run of N episodes from the start.
        observer.on_state(&t.snapshot(&*env, elapsed()))?;
    }
    if t.st.window.episodes > 0 {
        let window = t.close_window(cfg.dqn.epsilon(t.st.episodes as f64 / cfg.episodes as f64));
        observer.on_window(&window);
    }
    let (final_eval, nets) = t.evaluate_and_note(env, observer)?;
    let mut nets = nets.into_iter();
    Ok(TrainRun {
        config: cfg.config().clone(),
        acting: cfg.acting(),
        net: nets.next().expect("the low level"),
        high: nets.collect(),
        spec: t.stack.spec().clone(),
        updates: t.agents[0].updates(),
        high_updates: t.agents[1..].iter().map(Dqn::updates).collect(),
        windows: t.st.windows,
        evals: t.st.evals,
        final_eval,
        episodes: t.st.episodes,
        env_steps: t.st.env_steps,
        successes: t.st.successes,
        practice_episodes: t.st.practice_episodes,
        best: t.st.best,
        wall_s: elapsed(),
        interrupted,
    })
}

/// The hierarchy `cfg` trains on `env`'s task: its levels for `h-dqn` and `gdh-dqn`, the low level
/// alone for the others.
pub fn hierarchy_of(cfg: &TrainConfig, env: &dyn Env) -> Result<HierSpec, Error> {
    if cfg.algo.is_hierarchical() {
        // A pool of several sizes: resolved on its largest field, named on each field as it comes.
        let mut spec = HierSpec::resolve(&cfg.hier, cfg.dqn.gamma, coarse_scales(cfg), env.largest_task())?;
        // A local policy knows only what it sensed: its subgoals are judged on its window.
        spec.on_view = cfg.obs == crate::world::env::ObsEncoding::Local;
        Ok(spec)
    } else {
        Ok(HierSpec::flat())
    }
}

/// The coarse rings a run's observation holds: its sensing's for the local observation, none otherwise.
fn coarse_scales(cfg: &TrainConfig) -> u8 {
    if cfg.obs == crate::world::env::ObsEncoding::Local { cfg.sensing.scales } else { 0 }
}

/// What a training run produced.
#[derive(Clone, Debug)]
pub struct TrainRun {
    /// The configuration it ran with, resolved.
    pub config: TrainConfig,
    /// How its policies act.
    pub acting: Acting,
    /// The final online Q-network of the low level.
    pub net: Mlp,
    /// The final online Q-networks of the levels above, level 1 first.
    pub high: Vec<Mlp>,
    /// The hierarchy it trained (one level for the flat algorithms).
    pub spec: HierSpec,
    /// The training curve, one entry per window.
    pub windows: Vec<WindowStats>,
    /// Periodic greedy evaluations: (episodes done, figures); the final one last.
    pub evals: Vec<(u64, EvalStats)>,
    /// The final greedy evaluation, episode by episode.
    pub final_eval: EvalReport,
    /// Episodes run (fewer than planned when interrupted).
    pub episodes: u64,
    /// Environment steps run.
    pub env_steps: u64,
    /// Episodes of the task (not practice episodes) that reached the goal.
    pub successes: u64,
    /// Practice episodes among `episodes` ([`PracticeConfig`](super::PracticeConfig)).
    pub practice_episodes: u64,
    /// Gradient steps taken by the low level.
    pub updates: u64,
    /// Gradient steps taken by each level above, level 1 first.
    pub high_updates: Vec<u64>,
    /// Wall-clock seconds.
    pub wall_s: f64,
    /// Whether training stopped early on request.
    pub interrupted: bool,
    /// The best of its evaluations, with its networks.
    pub best: Option<BestPolicy>,
}

impl TrainRun {
    /// The greedy policy it learned.
    pub fn policy(&self, cells: usize) -> Box<dyn Policy> {
        greedy_policy(&self.spec, &self.net, &self.high, cells, self.acting())
    }

    /// How its policies act.
    pub fn acting(&self) -> Acting {
        self.acting
    }

    /// The greedy policy of its best evaluation (the final one when it has no other).
    pub fn best_policy(&self, cells: usize) -> Box<dyn Policy> {
        match &self.best {
            Some(b) => greedy_policy(&self.spec, &b.nets[0], &b.nets[1..], cells, self.acting()),
            None => self.policy(cells),
        }
    }
}
