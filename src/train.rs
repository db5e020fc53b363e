//! Training: the DQN family (DQN, DQN-SHAPE, DQN-HER) on any [`Env`], read top to bottom.
//!
//! Per episode: reset with a random reachable goal, act ε-greedily until the goal, a collision or the
//! step limit; after every `train_freq` environment steps (once `learning_starts` have passed) draw a
//! batch from the replay buffer (relabelled by HER for `dqn-her`, shaped for `dqn-shape`) and take a
//! gradient step; every `target_update_interval` steps update the target network. The finished episode
//! goes into the replay buffer. Every `window` episodes the windowed rates are recorded, every
//! `eval_every` episodes the greedy policy is evaluated on every reachable goal, and once more at the end.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::agent::{Batch, Dqn, DqnState, QPolicy};
use crate::config::{Algo, TrainConfig};
use crate::env::{Env, Outcome, ResetOptions};
use crate::error::Error;
use crate::eval::{EvalReport, EvalStats, evaluate};
use crate::nn::Mlp;
use crate::replay::her::{self, Sample};
use crate::replay::{ReplayBuffer, Transition};

/// The training curve's figures over one window of episodes.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct WindowStats {
    /// Episodes done at the end of the window.
    pub episode: u64,
    /// Episodes in the window (the window size, or fewer for a last partial window).
    pub episodes: u64,
    /// Fraction of the window's episodes that reached the goal.
    pub success_rate: f64,
    /// Fraction that collided.
    pub collision_rate: f64,
    /// Fraction that timed out.
    pub timeout_rate: f64,
    /// Mean moves per episode.
    pub mean_steps: f64,
    /// ε at the end of the window.
    pub epsilon: f64,
    /// Mean Huber loss of the window's gradient steps (NaN before learning starts).
    pub loss: f64,
    /// Environment steps done at the end of the window.
    pub env_steps: u64,
}

/// Where training stands, reported after every episode.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Progress {
    /// Episodes done.
    pub episode: u64,
    /// Episodes planned.
    pub episodes: u64,
    /// Environment steps done.
    pub env_steps: u64,
    /// Current ε.
    pub epsilon: f64,
    /// Success rate of the last complete window (of the episodes so far before the first).
    pub window_success: f64,
    /// Seconds since training started.
    pub elapsed_s: f64,
}

/// Receives training events: progress display, checkpointing, recording.
pub trait TrainObserver {
    /// After every episode.
    fn on_episode(&mut self, _progress: &Progress) {}
    /// After every window of the training curve.
    fn on_window(&mut self, _window: &WindowStats) {}
    /// After every greedy evaluation (periodic and final), with the network evaluated.
    fn on_eval(&mut self, _episode: u64, _report: &EvalReport, _net: &Mlp) -> Result<(), Error> {
        Ok(())
    }
    /// After every periodic evaluation and when stopped early: the whole state of the run, from which
    /// [`train_from`] continues exactly.
    fn on_state(&mut self, _state: &TrainState) -> Result<(), Error> {
        Ok(())
    }
}

/// A training run between two episodes: everything needed to continue it as if it had not stopped.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrainState {
    /// The configuration it runs with.
    pub config: TrainConfig,
    /// The learner.
    pub agent: DqnState,
    /// The env's random streams ([`Env::random_state`]).
    pub env_random: Vec<u8>,
    /// Wall-clock seconds so far.
    pub elapsed_s: f64,
    /// Replay, random stream, counters and curves.
    pub run: RunLog,
}

/// What the training loop advances besides the learner: the replay buffer, the learner's random stream,
/// the counters and the curves so far.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunLog {
    /// The replay buffer.
    pub buffer: ReplayBuffer,
    /// The learner's random stream (exploration, replay sampling).
    pub rng: ChaCha8Rng,
    /// Episodes done.
    pub episodes: u64,
    /// Environment steps done.
    pub env_steps: u64,
    /// Episodes that reached the goal.
    pub successes: u64,
    /// The curve so far.
    pub windows: Vec<WindowStats>,
    /// The periodic evaluations so far.
    pub evals: Vec<(u64, EvalStats)>,
    window: WindowAcc,
}

impl TrainState {
    /// Writes the state to `path` (a compact binary encoding).
    pub fn save(&self, path: &std::path::Path) -> Result<(), Error> {
        let bytes =
            postcard::to_allocvec(self).map_err(|e| Error::Checkpoint { path: path.into(), reason: e.to_string() })?;
        std::fs::write(path, bytes).map_err(|e| crate::error::io_error(path, e))
    }

