//! Training: every algorithm of marsnav on any [`Env`], in one loop read top to bottom.
//!
//! The flat algorithms (DQN, DQN-SHAPE, DQN-HER) are the low level alone; H-DQN and GDH-DQN put the
//! levels of [`crate::agent::hierarchy`] above it. Per episode: reset with a random reachable goal; at
//! every move, let the [`OptionStack`] end the options that are over and choose new subgoals (ε-greedy
//! over the valid cells), then move ε-greedily towards the current subgoal (the goal itself for the flat
//! algorithms) until the goal, a collision or the step limit. Every level counts its own decisions:
//! after every `train_freq` of them (once `learning_starts` have passed) it draws a batch from its
//! replay buffer (relabelled by HER at the low level for `dqn-her` and `gdh-dqn`, shaped for
//! `dqn-shape`; relabelled as [`hindsight`] says at the high levels) and takes a gradient step, and every
//! `target_update_interval` it updates its target network. A level's episode (the moves under one
//! subgoal, the subgoals under one subgoal of the level above, or the whole episode) goes into its
//! buffer when it ends. Every `window` episodes the windowed rates are recorded, every `eval_every`
//! episodes the greedy policy is evaluated on every reachable goal, and once more at the end.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::agent::hierarchy::Discount;
use crate::agent::{
    Batch, Chooser, Dqn, DqnState, EndedOption, HierPolicy, HierSpec, OptionStack, Policy, QPolicy, ShapeConfig,
    SubgoalSpace,
};
use crate::config::{Algo, TrainConfig};
use crate::env::{Env, Observation, Outcome, ResetOptions, StepInfo, Task};
use crate::error::Error;
use crate::eval::{EpisodeSink, EvalReport, EvalStats, evaluate_with};
use crate::grid::{Cell, Grid};
use crate::nn::Mlp;
use crate::replay::her::{self, HerConfig, Sample};
use crate::replay::hindsight::{self, HighLearning, HighReward, OptionTransition, PathStep};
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
    /// Fraction of level 1's subgoals in the window's episodes that the moves reached (NaN for the flat
    /// algorithms): whether the low level delivers what the level above asks of it.
    pub subgoal_rate: f64,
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
    /// After every greedy evaluation (periodic and final), with the networks evaluated (level 0 first).
    fn on_eval(&mut self, _episode: u64, _report: &EvalReport, _nets: &[Mlp]) -> Result<(), Error> {
        Ok(())
    }
    /// After an evaluation that beats every one before it, and once as a resumed run starts (with the
    /// best of the run so far, which an evaluation after the saved state may have displaced).
    fn on_best(&mut self, _best: &BestPolicy) -> Result<(), Error> {
        Ok(())
    }
    /// Asked as training episode `episode` (1-based) starts: where to report its moves, if anywhere.
    fn train_sink(&mut self, _episode: u64) -> Option<&mut dyn EpisodeSink> {
        None
    }
    /// Asked as the evaluation after `episode` training episodes starts: where to report its episodes.
    fn eval_sink(&mut self, _episode: u64) -> Option<&mut dyn EpisodeSink> {
        None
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
    /// The learners, level 0 first.
    pub agents: Vec<DqnState>,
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
    /// The low level's replay buffer.
    pub buffer: ReplayBuffer,
    /// The replay buffers of the levels above, level 1 first.
    pub option_buffers: Vec<ReplayBuffer<OptionTransition>>,
    /// The episodes' paths, for the high levels' virtual options (GDH-DQN).
    pub paths: ReplayBuffer<PathStep>,
    /// Decisions taken by each level above the low one (level 1 first).
    pub decisions: Vec<u64>,
    /// The learner's random stream (exploration, replay sampling).
    pub rng: ChaCha8Rng,
    /// Episodes done.
    pub episodes: u64,
    /// Environment steps done.
    pub env_steps: u64,
    /// Episodes of the task (not practice episodes) that reached the goal.
    pub successes: u64,
    /// The curve so far.
    pub windows: Vec<WindowStats>,
    /// The periodic evaluations so far.
    pub evals: Vec<(u64, EvalStats)>,
    /// Per cell: the training moves that ended on it (novelty-weighted exploration).
    pub visits: Vec<u32>,
    /// Per cell: the running success estimate of the episodes with that goal (practice episodes).
    pub goal_success: Vec<f32>,
    /// Episodes that were practice episodes ([`PracticeConfig`]); the others follow the task.
    pub practice_episodes: u64,
    /// The best evaluation so far, with its networks.
    pub best: Option<BestPolicy>,
    window: WindowAcc,
}

