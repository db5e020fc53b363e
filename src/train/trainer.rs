//! The learners of every level at work: one training episode move by move, what each level stores and
//! learns from after a move or a decision, and the run's bookkeeping between episodes.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::config::{Algo, TrainConfig};
use super::curve::{SubgoalCount, WindowAcc, WindowStats};
use super::eval::{EpisodeSink, EvalPlan, EvalReport, eval_plan, evaluate_plan, report_sensed};
use super::explore::Explore;
use super::observer::{Progress, TrainObserver};
use super::state::{RunLog, TrainState};
use crate::agent::Acting;
use crate::agent::hierarchy::{
    Discount, EndedOption, HierSpec, HighLearning, HighReward, OptionStack, OptionTransition, PathStep, SubgoalSpace,
    blocked_for, greedy_policy, sample_options, sample_virtual_options,
};
use crate::agent::nn::Mlp;
use crate::agent::replay::{HerConfig, ReplayBuffer, Sample, Transition, sample_her};
use crate::agent::symmetric::{ActionFrame, turn_batch};
use crate::agent::{Batch, Dqn, ShapeConfig};
use crate::error::Error;
use crate::world::env::{Env, ObsEncoding, Observation, Outcome, ResetOptions, Step, StepInfo, Task};
use crate::world::{Cell, Grid};