    /// Reads a state written by [`TrainState::save`].
    pub fn load(path: &std::path::Path) -> Result<Self, Error> {
        let bytes = std::fs::read(path).map_err(|e| crate::error::io_error(path, e))?;
        postcard::from_bytes(&bytes)
            .map_err(|e| Error::Checkpoint { path: path.into(), reason: format!("not a training state: {e}") })
    }
}

/// An observer that ignores everything.
pub struct Quiet;
impl TrainObserver for Quiet {}

/// What a training run produced.
#[derive(Clone, Debug)]
pub struct TrainRun {
    /// The configuration it ran with.
    pub config: TrainConfig,
    /// The final online Q-network.
    pub net: Mlp,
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
    /// Episodes that reached the goal.
    pub successes: u64,
    /// Gradient steps taken.
    pub updates: u64,
    /// Wall-clock seconds.
    pub wall_s: f64,
    /// Whether training stopped early on request.
    pub interrupted: bool,
}

/// Accumulates one window of episodes.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
struct WindowAcc {
    episodes: u64,
    successes: u64,
    collisions: u64,
    timeouts: u64,
    steps: u64,
    loss_sum: f64,
    loss_n: u64,
}

impl WindowAcc {
    fn add(&mut self, outcome: Outcome, steps: u32) {
        self.episodes += 1;
        self.steps += steps as u64;
        match outcome {
            Outcome::Success => self.successes += 1,
            Outcome::Collision => self.collisions += 1,
            Outcome::Timeout => self.timeouts += 1,
        }
    }

    fn finish(&mut self, episode: u64, epsilon: f64, env_steps: u64) -> WindowStats {
        let n = self.episodes.max(1) as f64;
        let w = WindowStats {
            episode,
            episodes: self.episodes,
            success_rate: self.successes as f64 / n,
            collision_rate: self.collisions as f64 / n,
            timeout_rate: self.timeouts as f64 / n,
            mean_steps: self.steps as f64 / n,
            epsilon,
            loss: if self.loss_n > 0 { self.loss_sum / self.loss_n as f64 } else { f64::NAN },
            env_steps,
        };
        *self = Self::default();
        w
    }
}

/// Trains `cfg.algo` in `env` for `cfg.episodes` episodes, or until `stop` is set (checked between
/// episodes; the run then ends with its final evaluation, marked interrupted).
pub fn train(
    env: &mut dyn Env,
    cfg: &TrainConfig,
    observer: &mut dyn TrainObserver,
    stop: &AtomicBool,
) -> Result<TrainRun, Error> {
    train_from(env, cfg, None, observer, stop)
}

