//! The learners of every level at work over one training episode, move by move, and the run's
//! bookkeeping between episodes; what each level stores and learns from after a move or a decision is in
//! `updates.rs`.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::config::TrainConfig;
use super::curve::{SubgoalCount, WindowAcc, WindowStats};
use super::eval::{EpisodeSink, EvalPlan, EvalReport, eval_plan, evaluate_plan, report_sensed};
use super::explore::Explore;
use super::observer::{Progress, TrainObserver};
use super::resolved::RunConfig;
use super::state::{RunLog, TrainState};
use crate::agent::hierarchy::{
    EndedOption, HierSpec, HighLearning, HighReward, OptionStack, OptionTransition, PathStep, SubgoalSpace,
    greedy_policy,
};
use crate::agent::nn::{EncoderSpec, Mlp, Propagation, PropagationSpec, Targets};
use crate::agent::replay::{ReplayBuffer, Sample, Transition};
use crate::agent::{Batch, Dqn, DqnConfig, HighLearningKind, Recipe, TeacherMap};
use crate::error::Error;
use crate::world::env::{Env, ObsEncoding, Observation, Outcome, ResetOptions, StepInfo, Task};
use crate::world::symmetry::LocalTurns;
use crate::world::{Cell, CellFrame, Grid};

/// The learners of every level and what the loop keeps between moves.
pub(super) struct Trainer<'c> {
    /// The run's settings, resolved.
    pub(super) cfg: &'c RunConfig,
    /// What the learner is made of, and what follows from it for this run.
    pub(super) parts: Parts,
    /// The learners, level 0 (the moves) first.
    pub(super) agents: Vec<Dqn>,
    /// How each level above the moves learns from its options, level 1 first.
    pub(super) learning: Vec<HighLearning>,
    /// Replay, random stream, counters and curves: what the run's state saves.
    pub(super) st: RunLog,
    /// The options under way.
    pub(super) stack: OptionStack,
    /// What the episode under way has made so far.
    pub(super) episode: EpisodeLog,
    /// Reused buffers of the updates.
    pub(super) scratch: Scratch,
    /// The fields and goals every evaluation runs.
    plan: EvalPlan,
    /// The first level whose loss went non-finite, if any: training stops at the episode's end.
    pub(super) diverged: Option<usize>,
}

/// What the learner's recipe makes of this run: which parts of the learning are on.
#[derive(Clone, Debug)]
pub(super) struct Parts {
    /// The algorithm's recipe.
    pub(super) recipe: Recipe,
    /// Whether the high levels also learn from virtual options (GDH-DQN with `hier.virtual_fraction`).
    pub(super) virtual_options: bool,
    /// How replayed batches are turned by random symmetries, when they are (a local learner's
    /// `local.turned_replay`): the symmetries' action on the run's local inputs, tabulated.
    pub(super) turns: Option<LocalTurns>,
    /// Each high level's action space, level 1 first.
    pub(super) spaces: Vec<SubgoalSpace>,
    /// The numbering of the per-cell figures (visits, goal estimates): by position over every field.
    pub(super) frame: CellFrame,
}

/// What the episode under way has made so far, committed to the replay buffers as its levels' episodes
/// end.
#[derive(Clone, Debug)]
pub(super) struct EpisodeLog {
    /// The low level's moves since its current goal was set.
    pub(super) moves: Vec<Transition>,
    /// Each high level's options since its current goal was set (level 1 first).
    pub(super) options: Vec<Vec<OptionTransition>>,
    /// The episode's path so far (for virtual options).
    pub(super) path: Vec<PathStep>,
    /// The options that ended at the last move, innermost first.
    pub(super) ended: Vec<EndedOption>,
    /// Level 1's subgoals in the episode so far.
    pub(super) subgoals: SubgoalCount,
    /// The map of the field the episode runs on.
    pub(super) grid: Grid,
}