/// The best greedy evaluation of a run and the networks evaluated: the evaluation with the highest
/// success over every reachable goal, the shortest paths among equals ([`EvalStats::beats`]), the
/// earliest among ties. An evaluation covers every reachable goal, so its figures are the policy's own
/// and choosing by them needs no held-out check.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BestPolicy {
    /// Training episodes done when it was evaluated.
    pub episode: u64,
    /// Its figures.
    pub stats: EvalStats,
    /// Its networks, level 0 first.
    pub nets: Vec<Mlp>,
}

impl RunLog {
    /// Records the evaluation of `nets` after the episodes done, and keeps them as the best when they
    /// beat every evaluation before.
    fn note_eval(&mut self, stats: EvalStats, nets: Vec<Mlp>, observer: &mut dyn TrainObserver) -> Result<(), Error> {
        self.evals.push((self.episodes, stats));
        if self.best.as_ref().is_none_or(|b| stats.beats(&b.stats)) {
            let best = BestPolicy { episode: self.episodes, stats, nets };
            observer.on_best(&best)?;
            self.best = Some(best);
        }
        Ok(())
    }
}

/// What a training state file begins with: the encoding is not self-describing, so a state written by a
/// release with other fields would otherwise decode into nonsense or fail with a bare decoding error.
const STATE_MAGIC: &[u8; 8] = b"MNSTATE\0";

impl TrainState {
    /// The layout of the state file this release writes and reads; raised whenever any type inside
    /// [`TrainState`] changes its fields. Files from before the header (format 1) have no magic.
    pub const FORMAT: u32 = 2;

    /// Writes the state to `path`: a header (magic and [`TrainState::FORMAT`]), then a compact binary
    /// encoding.
    pub fn save(&self, path: &std::path::Path) -> Result<(), Error> {
        let mut bytes = STATE_MAGIC.to_vec();
        bytes.extend_from_slice(&Self::FORMAT.to_le_bytes());
        postcard::to_extend(self, bytes)
            .map_err(|e| Error::Checkpoint { path: path.into(), reason: e.to_string() })
            .and_then(|bytes| std::fs::write(path, bytes).map_err(|e| crate::error::io_error(path, e)))
    }

    /// Reads a state written by [`TrainState::save`] of a release with the same [`TrainState::FORMAT`].
    pub fn load(path: &std::path::Path) -> Result<Self, Error> {
        let bytes = std::fs::read(path).map_err(|e| crate::error::io_error(path, e))?;
        let bad = |reason: String| Error::Checkpoint { path: path.into(), reason };
        let Some(rest) = bytes.strip_prefix(STATE_MAGIC) else {
            return Err(bad("not a training state of this release (an earlier release's, or another file)".into()));
        };
        let (format, body) = rest.split_first_chunk::<4>().ok_or_else(|| bad("truncated header".into()))?;
        match u32::from_le_bytes(*format) {
            Self::FORMAT => postcard::from_bytes(body).map_err(|e| bad(format!("not a training state: {e}"))),
            other => Err(bad(format!(
                "training state format {other}, this release reads format {}: resume it with the release that wrote it",
                Self::FORMAT
            ))),
        }
    }
}

/// Practice episodes: a share of the training episodes draws its goal towards the goals the run reaches
/// least often, instead of uniformly from the task's goal set (a curriculum over goals), and may start
/// anywhere (exploring starts). They train every level like any other episode; the training curve and
/// its rates count the task's episodes only, so that they stay comparable with runs without practice.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PracticeConfig {
    /// Share of the episodes that practise (0: none, every goal uniform as in the paper).
    pub fraction: f64,
    /// Step of each goal's running success estimate towards an episode's outcome on it.
    pub rate: f32,
    /// Lowest weight of a goal in the practice draw (a goal estimated as always reached keeps this).
    pub floor: f32,
    /// Whether a practice episode starts from a cell drawn uniformly among the reachable ones (the task's
    /// start included, its goal not) instead of the task's start: experience around the far goals from
    /// every side, where episodes from the start seldom get. Such episodes leave the goals' success
    /// estimates alone, which are the task's. Without practice episodes (`fraction` 0) it changes nothing.
    pub random_start: bool,
}