/// The learners of every level and what the loop keeps between moves.
pub(super) struct Trainer<'c> {
    cfg: &'c TrainConfig,
    pub(super) agents: Vec<Dqn>,
    pub(super) st: RunLog,
    pub(super) stack: OptionStack,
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
    /// Whether replayed batches are turned by random symmetries (a local observation with
    /// `sensing.turned_replay`).
    turned_replay: bool,
    /// The episode's path so far.
    path: Vec<PathStep>,
    extra: Vec<Sample>,
    ended: Vec<EndedOption>,
    x: Vec<f32>,
    samples: Vec<Sample>,
    batch: Batch,
    /// Scratch row for turning a batch.
    scratch: Vec<f32>,
    valid: Vec<bool>,
    /// Each high level's action space, level 1 first.
    spaces: Vec<SubgoalSpace>,
    /// Exploration weights of a high level's actions.
    weight: Vec<f64>,
    /// Level 1's subgoals in the episode so far.
    subgoals: SubgoalCount,
    /// The map of the field the episode runs on.
    grid: Grid,
    /// The first level whose loss went non-finite, if any: training stops at the episode's end.
    pub(super) diverged: Option<usize>,
    /// The fields and goals every evaluation runs.
    plan: EvalPlan,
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
    pub(super) fn new(cfg: &'c TrainConfig, spec: HierSpec, env: &dyn Env) -> Result<Self, Error> {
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
        Ok(Self {
            cfg,
            diverged: None,
            plan: eval_plan(env, &cfg.pool)?,
            virtual_options,
            turned_replay: cfg.obs == ObsEncoding::Local && cfg.sensing.turned_replay,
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
            scratch: Vec::new(),
            valid: Vec::new(),
            spaces,
            weight: Vec::new(),
            subgoals: SubgoalCount::default(),
            grid: env.task().terrain.grid.clone(),
        })
    }

    /// Continues the run saved in `s`: `cfg` must be the state's configuration, but for a larger
    /// `episodes`.
    pub(super) fn restore(
        &mut self,
        s: TrainState,
        env: &mut dyn Env,
        observer: &mut dyn TrainObserver,
    ) -> Result<f64, Error> {
        let cfg = self.cfg;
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
        if s.agents.len() != self.agents.len() || s.run.option_buffers.len() + 1 != self.agents.len() {
            return Err(Error::Config(format!(
                "the saved run has {} levels, this configuration {}",
                s.agents.len(),
                self.agents.len()
            )));
        }
        for (agent, saved) in self.agents.iter_mut().zip(s.agents) {
            agent.restore(saved)?;
        }
        env.set_random_state(&s.env_random)?;
        self.st = s.run;
        if let Some(best) = &self.st.best {
            observer.on_best(best)?;
        }
        Ok(s.elapsed_s)
    }

    /// The schedules at the run's progress: each level's ε (returned, low level first) and learning rate
    /// (set).
    pub(super) fn schedule(&mut self) -> (f64, f64) {
        let cfg = self.cfg;
        let progress = self.st.episodes as f64 / cfg.episodes as f64;
        self.agents[0].set_learning_rate(cfg.dqn.learning_rate(progress));
        for agent in &mut self.agents[1..] {
            agent.set_learning_rate(cfg.high.learning_rate(progress));
        }
        (cfg.dqn.epsilon(progress), cfg.high.epsilon(progress))
    }

    /// How the next episode starts: whether it practises ([`PracticeConfig`](super::PracticeConfig)),
    /// and its goal and start when it does.
    pub(super) fn draw_reset(&mut self, env: &dyn Env) -> (bool, ResetOptions) {
        let p = &self.cfg.practice;
        // Drawn only when practising, so that runs without practice keep their random stream.
        if !(p.fraction > 0.0 && self.st.rng.random_bool(p.fraction)) {
            return (false, ResetOptions::default());
        }
        let task = env.task();
        let (goals, grid) = (&task.goals, &task.terrain.grid);
        let goal = p.goal(goals, grid, &self.st.goal_success, &mut self.st.rng);
        let start = p.random_start.then(|| p.start(goals, task.terrain.start, goal, &mut self.st.rng));
        (true, ResetOptions { goal: Some(goal), start, ..ResetOptions::default() })
    }

    /// One training episode from `reset` to the goal, a collision or the step limit: at every move the
    /// option stack ends the options that are over and chooses new subgoals (ε-greedy), the low level
    /// moves ε-greedily towards its target, and every level learns. The options are judged on the map of
    /// the field the episode runs on (a pool's current one). Returns how the episode ended, its moves and
    /// its goal.
    pub(super) fn episode(
        &mut self,
        env: &mut dyn Env,
        reset: ResetOptions,
        (epsilon, epsilon_high): (f64, f64),
        mut sink: Option<&mut dyn EpisodeSink>,
    ) -> Result<(Outcome, u32, Cell), Error> {
        let mut obs = env.reset(reset)?;
        let field = env.task().terrain.grid.clone();
        let grid = &field;
        self.stack.begin();
        self.subgoals = SubgoalCount::default();
        if let Some(s) = sink.as_deref_mut() {
            s.begin(&obs);
            report_sensed(s, &*env, obs.agent, &[]);
        }
        let (outcome, steps) = loop {
            // End the options that are over, choose new subgoals: the low level's goal for this move.
            self.ended.clear();
            let mut explore = Explore {
                agents: &mut self.agents,
                env: &*env,
                x: &mut self.x,
                epsilon: epsilon_high,
                rng: &mut self.st.rng,
                novelty: self.cfg.hier.explore_novelty,
                visits: &self.st.visits,
                spaces: &self.spaces,
                weight: &mut self.weight,
            };
            let target = self.stack.target(grid, &obs, &mut explore, &mut self.ended);
            self.options_ended(&*env);

            let low_obs = obs.with_goal(target);
            env.encode(&low_obs, &mut self.x);
            let action = self.agents[0].act(&self.x, epsilon, &mut self.st.rng);
            let step = env.step(action);
            if let Some(s) = sink.as_deref_mut() {
                let subgoals: Vec<(usize, Cell)> = self.stack.frames().iter().map(|f| (f.level, f.subgoal)).collect();
                s.step(action, &step, &subgoals);
                report_sensed(s, &*env, step.obs.agent, &[]);
            }
            self.stack.moved(step.reward);
            self.record_path(&obs, &step, env.field());
            self.moves.push(Transition {
                obs: low_obs,
                action: action as u32,
                next: step.obs.agent,
                next_view: step.obs.view,
                info: StepInfo { physics: None, ..step.info },
            });
            self.st.env_steps += 1;
            self.st.visits[grid.index(step.obs.agent)] += 1;
            self.learn_low(&*env);
            obs = step.obs;
            if let Some(outcome) = step.outcome() {
                self.ended.clear();
                self.stack.finish(grid, &obs, step.info.collision.is_some(), step.terminated, &mut self.ended);
                self.options_ended(&*env);
                self.flush_all();
                break (outcome, step.info.steps);
            }
        };
        if let Some(s) = sink {
            s.end(outcome);
        }
        self.grid = field;
        Ok((outcome, steps, obs.goal))
    }

    /// Counts an episode that ended in `outcome` after `steps` moves towards `goal`; returns the window
    /// it completed, if any.
    pub(super) fn count(
        &mut self,
        practice: bool,
        outcome: Outcome,
        steps: u32,
        goal: Cell,
        epsilon: f64,
    ) -> Option<WindowStats> {
        let (cfg, st, grid) = (self.cfg, &mut self.st, &self.grid);
        st.episodes += 1;
        if !(practice && cfg.practice.random_start) {
            cfg.practice.update(&mut st.goal_success, grid, goal, outcome == Outcome::Success);
        }
        if practice {
            st.practice_episodes += 1;
        } else {
            st.successes += (outcome == Outcome::Success) as u64;
            st.window.add(outcome, steps, self.subgoals);
        }
        (st.window.episodes == cfg.window).then(|| self.close_window(epsilon))
    }

    /// Ends the window of the curve under way at ε `epsilon`, and keeps it.
    pub(super) fn close_window(&mut self, epsilon: f64) -> WindowStats {
        let st = &mut self.st;
        let w = st.window.finish(st.episodes, epsilon, st.env_steps);
        st.windows.push(w);
        w
    }

    /// Where the run stands after an episode at ε `epsilon` that ended in `outcome`.
    pub(super) fn progress(&self, epsilon: f64, elapsed_s: f64, outcome: Outcome, practice: bool) -> Progress {
        let st = &self.st;
        let task_episodes = (st.episodes - st.practice_episodes).max(1);
        let window_success = st.windows.last().map_or(st.successes as f64 / task_episodes as f64, |w| w.success_rate);
        Progress {
            episode: st.episodes,
            episodes: self.cfg.episodes,
            env_steps: st.env_steps,
            epsilon,
            window_success,
            elapsed_s,
            success: outcome == Outcome::Success,
            practice,
        }
    }

    /// Evaluates the current networks greedily, reports the evaluation and keeps it (as the best when it
    /// beats every one before); returns it with the networks.
    pub(super) fn evaluate_and_note(
        &mut self,
        env: &mut dyn Env,
        observer: &mut dyn TrainObserver,
    ) -> Result<(EvalReport, Vec<Mlp>), Error> {
        let episode = self.st.episodes;
        let (report, nets) = self.evaluate(env, observer.eval_sink(episode))?;
        observer.on_eval(episode, &report, &nets)?;
        if let Some(best) = self.st.note_eval(report.stats, &nets) {
            observer.on_best(best)?;
        }
        Ok((report, nets))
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
            let t = OptionTransition {
                field: env.field() as u16,
                ..OptionTransition::of(&e, self.stack.spec().space(level))
            };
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

    /// Records a move of the episode's path from `obs`.
    fn record_path(&mut self, obs: &Observation, step: &Step, field: usize) {
        if self.virtual_options {
            let collision = step.info.collision.is_some();
            let (agent, view, goal, field) = (obs.agent, obs.view, obs.goal, field as u16);
            let next_view = step.obs.view;
            self.path.push(PathStep { agent, view, next: step.obs.agent, next_view, goal, collision, field });
        }
    }

    /// The low level's gradient and target updates after a move.
    fn learn_low(&mut self, env: &dyn Env) {
        let d = &self.cfg.dqn;
        let st = &mut self.st;
        if st.env_steps >= d.learning_starts && st.env_steps.is_multiple_of(d.train_freq) && !st.buffer.is_empty() {
            for _ in 0..d.gradient_steps {
                sample_her(&st.buffer, self.her, env, d.batch_size, &mut st.rng, &mut self.samples);
                self.batch.clear();
                for s in &self.samples {
                    let bonus = self.shape.map_or(0.0, |sh| sh.bonus(&s.obs, &s.next, d.gamma));
                    self.batch.push(env, s, s.reward + bonus);
                }
                if self.turned_replay {
                    let w = self.cfg.sensing.window;
                    turn_batch(&mut self.batch, w, ActionFrame::Moves, &mut st.rng, &mut self.scratch);
                }
                let loss = self.agents[0].learn(&self.batch);
                if !loss.is_finite() {
                    self.diverged.get_or_insert(0);
                }
                st.window.loss_sum += loss as f64;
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
            let top = level + 1 == self.agents.len();
            let n_virtual = if self.virtual_options {
                (h.batch_size as f64 * self.cfg.hier.virtual_fraction).round() as usize
            } else {
                0
            };
            for _ in 0..h.gradient_steps {
                let learning = &self.learning[level - 1];
                sample_options(buffer, learning, h.batch_size - n_virtual, &mut self.st.rng, &mut self.samples);
                if let HighLearning::Hindsight { reward, her } = *learning
                    && n_virtual > 0
                {
                    let (paths, rng) = (&self.st.paths, &mut self.st.rng);
                    sample_virtual_options(paths, &space, reach, top, &reward, &her, n_virtual, rng, &mut self.extra);
                    self.samples.extend_from_slice(&self.extra);
                }
                self.batch.clear();
                let per_move = self.cfg.hier.discount == Discount::PerMove;
                let spec = self.stack.spec();
                for s in &self.samples {
                    self.batch.push(env, s, s.reward);
                    // Judged on the field the option ran on, not the one in use now.
                    let grid = &env.field_task(s.field as usize).terrain.grid;
                    space.valid(&blocked_for(spec, grid, &s.next), s.next.agent, reach, &mut self.valid);
                    self.batch.next_valid.extend_from_slice(&self.valid);
                    if per_move {
                        self.batch.discounts.push(h.gamma.powi(s.moves as i32));
                    }
                }
                if let SubgoalSpace::Window { radius, .. } = space
                    && self.turned_replay
                {
                    let (w, frame) = (self.cfg.sensing.window, ActionFrame::Window { radius });
                    turn_batch(&mut self.batch, w, frame, &mut self.st.rng, &mut self.scratch);
                }
                if !self.batch.is_empty() && !self.agents[level].learn(&self.batch).is_finite() {
                    self.diverged.get_or_insert(level);
                }
            }
        }
        if n.is_multiple_of(h.target_update_interval) {
            self.agents[level].update_target();
        }
    }

    /// Greedy evaluation of the current networks (level 0 first), which it returns.
    pub(super) fn evaluate(
        &self,
        env: &mut dyn Env,
        sink: Option<&mut dyn EpisodeSink>,
    ) -> Result<(EvalReport, Vec<Mlp>), Error> {
        let nets: Vec<Mlp> = self.agents.iter().map(|a| a.network().clone()).collect();
        let cells = env.task().terrain.grid.len();
        let acting = Acting::of(self.cfg.obs, &self.cfg.sensing);
        let mut policy = greedy_policy(self.stack.spec(), &nets[0], &nets[1..], cells, acting);
        Ok((evaluate_plan(env, policy.as_mut(), &self.plan, sink)?, nets))
    }

    /// The whole state of the run between two episodes.
    pub(super) fn snapshot(&self, env: &dyn Env, elapsed_s: f64) -> TrainState {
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
    use crate::agent::hierarchy::{HierConfig, Levels};
    use crate::world::env::GridEnv;
    use crate::world::terrain::Terrain;

    fn ranges(cfg: &TrainConfig) -> Vec<(f32, f32)> {
        let env = GridEnv::new(Terrain::bundled("paper-10x10").unwrap(), 0).unwrap();
        let spec = if cfg.algo.is_hierarchical() {
            HierSpec::resolve(&cfg.hier, cfg.dqn.gamma, env.task()).unwrap()
        } else {
            HierSpec::flat()
        };
        Trainer::new(cfg, spec, &env).unwrap().agents.iter().map(Dqn::value_range).collect()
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