/// Buffers the updates reuse from one to the next.
#[derive(Clone, Debug, Default)]
pub(super) struct Scratch {
    /// One network input.
    pub(super) x: Vec<f32>,
    /// A drawn batch of samples, and the virtual options beside it.
    pub(super) samples: Vec<Sample>,
    pub(super) extra: Vec<Sample>,
    /// The batch as network inputs.
    pub(super) batch: Batch,
    /// A row for turning a batch.
    pub(super) turn: Vec<f32>,
    /// A high level's valid actions.
    pub(super) valid: Vec<bool>,
    /// Exploration weights of a high level's actions.
    pub(super) weight: Vec<f64>,
    /// The belief planner labelling the moves (`dqn.teacher`).
    pub(super) teacher: super::teacher::Teacher,
}

/// The returns the low level's rewards allow, for `dqn.clip_targets`: every world's sparse reward (and
/// H-DQN's intrinsic one) is +1 or −1 on the step that ends the episode and 0 before, so returns lie in
/// [−1, 1]; DQN-SHAPE's potential-based term adds −Φ(s₀) + γᵀ·Φ(s_T), at most `scale` times the map's
/// diagonal either way.
fn low_value_range(cfg: &TrainConfig, recipe: Recipe, task: &Task) -> (f32, f32) {
    let grid = &task.terrain.grid;
    let shaping =
        if recipe.shaped { cfg.shape.scale.abs() * (grid.width() as f32).hypot(grid.height() as f32) } else { 0.0 };
    (-1.0 - shaping, 1.0 + shaping)
}