impl Default for PracticeConfig {
    fn default() -> Self {
        Self { fraction: 0.0, rate: 0.2, floor: 0.02, random_start: false }
    }
}

impl PracticeConfig {
    /// Checks ranges.
    pub fn validate(&self) -> Result<(), Error> {
        if !(0.0..1.0).contains(&self.fraction) {
            return Err(Error::Config(format!(
                "practice.fraction must lie in [0, 1) (some episodes must follow the task), got {}",
                self.fraction
            )));
        }
        if !(self.rate > 0.0 && self.rate <= 1.0) {
            return Err(Error::Config(format!("practice.rate must lie in (0, 1], got {}", self.rate)));
        }
        if !(self.floor > 0.0 && self.floor <= 1.0) {
            return Err(Error::Config(format!("practice.floor must lie in (0, 1], got {}", self.floor)));
        }
        Ok(())
    }

    /// A practice goal among `goals`: drawn with weight `1 − s` (at least [`floor`](Self::floor)), `s`
    /// the goal's running success estimate in `estimate` (per cell of `grid`; 0 for a goal never tried).
    pub fn goal(&self, goals: &[Cell], grid: &Grid, estimate: &[f32], rng: &mut impl rand::Rng) -> Cell {
        let weight = |c: &Cell| (1.0f32 - estimate[grid.index(*c)]).max(self.floor) as f64;
        let total: f64 = goals.iter().map(weight).sum();
        let mut r = rng.random_range(0.0..total);
        for c in goals {
            let w = weight(c);
            if r < w {
                return *c;
            }
            r -= w;
        }
        *goals.last().expect("a task has goals")
    }

    /// A practice start for an episode towards `goal`: uniform among `goals` and `start` (the task's
    /// goal set and its start), other than `goal`.
    pub fn start(&self, goals: &[Cell], start: Cell, goal: Cell, rng: &mut impl rand::Rng) -> Cell {
        // `goals` holds every reachable cell but the start: index `goals.len()` stands for the start.
        loop {
            let i = rng.random_range(0..=goals.len());
            let cell = goals.get(i).copied().unwrap_or(start);
            if cell != goal {
                return cell;
            }
        }
    }

    /// Moves `goal`'s estimate in `estimate` towards an episode's outcome on it.
    pub fn update(&self, estimate: &mut [f32], grid: &Grid, goal: Cell, success: bool) {
        let s = &mut estimate[grid.index(goal)];
        *s += self.rate * (success as u8 as f32 - *s);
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
    /// Practice episodes among `episodes` ([`PracticeConfig`]).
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
        greedy_policy(&self.spec, &self.net, &self.high, cells)
    }

    /// The greedy policy of its best evaluation (the final one when it has no other).
    pub fn best_policy(&self, cells: usize) -> Box<dyn Policy> {
        match &self.best {
            Some(b) => greedy_policy(&self.spec, &b.nets[0], &b.nets[1..], cells),
            None => self.policy(cells),
        }
    }
}

/// The greedy policy of the networks of every level (`high`: level 1 first) under `spec`.
pub fn greedy_policy(spec: &HierSpec, low: &Mlp, high: &[Mlp], cells: usize) -> Box<dyn Policy> {
    if spec.levels == 1 {
        return Box::new(QPolicy::new(low.clone()));
    }
    let nets = std::iter::once(low).chain(high).cloned().collect();
    Box::new(HierPolicy::new(spec.clone(), nets, cells))
}

/// Level 1's subgoals of one episode: how many it chose (counted as each ends), how many the moves reached.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct SubgoalCount {
    chosen: u64,
    reached: u64,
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
    subgoals: u64,
    subgoals_reached: u64,
}