/// [`train`], continuing from `state` when given (a run stopped early, or one to extend: `cfg` must be
/// the state's configuration, but for a larger `episodes`).
pub fn train_from(
    env: &mut dyn Env,
    cfg: &TrainConfig,
    state: Option<TrainState>,
    observer: &mut dyn TrainObserver,
    stop: &AtomicBool,
) -> Result<TrainRun, Error> {
    cfg.validate()?;
    let started = Instant::now();
    let d = &cfg.dqn;
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
    let mut agent = Dqn::new(d.clone(), env.obs_dim(), env.n_actions(), &mut rng);
    let mut st = RunLog {
        buffer: ReplayBuffer::new(d.buffer_size),
        rng,
        episodes: 0,
        env_steps: 0,
        successes: 0,
        windows: Vec::new(),
        evals: Vec::new(),
        window: WindowAcc::default(),
    };
    let mut elapsed_before = 0.0;
    if let Some(s) = state {
        let saved = TrainConfig { episodes: cfg.episodes, ..s.config.clone() };
        if saved != *cfg {
            return Err(Error::Config(
                "the configuration differs from the saved run's (only episodes may change)".into(),
            ));
        }
        if s.run.episodes > cfg.episodes {
            return Err(Error::Config(format!(
                "the saved run has {} episodes done, more than {}",
                s.run.episodes, cfg.episodes
            )));
        }
        agent.restore(s.agent)?;
        env.set_random_state(&s.env_random)?;
        (st, elapsed_before) = (s.run, s.elapsed_s);
    }
    let her_cfg = (cfg.algo == Algo::DqnHer).then_some(&cfg.her);
    let shape = (cfg.algo == Algo::DqnShape).then_some(&cfg.shape);

    let mut x = vec![0.0; env.obs_dim()];
    let mut episode: Vec<Transition> = Vec::with_capacity(env.task().step_limit as usize);
    let mut samples: Vec<Sample> = Vec::with_capacity(d.batch_size);
    let mut batch = Batch::default();
    let mut interrupted = false;
    let elapsed = |started: &Instant| elapsed_before + started.elapsed().as_secs_f64();
    let snapshot = |agent: &Dqn, env: &dyn Env, st: &RunLog, elapsed_s: f64| TrainState {
        config: cfg.clone(),
        agent: agent.state(),
        env_random: env.random_state(),
        elapsed_s,
        run: st.clone(),
    };

    while st.episodes < cfg.episodes {
        if stop.load(Ordering::Relaxed) {
            interrupted = true;
            let state = snapshot(&agent, &*env, &st, elapsed(&started));
            observer.on_state(&state)?;
            break;
        }
        let progress = st.episodes as f64 / cfg.episodes as f64;
        let epsilon = d.epsilon(progress);
        agent.set_learning_rate(d.learning_rate(progress));
        let mut obs = env.reset(ResetOptions::default())?;
        episode.clear();
        let (outcome, steps) = loop {
            env.encode(&obs, &mut x);
            let action = agent.act(&x, epsilon, &mut st.rng);
            let step = env.step(action);
            episode.push(Transition { obs, action: action as u32, next: step.obs.agent, info: step.info });
            st.env_steps += 1;

            if st.env_steps >= d.learning_starts && st.env_steps.is_multiple_of(d.train_freq) && !st.buffer.is_empty() {
                for _ in 0..d.gradient_steps {
                    her::sample(&st.buffer, her_cfg, &*env, d.batch_size, &mut st.rng, &mut samples);
                    batch.clear();
                    for s in &samples {
                        let bonus = shape.map_or(0.0, |sh| sh.bonus(&s.obs, &s.next, d.gamma));
                        batch.push(&*env, s, s.reward + bonus);
                    }
                    st.window.loss_sum += agent.learn(&batch) as f64;
                    st.window.loss_n += 1;
                }
            }
            if st.env_steps.is_multiple_of(d.target_update_interval) {
                agent.update_target();
            }
            obs = step.obs;
            if let Some(outcome) = step.outcome() {
                break (outcome, step.info.steps);
            }
        };
        st.buffer.push_episode(&episode);
        st.episodes += 1;
        st.successes += (outcome == Outcome::Success) as u64;
        st.window.add(outcome, steps);
        if st.window.episodes == cfg.window {
            let w = st.window.finish(st.episodes, epsilon, st.env_steps);
            observer.on_window(&w);
            st.windows.push(w);
        }
        let window_success = st.windows.last().map_or(st.successes as f64 / st.episodes as f64, |w| w.success_rate);
        observer.on_episode(&Progress {
            episode: st.episodes,
            episodes: cfg.episodes,
            env_steps: st.env_steps,
            epsilon,
            window_success,
            elapsed_s: elapsed(&started),
        });
        if cfg.eval_every > 0 && st.episodes.is_multiple_of(cfg.eval_every) && st.episodes < cfg.episodes {
            let report = evaluate(env, &mut QPolicy::new(agent.network().clone()), None)?;
            observer.on_eval(st.episodes, &report, agent.network())?;
            st.evals.push((st.episodes, report.stats));
            let state = snapshot(&agent, &*env, &st, elapsed(&started));
            observer.on_state(&state)?;
        }
    }
    if st.window.episodes > 0 {
        let w = st.window.finish(st.episodes, d.epsilon(st.episodes as f64 / cfg.episodes as f64), st.env_steps);
        observer.on_window(&w);
        st.windows.push(w);
    }
    let final_eval = evaluate(env, &mut QPolicy::new(agent.network().clone()), None)?;
    observer.on_eval(st.episodes, &final_eval, agent.network())?;
    st.evals.push((st.episodes, final_eval.stats));
    Ok(TrainRun {
        config: cfg.clone(),
        net: agent.network().clone(),
        windows: st.windows,
        evals: st.evals,
        final_eval,
        episodes: st.episodes,
        env_steps: st.env_steps,
        successes: st.successes,
        updates: agent.updates(),
        wall_s: elapsed(&started),
        interrupted,
    })
}