impl<'c> Trainer<'c> {
    pub(super) fn new(cfg: &'c RunConfig, spec: HierSpec, env: &dyn Env) -> Result<Self, Error> {
        let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
        let (obs_dim, high) = (env.obs_dim(), spec.levels - 1);
        let recipe = cfg.algo.recipe();
        let reward = HighReward {
            bonus: cfg.hier.subgoal_bonus,
            penalty: cfg.hier.revisit_penalty,
            miss: cfg.hier.miss_penalty,
        };
        let learning: Vec<HighLearning> = (1..spec.levels)
            .map(|level| match recipe.high {
                HighLearningKind::Hindsight => HighLearning::Hindsight { reward, her: cfg.hier.her },
                HighLearningKind::Plain => HighLearning::Plain { top: level == spec.levels - 1 },
            })
            .collect();
        // A level's learner: with a convolutional encoder under its layers when the local observation
        // has a crop, and a value-propagation head when its settings ask for one and its actions aim
        // somewhere in the rover's frame.
        let encoder = (cfg.obs == ObsEncoding::Local).then(|| EncoderSpec::of(cfg.sensing.layout())).flatten();
        let learner = |dqn: &DqnConfig, n_actions: usize, targets: Option<Targets>, rng: &mut ChaCha8Rng| {
            let agent = match &encoder {
                Some(spec) => Dqn::encoded(dqn, obs_dim, n_actions, spec.clone(), rng),
                None => Dqn::new(dqn, obs_dim, n_actions, rng),
            };
            match targets.filter(|_| dqn.propagation.enabled) {
                Some(targets) => {
                    let (layout, distance) = (cfg.sensing.layout(), cfg.sensing.goal_distance);
                    let head = Propagation::new(PropagationSpec { layout, distance, targets });
                    Dqn::with_network(dqn, agent.network().clone().with_head(head, &dqn.propagation))
                }
                None => agent,
            }
        };
        let low = learner(&cfg.dqn, env.n_actions(), Some(Targets::Moves), &mut rng);
        let (lo, hi) = low_value_range(cfg, recipe, env.largest_task());
        let mut agents = vec![if cfg.dqn.clip_targets { low.with_value_range(lo, hi) } else { low }];
        for (level, how) in (1..spec.levels).zip(&learning) {
            let space = spec.space(level);
            let targets = match *space {
                SubgoalSpace::Window { radius, .. } => Some(Targets::Subgoals { radius, scales: 0 }),
                SubgoalSpace::Rings { radius, scales, .. } => Some(Targets::Subgoals { radius, scales }),
                SubgoalSpace::Map { .. } => None,
            };
            let agent = learner(&cfg.high, space.n_actions(), targets, &mut rng);
            let (lo, hi) = how.value_range(cfg.high.gamma);
            agents.push(if cfg.high.clip_targets { agent.with_value_range(lo, hi) } else { agent });
        }
        let frame = CellFrame::covering((0..env.fields()).map(|i| &env.field_task(i).terrain.grid));
        let cells = frame.len();
        let virtual_options = recipe.high == HighLearningKind::Hindsight && high > 0 && cfg.hier.virtual_fraction > 0.0;
        let parts = Parts {
            recipe,
            virtual_options,
            turns: cfg.local.turns_replay(cfg.obs).then(|| LocalTurns::new(cfg.sensing.layout())),
            spaces: spec.spaces.clone(),
            frame,
        };
        let st = RunLog {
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
        };
        let episode = EpisodeLog {
            moves: Vec::with_capacity(env.task().step_limit as usize),
            options: vec![Vec::new(); high],
            path: Vec::new(),
            ended: Vec::new(),
            subgoals: SubgoalCount::default(),
            grid: env.task().terrain.grid.clone(),
        };
        let scratch = Scratch {
            x: vec![0.0; obs_dim],
            samples: Vec::with_capacity(cfg.dqn.batch_size.max(cfg.high.batch_size)),
            ..Scratch::default()
        };
        Ok(Self {
            cfg,
            parts,
            agents,
            learning,
            st,
            stack: OptionStack::new(spec, cells),
            episode,
            scratch,
            plan: eval_plan(env, &cfg.pool)?,
            diverged: None,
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
        if saved != *cfg.config() {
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

    /// The fraction of the planned episodes done: where every schedule stands.
    pub(super) fn progress_fraction(&self) -> f64 {
        self.st.episodes as f64 / self.cfg.episodes as f64
    }

    /// Each level's ε for the next episode: the moves', then the high levels'.
    pub(super) fn epsilons(&self) -> (f64, f64) {
        let progress = self.progress_fraction();
        (self.cfg.dqn.epsilon(progress), self.cfg.high.epsilon(progress))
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
        let goals = &task.goals;
        let goal = p.goal(goals, &self.parts.frame, &self.st.goal_success, &mut self.st.rng);
        let start = p.random_start.then(|| p.start(goals, task.terrain.start, goal, &mut self.st.rng));
        (true, ResetOptions { goal: Some(goal), start, ..ResetOptions::default() })
    }

    /// One training episode from `reset` to the goal, a collision or the step limit: at every move the
    /// option stack ends the options that are over and chooses new subgoals (ε-greedy), the low level
    /// moves ε-greedily towards its target, and every level learns. The options are judged on the map of
    /// the field the episode runs on (a pool's current one). Returns how the episode ended, its moves and
    /// its goal.
    pub(super) fn run_episode(
        &mut self,
        env: &mut dyn Env,
        reset: ResetOptions,
        (epsilon, epsilon_high): (f64, f64),
        mut sink: Option<&mut dyn EpisodeSink>,
    ) -> Result<(Outcome, u32, Cell), Error> {
        let mut obs = env.reset(reset)?;
        self.episode.grid.clone_from(&env.task().terrain.grid);
        let (w, h) = (self.episode.grid.width(), self.episode.grid.height());
        self.stack.fit_map(w, h);
        self.parts.spaces.iter_mut().for_each(|s| *s = s.on_map(w, h));
        self.stack.begin();
        self.episode.subgoals = SubgoalCount::default();
        if let Some(s) = sink.as_deref_mut() {
            s.begin(&obs);
            report_sensed(s, &*env, obs.agent, &[]);
        }
        let (outcome, steps) = loop {
            // End the options that are over, choose new subgoals: the low level's goal for this move.
            self.episode.ended.clear();
            let mut explore = Explore {
                agents: &mut self.agents,
                env: &*env,
                x: &mut self.scratch.x,
                epsilon: epsilon_high,
                rng: &mut self.st.rng,
                novelty: self.cfg.hier.explore_novelty,
                visits: &self.st.visits,
                frame: &self.parts.frame,
                spaces: &self.parts.spaces,
                weight: &mut self.scratch.weight,
            };
            let target =
                self.stack.target(&self.episode.grid, env.belief(), &obs, &mut explore, &mut self.episode.ended);
            self.options_ended(&*env);

            let low_obs = obs.with_goal(target);
            env.encode(&low_obs, &mut self.scratch.x);
            let action = self.agents[0].act(&self.scratch.x, epsilon, &mut self.st.rng);
            let expert = match (env.belief().filter(|_| self.cfg.dqn.teacher > 0.0), self.cfg.dqn.teacher_map) {
                (None, _) => 0,
                (Some(belief), TeacherMap::Belief) => self.scratch.teacher.labels(belief, low_obs.agent, low_obs.goal),
                (Some(_), TeacherMap::Terrain) => {
                    self.scratch.teacher.labels_on_map(&self.episode.grid, low_obs.agent, low_obs.goal)
                }
            };
            let step = env.step(action);
            if let Some(s) = sink.as_deref_mut() {
                let subgoals: Vec<(usize, Cell)> = self.stack.frames().iter().map(|f| (f.level, f.subgoal)).collect();
                s.step(action, &step, &subgoals);
                report_sensed(s, &*env, step.obs.agent, &[]);
            }
            self.stack.moved(step.reward);
            self.record_path(&obs, &step, env.field());
            let info = StepInfo { physics: None, ..step.info };
            let (next, next_view) = (step.obs.agent, step.obs.view);
            self.episode.moves.push(Transition { obs: low_obs, action: action as u32, next, next_view, info, expert });
            self.st.env_steps += 1;
            self.st.visits[self.parts.frame.index(step.obs.agent)] += 1;
            self.learn_level(&*env, 0, self.st.env_steps);
            obs = step.obs;
            if let Some(outcome) = step.outcome() {
                self.episode.ended.clear();
                self.stack.finish(&self.episode.grid, &obs, outcome, &mut self.episode.ended);
                self.options_ended(&*env);
                self.flush_all();
                break (outcome, step.info.steps);
            }
        };
        if let Some(s) = sink {
            s.end(outcome);
        }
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
        let (cfg, st, frame) = (self.cfg, &mut self.st, &self.parts.frame);
        st.episodes += 1;
        if !(practice && cfg.practice.random_start) {
            cfg.practice.update(&mut st.goal_success, frame, goal, outcome == Outcome::Success);
        }
        if practice {
            st.practice_episodes += 1;
        } else {
            st.successes += (outcome == Outcome::Success) as u64;
            st.window.add(outcome, steps, self.episode.subgoals);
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

    /// Greedy evaluation of the current networks (level 0 first), which it returns.
    pub(super) fn evaluate(
        &self,
        env: &mut dyn Env,
        sink: Option<&mut dyn EpisodeSink>,
    ) -> Result<(EvalReport, Vec<Mlp>), Error> {
        let nets: Vec<Mlp> = self.agents.iter().map(|a| a.network().clone()).collect();
        let cells = env.task().terrain.grid.len();
        let mut policy = greedy_policy(self.stack.spec(), &nets[0], &nets[1..], cells, self.cfg.acting());
        Ok((evaluate_plan(env, policy.as_mut(), &self.plan, sink)?, nets))
    }

    /// The whole state of the run between two episodes.
    pub(super) fn snapshot(&self, env: &dyn Env, elapsed_s: f64) -> TrainState {
        TrainState {
            config: self.cfg.config().clone(),
            agents: self.agents.iter().map(Dqn::state).collect(),
            env_random: env.random_state(),
            elapsed_s,
            run: self.st.clone(),
        }
    }

    /// Records a move of the episode's path from `obs`, on field `field`.
    fn record_path(&mut self, obs: &Observation, step: &crate::world::env::Step, field: usize) {
        if self.parts.virtual_options {
            let collision = step.info.collision.is_some();
            let (agent, view, goal, field) = (obs.agent, obs.view, obs.goal, field as u16);
            let next_view = step.obs.view;
            self.episode.path.push(PathStep { agent, view, next: step.obs.agent, next_view, goal, collision, field });
        }
    }
}