impl WindowAcc {
    fn add(&mut self, outcome: Outcome, steps: u32, subgoals: SubgoalCount) {
        self.episodes += 1;
        self.steps += steps as u64;
        self.subgoals += subgoals.chosen;
        self.subgoals_reached += subgoals.reached;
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
            subgoal_rate: if self.subgoals > 0 {
                self.subgoals_reached as f64 / self.subgoals as f64
            } else {
                f64::NAN
            },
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

/// The hierarchy `cfg` trains on `env`'s task: its levels for `h-dqn` and `gdh-dqn`, the low level
/// alone for the others.
pub fn hierarchy_of(cfg: &TrainConfig, env: &dyn Env) -> Result<HierSpec, Error> {
    if cfg.algo.is_hierarchical() {
        HierSpec::resolve(&cfg.hier, cfg.dqn.gamma, env.task())
    } else {
        Ok(HierSpec::flat())
    }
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
    let spec = hierarchy_of(cfg, &*env)?;
    let mut t = Trainer::new(cfg, spec, &*env);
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
        if s.agents.len() != t.agents.len() || s.run.option_buffers.len() + 1 != t.agents.len() {
            return Err(Error::Config(format!(
                "the saved run has {} levels, this configuration {}",
                s.agents.len(),
                t.agents.len()
            )));
        }
        for (agent, saved) in t.agents.iter_mut().zip(s.agents) {
            agent.restore(saved)?;
        }
        env.set_random_state(&s.env_random)?;
        (t.st, elapsed_before) = (s.run, s.elapsed_s);
        if let Some(best) = &t.st.best {
            observer.on_best(best)?;
        }
    }
    let grid = env.task().terrain.grid.clone();
    let mut interrupted = false;
    let elapsed = |started: &Instant| elapsed_before + started.elapsed().as_secs_f64();

    while t.st.episodes < cfg.episodes {
        if stop.load(Ordering::Relaxed) {
            interrupted = true;
            observer.on_state(&t.snapshot(&*env, elapsed(&started)))?;
            break;
        }
        let progress = t.st.episodes as f64 / cfg.episodes as f64;
        let epsilon = cfg.dqn.epsilon(progress);
        let epsilon_high = cfg.high.epsilon(progress);
        t.agents[0].set_learning_rate(cfg.dqn.learning_rate(progress));
        for agent in &mut t.agents[1..] {
            agent.set_learning_rate(cfg.high.learning_rate(progress));
        }
        // Drawn only when practising, so that runs without practice keep their random stream.
        let practice = cfg.practice.fraction > 0.0 && t.st.rng.random_bool(cfg.practice.fraction);
        let reset = if practice {
            let task = env.task();
            let (goals, grid) = (&task.goals, &task.terrain.grid);
            let goal = cfg.practice.goal(goals, grid, &t.st.goal_success, &mut t.st.rng);
            let start =
                cfg.practice.random_start.then(|| cfg.practice.start(goals, task.terrain.start, goal, &mut t.st.rng));
            ResetOptions { goal: Some(goal), start, ..ResetOptions::default() }
        } else {
            ResetOptions::default()
        };
        let mut obs = env.reset(reset)?;
        t.stack.begin();
        t.subgoals = SubgoalCount::default();
        let mut sink = observer.train_sink(t.st.episodes + 1);
        if let Some(s) = sink.as_deref_mut() {
            s.begin(&obs);
        }
        let (outcome, steps) = loop {
            // End the options that are over, choose new subgoals: the low level's goal for this move.
            t.ended.clear();
            let mut explore = Explore {
                agents: &mut t.agents,
                env: &*env,
                x: &mut t.x,
                epsilon: epsilon_high,
                rng: &mut t.st.rng,
                novelty: cfg.hier.explore_novelty,
                visits: &t.st.visits,
                spaces: &t.spaces,
                weight: &mut t.weight,
            };
            let target = t.stack.target(&grid, obs.agent, obs.goal, &mut explore, &mut t.ended);
            t.options_ended(&*env);

            let low_obs = Observation { agent: obs.agent, goal: target };
            env.encode(&low_obs, &mut t.x);
            let action = t.agents[0].act(&t.x, epsilon, &mut t.st.rng);
            let step = env.step(action);
            if let Some(s) = sink.as_deref_mut() {
                let subgoals: Vec<(usize, Cell)> = t.stack.frames().iter().map(|f| (f.level, f.subgoal)).collect();
                s.step(action, &step, &subgoals);
            }
            t.stack.moved(step.reward);
            t.record_path(obs.agent, obs.goal, &step);
            t.moves.push(Transition {
                obs: low_obs,
                action: action as u32,
                next: step.obs.agent,
                info: StepInfo { physics: None, ..step.info },
            });
            t.st.env_steps += 1;
            t.st.visits[grid.index(step.obs.agent)] += 1;
            t.learn_low(&*env);
            obs = step.obs;
            if let Some(outcome) = step.outcome() {
                t.ended.clear();
                t.stack.finish(&grid, obs.agent, step.info.collision.is_some(), step.terminated, &mut t.ended);
                t.options_ended(&*env);
                t.flush_all();
                break (outcome, step.info.steps);
            }
        };
        if let Some(s) = sink {
            s.end(outcome);
        }
        let st = &mut t.st;
        st.episodes += 1;
        if !(practice && cfg.practice.random_start) {
            cfg.practice.update(&mut st.goal_success, &grid, obs.goal, outcome == Outcome::Success);
        }
        if practice {
            st.practice_episodes += 1;
        } else {
            st.successes += (outcome == Outcome::Success) as u64;
            st.window.add(outcome, steps, t.subgoals);
        }
        if st.window.episodes == cfg.window {
            let w = st.window.finish(st.episodes, epsilon, st.env_steps);
            observer.on_window(&w);
            st.windows.push(w);
        }
        let task_episodes = (st.episodes - st.practice_episodes).max(1);
        let window_success = st.windows.last().map_or(st.successes as f64 / task_episodes as f64, |w| w.success_rate);
        observer.on_episode(&Progress {
            episode: st.episodes,
            episodes: cfg.episodes,
            env_steps: st.env_steps,
            epsilon,
            window_success,
            elapsed_s: elapsed(&started),
        });
        if cfg.eval_every > 0 && st.episodes.is_multiple_of(cfg.eval_every) && st.episodes < cfg.episodes {
            let (report, nets) = t.evaluate(env, observer.eval_sink(t.st.episodes))?;
            observer.on_eval(t.st.episodes, &report, &nets)?;
            t.st.note_eval(report.stats, nets, observer)?;
            observer.on_state(&t.snapshot(&*env, elapsed(&started)))?;
        }
    }
    let st = &mut t.st;
    if st.window.episodes > 0 {
        let w = st.window.finish(st.episodes, cfg.dqn.epsilon(st.episodes as f64 / cfg.episodes as f64), st.env_steps);
        observer.on_window(&w);
        st.windows.push(w);
    }
    let (final_eval, nets) = t.evaluate(env, observer.eval_sink(t.st.episodes))?;
    observer.on_eval(t.st.episodes, &final_eval, &nets)?;
    t.st.note_eval(final_eval.stats, nets.clone(), observer)?;
    let mut nets = nets.into_iter();
    let net = nets.next().expect("the low level");
    Ok(TrainRun {
        config: cfg.clone(),
        net,
        high: nets.collect(),
        spec: t.stack.spec().clone(),
        windows: t.st.windows,
        evals: t.st.evals,
        final_eval,
        episodes: t.st.episodes,
        env_steps: t.st.env_steps,
        successes: t.st.successes,
        practice_episodes: t.st.practice_episodes,
        best: t.st.best,
        updates: t.agents[0].updates(),
        high_updates: t.agents[1..].iter().map(Dqn::updates).collect(),
        wall_s: elapsed(&started),
        interrupted,
    })
}

/// ε-greedy subgoals of the high levels during training.
struct Explore<'a> {
    agents: &'a mut [Dqn],
    env: &'a dyn Env,
    x: &'a mut [f32],
    epsilon: f64,
    rng: &'a mut ChaCha8Rng,
    /// [`crate::agent::HierConfig::explore_novelty`].
    novelty: f64,
    visits: &'a [u32],
    /// Each high level's action space, level 1 first.
    spaces: &'a [SubgoalSpace],
    weight: &'a mut Vec<f64>,
}

impl Chooser for Explore<'_> {
    fn choose(&mut self, level: usize, obs: &Observation, valid: &[bool], fresh: &[bool]) -> usize {
        self.env.encode(obs, self.x);
        if self.novelty == 0.0 {
            // Uniform: the random stream of the releases before novelty weights.
            return self.agents[level].act_masked(self.x, self.epsilon, valid, fresh, self.rng);
        }
        // The coin first, as in `act_weighted`: the weights are built only for an exploratory choice.
        if !self.rng.random_bool(self.epsilon.clamp(0.0, 1.0)) {
            return self.agents[level].greedy_masked(self.x, valid);
        }
        let pool = if fresh.contains(&true) { fresh } else { valid };
        let grid = &self.env.task().terrain.grid;
        self.spaces[level - 1].novelty_weights(grid, obs.agent, pool, self.visits, self.novelty, self.weight);
        self.agents[level].explore_weighted(self.x, valid, self.weight, self.rng)
    }

    fn low_value(&mut self, obs: &Observation) -> f32 {
        self.env.encode(obs, self.x);
        let q = self.agents[0].q_values(self.x);
        q.iter().copied().fold(f32::NEG_INFINITY, f32::max)
    }
}

/// The learners of every level and what the loop keeps between moves.
struct Trainer<'c> {
    cfg: &'c TrainConfig,
    agents: Vec<Dqn>,
    st: RunLog,
    stack: OptionStack,
    /// How each level above the low one learns from its options (level 1 first).
    learning: Vec<HighLearning>,
    her: Option<&'c HerConfig>,
    shape: Option<&'c ShapeConfig>,
    /// The low level's moves since its current goal was set.
    moves: Vec<Transition>,
    /// Each high level's options since its current goal was set (level 1 first).
    options: Vec<Vec<OptionTransition>>,
    /// Whether the high levels also learn from virtual options.
    virtual_options: bool,
    /// The episode's path so far.
    path: Vec<PathStep>,
    extra: Vec<Sample>,
    ended: Vec<EndedOption>,
    x: Vec<f32>,
    samples: Vec<Sample>,
    batch: Batch,
    valid: Vec<bool>,
    /// Each high level's action space, level 1 first.
    spaces: Vec<SubgoalSpace>,
    /// Exploration weights of a high level's actions.
    weight: Vec<f64>,
    /// Level 1's subgoals in the episode so far.
    subgoals: SubgoalCount,
}

/// The returns the low level's rewards allow, for `dqn.clip_targets`: every world's sparse reward (and
/// H-DQN's intrinsic one) is +1 or −1 on the step that ends the episode and 0 before, so returns lie in
/// [−1, 1]; DQN-SHAPE's potential-based term adds −Φ(s₀) + γᵀ·Φ(s_T), at most `scale` times the map's
/// diagonal either way.
fn low_value_range(cfg: &TrainConfig, task: &Task) -> (f32, f32) {
    let grid = &task.terrain.grid;
    let shaping = match cfg.algo {
        Algo::DqnShape => cfg.shape.scale.abs() * (grid.width() as f32).hypot(grid.height() as f32),
        _ => 0.0,
    };
    (-1.0 - shaping, 1.0 + shaping)
}

impl<'c> Trainer<'c> {
    fn new(cfg: &'c TrainConfig, spec: HierSpec, env: &dyn Env) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
        let obs_dim = env.obs_dim();
        let high = spec.levels - 1;
        let reward = HighReward {
            bonus: cfg.hier.subgoal_bonus,
            penalty: cfg.hier.revisit_penalty,
            miss: cfg.hier.miss_penalty,
        };
        let learning: Vec<HighLearning> = (1..spec.levels)
            .map(|level| match cfg.algo {
                Algo::GdhDqn => HighLearning::Hindsight { reward, her: cfg.hier.her },
                _ => HighLearning::Plain { top: level == spec.levels - 1 },
            })
            .collect();
        let low = Dqn::new(cfg.dqn.clone(), obs_dim, env.n_actions(), &mut rng);
        let (lo, hi) = low_value_range(cfg, env.task());
        let mut agents = vec![if cfg.dqn.clip_targets { low.with_value_range(lo, hi) } else { low }];
        for (level, how) in (1..spec.levels).zip(&learning) {
            let agent = Dqn::new(cfg.high.clone(), obs_dim, spec.space(level).n_actions(), &mut rng);
            let (lo, hi) = how.value_range(cfg.high.gamma);
            agents.push(if cfg.high.clip_targets { agent.with_value_range(lo, hi) } else { agent });
        }
        let cells = env.task().terrain.grid.len();
        let virtual_options = cfg.algo == Algo::GdhDqn && high > 0 && cfg.hier.virtual_fraction > 0.0;
        let spaces = spec.spaces.clone();
        Self {
            cfg,
            virtual_options,
            path: Vec::new(),
            extra: Vec::new(),
            st: RunLog {
                buffer: ReplayBuffer::new(cfg.dqn.buffer_size),
                option_buffers: (0..high).map(|_| ReplayBuffer::new(cfg.high.buffer_size)).collect(),
                paths: ReplayBuffer::new(if virtual_options { cfg.high.buffer_size } else { 1 }),
                decisions: vec![0; high],
                rng,
                episodes: 0,
                env_steps: 0,
                successes: 0,
                windows: Vec::new(),
                evals: Vec::new(),
                visits: vec![0; cells],
                goal_success: vec![0.0; cells],
                practice_episodes: 0,
                best: None,
                window: WindowAcc::default(),
            },
            agents,
            stack: OptionStack::new(spec, cells),
            learning,
            her: cfg.algo.uses_her().then_some(&cfg.her),
            shape: (cfg.algo == Algo::DqnShape).then_some(&cfg.shape),
            moves: Vec::with_capacity(env.task().step_limit as usize),
            options: vec![Vec::new(); high],
            ended: Vec::new(),
            x: vec![0.0; obs_dim],
            samples: Vec::with_capacity(cfg.dqn.batch_size.max(cfg.high.batch_size)),
            batch: Batch::default(),
            valid: Vec::new(),
            spaces,
            weight: Vec::new(),
            subgoals: SubgoalCount::default(),
        }
    }

    /// Turns the options in `self.ended` (innermost first) into their levels' transitions: the level
    /// below's episode under the option goes into its buffer, the option joins its own level's episode,
    /// and the level counts a decision (and may learn).
    fn options_ended(&mut self, env: &dyn Env) {
        for i in 0..self.ended.len() {
            let e = self.ended[i];
            let level = e.frame.level;
            if level == 1 {
                self.subgoals.chosen += 1;
                self.subgoals.reached += (e.reached == e.frame.subgoal) as u64;
            }
            self.flush(level - 1);
            let t = OptionTransition::of(&e, self.stack.spec().space(level));
            for t in std::iter::once(t).chain(t.missed()) {
                if self.learning[level - 1].keeps(&t) {
                    self.options[level - 1].push(t);
                }
            }
            self.st.decisions[level - 1] += 1;
            self.learn_high(env, level);
        }
    }

    /// Commits level `level`'s episode to its replay buffer.
    fn flush(&mut self, level: usize) {
        if level == 0 {
            if !self.moves.is_empty() {
                self.st.buffer.push_episode(&self.moves);
                self.moves.clear();
            }
        } else if !self.options[level - 1].is_empty() {
            self.st.option_buffers[level - 1].push_episode(&self.options[level - 1]);
            self.options[level - 1].clear();
        }
    }

    /// Commits every level's episode and the episode's path (the episode is over).
    fn flush_all(&mut self) {
        for level in 0..self.agents.len() {
            self.flush(level);
        }
        if self.virtual_options {
            self.st.paths.push_episode(&self.path);
        }
        self.path.clear();
    }

    /// Records a move of the episode's path.
    fn record_path(&mut self, agent: crate::grid::Cell, goal: crate::grid::Cell, step: &crate::env::Step) {
        if self.virtual_options {
            let collision = step.info.collision.is_some();
            self.path.push(PathStep { agent, next: step.obs.agent, goal, collision });
        }
    }

    /// The low level's gradient and target updates after a move.
    fn learn_low(&mut self, env: &dyn Env) {
        let d = &self.cfg.dqn;
        let st = &mut self.st;
        if st.env_steps >= d.learning_starts && st.env_steps.is_multiple_of(d.train_freq) && !st.buffer.is_empty() {
            for _ in 0..d.gradient_steps {
                her::sample(&st.buffer, self.her, env, d.batch_size, &mut st.rng, &mut self.samples);
                self.batch.clear();
                for s in &self.samples {
                    let bonus = self.shape.map_or(0.0, |sh| sh.bonus(&s.obs, &s.next, d.gamma));
                    self.batch.push(env, s, s.reward + bonus);
                }
                st.window.loss_sum += self.agents[0].learn(&self.batch) as f64;
                st.window.loss_n += 1;
            }
        }
        if st.env_steps.is_multiple_of(d.target_update_interval) {
            self.agents[0].update_target();
        }
    }

    /// Level `level ≥ 1`'s gradient and target updates after one of its decisions.
    fn learn_high(&mut self, env: &dyn Env, level: usize) {
        let h = &self.cfg.high;
        let n = self.st.decisions[level - 1];
        let buffer = &self.st.option_buffers[level - 1];
        if n >= h.learning_starts && n.is_multiple_of(h.train_freq) && !buffer.is_empty() {
            let space = *self.stack.spec().space(level);
            let reach = self.stack.spec().reach(level - 1);
            let grid = &env.task().terrain.grid;
            let top = level + 1 == self.agents.len();
            let n_virtual = if self.virtual_options {
                (h.batch_size as f64 * self.cfg.hier.virtual_fraction).round() as usize
            } else {
                0
            };
            for _ in 0..h.gradient_steps {
                let learning = &self.learning[level - 1];
                hindsight::sample(buffer, learning, h.batch_size - n_virtual, &mut self.st.rng, &mut self.samples);
                if let HighLearning::Hindsight { reward, her } = *learning
                    && n_virtual > 0
                {
                    let (paths, rng) = (&self.st.paths, &mut self.st.rng);
                    hindsight::sample_paths(paths, &space, reach, top, &reward, &her, n_virtual, rng, &mut self.extra);
                    self.samples.extend_from_slice(&self.extra);
                }
                self.batch.clear();
                let per_move = self.cfg.hier.discount == Discount::PerMove;
                for s in &self.samples {
                    self.batch.push(env, s, s.reward);
                    space.valid(grid, s.next.agent, reach, &mut self.valid);
                    self.batch.next_valid.extend_from_slice(&self.valid);
                    if per_move {
                        self.batch.discounts.push(h.gamma.powi(s.moves as i32));
                    }
                }
                if !self.batch.is_empty() {
                    self.agents[level].learn(&self.batch);
                }
            }
        }
        if n.is_multiple_of(h.target_update_interval) {
            self.agents[level].update_target();
        }
    }

    /// Greedy evaluation of the current networks (level 0 first), which it returns.
    fn evaluate(&self, env: &mut dyn Env, sink: Option<&mut dyn EpisodeSink>) -> Result<(EvalReport, Vec<Mlp>), Error> {
        let nets: Vec<Mlp> = self.agents.iter().map(|a| a.network().clone()).collect();
        let cells = env.task().terrain.grid.len();
        let mut policy = greedy_policy(self.stack.spec(), &nets[0], &nets[1..], cells);
        Ok((evaluate_with(env, policy.as_mut(), None, sink)?, nets))
    }

    /// The whole state of the run between two episodes.
    fn snapshot(&self, env: &dyn Env, elapsed_s: f64) -> TrainState {
        TrainState {
            config: self.cfg.clone(),
            agents: self.agents.iter().map(Dqn::state).collect(),
            env_random: env.random_state(),
            elapsed_s,
            run: self.st.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::agent::{HierConfig, Levels};
    use crate::env::GridEnv;
    use crate::terrain::Terrain;

    fn ranges(cfg: &TrainConfig) -> Vec<(f32, f32)> {
        let env = GridEnv::new(Terrain::bundled("paper-10x10").unwrap(), 0).unwrap();
        let spec = if cfg.algo.is_hierarchical() {
            HierSpec::resolve(&cfg.hier, cfg.dqn.gamma, env.task()).unwrap()
        } else {
            HierSpec::flat()
        };
        Trainer::new(cfg, spec, &env).agents.iter().map(Dqn::value_range).collect()
    }

    #[test]
    fn each_level_clips_its_targets_to_its_own_returns() {
        let unclipped = (f32::NEG_INFINITY, f32::INFINITY);
        let mut cfg = TrainConfig {
            hier: HierConfig { levels: Levels::Fixed(2), ..HierConfig::default() },
            ..TrainConfig::default()
        };
        let by_default = ranges(&cfg);
        assert_eq!(by_default[0], unclipped, "the moves are not clipped by default");
        let (lo, hi) = by_default[1];
        assert!((lo + 1.0).abs() < 1e-5 && (hi - 1.1).abs() < 1e-5, "GDH-DQN's high level: [{lo}, {hi}]");
        cfg.dqn.clip_targets = true;
        cfg.high.clip_targets = false;
        assert_eq!(ranges(&cfg), vec![(-1.0, 1.0), unclipped]);
        cfg.algo = Algo::HDqn;
        cfg.high.clip_targets = true;
        assert_eq!(ranges(&cfg), vec![(-1.0, 1.0), (-1.0, 1.0)]);
        // DQN-SHAPE's returns carry the potential: up to 0.1 per cell of the 10×10 map's diagonal.
        cfg.algo = Algo::DqnShape;
        let shaped = ranges(&cfg);
        let d = 0.1 * 200f32.sqrt();
        assert_eq!(shaped.len(), 1);
        assert!((shaped[0].0 + 1.0 + d).abs() < 1e-5 && (shaped[0].1 - 1.0 - d).abs() < 1e-5, "{shaped:?}");
    }
}
