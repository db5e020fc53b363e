//! What every level stores and learns from: a level's episode committed to its replay buffer when it
//! ends, and one learning routine for every level — after each of its decisions (a move, or a subgoal),
//! a level that has waited `learning_starts` decisions takes `gradient_steps` gradient steps every
//! `train_freq` decisions, on a batch drawn from its replay, and updates its target network every
//! `target_update_interval`. The levels differ only in how a batch is drawn: the moves' with HER (or
//! shaping), the high levels' from their options in hindsight, with the valid subgoals of the next state.

use super::trainer::Trainer;
use crate::agent::DqnConfig;
use crate::agent::hierarchy::{
    Discount, HighLearning, MoveHindsight, OptionTransition, VirtualLevel, blocked_for, sample_options,
    sample_virtual_options,
};
use crate::agent::replay::sample_her;
use crate::agent::symmetric::{ActionFrame, turn_batch};
use crate::world::env::Env;

impl Trainer<'_> {
    /// The settings of level `level`'s learner: the moves' or the high levels'.
    fn level_config(&self, level: usize) -> &DqnConfig {
        if level == 0 { &self.cfg.dqn } else { &self.cfg.high }
    }

    /// Level `level`'s learning after its `n`-th decision (moves for level 0): gradient steps on batches
    /// drawn from its replay when they are due, and the target network's update.
    pub(super) fn learn_level(&mut self, env: &dyn Env, level: usize, n: u64) {
        let d = self.level_config(level);
        let (starts, freq, steps, target) =
            (d.learning_starts, d.train_freq, d.gradient_steps, d.target_update_interval);
        // The schedule owns the step size: it moves with the episodes done.
        let lr = d.learning_rate(self.progress_fraction());
        let held = if level == 0 { !self.st.buffer.is_empty() } else { !self.st.option_buffers[level - 1].is_empty() };
        if n >= starts && n.is_multiple_of(freq) && held {
            for _ in 0..steps {
                if level == 0 {
                    self.draw_moves(env);
                } else {
                    self.draw_options(env, level);
                }
                if self.scratch.batch.is_empty() {
                    continue;
                }
                let loss = self.agents[level].learn(&self.scratch.batch, lr);
                if !loss.is_finite() {
                    self.diverged.get_or_insert(level);
                }
                if level == 0 {
                    self.st.window.loss_sum += loss as f64;
                    self.st.window.loss_n += 1;
                }
            }
        }
        if n.is_multiple_of(target) {
            self.agents[level].update_target();
        }
    }

    /// A batch of moves into the scratch batch: relabelled by HER for the learners that use it, shaped
    /// for DQN-SHAPE, turned by random symmetries for a local learner.
    fn draw_moves(&mut self, env: &dyn Env) {
        let cfg = self.cfg;
        let d = &cfg.dqn;
        let her = self.parts.recipe.her.then_some(&cfg.her);
        let (s, st) = (&mut self.scratch, &mut self.st);
        sample_her(&st.buffer, her, env, d.batch_size, &mut st.rng, &mut s.samples);
        s.batch.clear();
        for sample in &s.samples {
            let bonus =
                if self.parts.recipe.shaped { cfg.shape.bonus(&sample.obs, &sample.next, d.gamma) } else { 0.0 };
            s.batch.push(env, sample, sample.reward + bonus);
        }
        if let Some(turns) = &self.parts.turns {
            turn_batch(&mut s.batch, turns, ActionFrame::Moves, &mut st.rng, &mut s.turn);
        }
    }

    /// A batch of level `level ≥ 1`'s options into the scratch batch: drawn from its replay as its
    /// learning says (in hindsight for GDH-DQN, with virtual options beside them), each with the
    /// subgoals valid from its next state on the field it ran on, its discount per move when
    /// `hier.discount` says so, turned by random symmetries for a local learner with window subgoals.
    fn draw_options(&mut self, env: &dyn Env, level: usize) {
        let cfg = self.cfg;
        let h = &cfg.high;
        let spec = self.stack.spec();
        let (space, reach) = (*spec.space(level), spec.reach(level - 1));
        let n_virtual = if self.parts.virtual_options {
            (h.batch_size as f64 * cfg.hier.virtual_fraction).round() as usize
        } else {
            0
        };
        let learning = &self.learning[level - 1];
        let (s, st) = (&mut self.scratch, &mut self.st);
        sample_options(&st.option_buffers[level - 1], learning, h.batch_size - n_virtual, &mut st.rng, &mut s.samples);
        if let HighLearning::Hindsight { reward, her } = learning
            && n_virtual > 0
        {
            let top = level + 1 == self.agents.len();
            let virtual_level = VirtualLevel { space: &space, reach, top, reward, her };
            sample_virtual_options(&st.paths, &virtual_level, n_virtual, &mut st.rng, &mut s.extra);
            s.samples.extend_from_slice(&s.extra);
        }
        s.batch.clear();
        let per_move = cfg.hier.discount == Discount::PerMove;
        for sample in &s.samples {
            s.batch.push(env, sample, sample.reward);
            // Judged on the field the option ran on, not the one in use now.
            let grid = &env.field_task(sample.field as usize).terrain.grid;
            let space = space.on_map(grid.width(), grid.height());
            space.valid(
                &blocked_for(spec, grid, &sample.next),
                &sample.next.view,
                sample.next.agent,
                reach,
                &mut s.valid,
            );
            s.batch.next_valid.extend_from_slice(&s.valid);
            if per_move {
                s.batch.discounts.push(h.gamma.powi(sample.moves as i32));
            }
        }
        if let Some(frame) = ActionFrame::of_space(&space)
            && let Some(turns) = &self.parts.turns
        {
            turn_batch(&mut s.batch, turns, frame, &mut st.rng, &mut s.turn);
        }
    }

    /// Turns the options that just ended (innermost first) into their levels' transitions: the level
    /// below's episode under the option goes into its buffer, the option joins its own level's episode,
    /// and the level counts a decision (and may learn).
    pub(super) fn options_ended(&mut self, env: &dyn Env) {
        for i in 0..self.episode.ended.len() {
            let e = self.episode.ended[i];
            let level = e.frame.level;
            if level == 1 {
                self.episode.subgoals.chosen += 1;
                self.episode.subgoals.reached += e.achieved(self.stack.spec()) as u64;
            }
            // The moves stay one episode across subgoals when the low level relabels within the whole one.
            if level > 1 || self.cfg.hier.move_hindsight == MoveHindsight::Option {
                self.flush(level - 1);
            }
            let space = self.stack.spec().space(level);
            let t = OptionTransition { field: env.field() as u16, ..OptionTransition::of(&e, space) };
            for t in std::iter::once(t).chain(t.missed(space)) {
                if self.learning[level - 1].keeps(&t) {
                    self.episode.options[level - 1].push(t);
                }
            }
            self.st.decisions[level - 1] += 1;
            self.learn_level(env, level, self.st.decisions[level - 1]);
        }
    }

    /// Commits level `level`'s episode to its replay buffer.
    fn flush(&mut self, level: usize) {
        let ep = &mut self.episode;
        if level == 0 {
            if !ep.moves.is_empty() {
                self.st.buffer.push_episode(&ep.moves);
                ep.moves.clear();
            }
        } else if !ep.options[level - 1].is_empty() {
            self.st.option_buffers[level - 1].push_episode(&ep.options[level - 1]);
            ep.options[level - 1].clear();
        }
    }

    /// Commits every level's episode and the episode's path (the episode is over).
    pub(super) fn flush_all(&mut self) {
        for level in 0..self.agents.len() {
            self.flush(level);
        }
        if self.parts.virtual_options {
            self.st.paths.push_episode(&self.episode.path);
        }
        self.episode.path.clear();
    }
}

#[cfg(test)]
mod tests {
    use super::super::config::TrainConfig;
    use super::super::trainer::Trainer;
    use super::*;
    use crate::agent::Algo;
    use crate::agent::Dqn;
    use crate::agent::hierarchy::HierSpec;
    use crate::agent::hierarchy::{ActionSpace, HierConfig, Levels};
    use crate::world::env::GridEnv;
    use crate::world::env::ResetOptions;
    use crate::world::terrain::Terrain;

    fn ranges(cfg: &TrainConfig) -> Vec<(f32, f32)> {
        let env = GridEnv::new(Terrain::bundled("paper-10x10").unwrap(), 0).unwrap();
        let spec = if cfg.algo.is_hierarchical() {
            HierSpec::resolve(&cfg.hier, cfg.dqn.gamma, 0, env.task()).unwrap()
        } else {
            HierSpec::flat()
        };
        let run = cfg.resolve().unwrap();
        Trainer::new(&run, spec, &env).unwrap().agents.iter().map(Dqn::value_range).collect()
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

    /// The low level's stored episodes after `episodes` random training episodes on the 10×10 map
    /// with window subgoals, as `[start, end)` ranges.
    fn stored_move_episodes(move_hindsight: MoveHindsight, episodes: usize) -> Vec<(u64, u64)> {
        let mut env = GridEnv::new(Terrain::bundled("paper-10x10").unwrap(), 0).unwrap();
        let hier = HierConfig {
            levels: Levels::Fixed(2),
            action_space: ActionSpace::Window,
            window_radius: 2,
            move_hindsight,
            ..HierConfig::default()
        };
        let cfg = TrainConfig { hier, ..TrainConfig::default() };
        let spec = HierSpec::resolve(&cfg.hier, cfg.dqn.gamma, 0, env.task()).unwrap();
        let run = cfg.resolve().unwrap();
        let mut t = Trainer::new(&run, spec, &env).unwrap();
        for _ in 0..episodes {
            t.run_episode(&mut env, ResetOptions::default(), (1.0, 1.0), None).unwrap();
        }
        let b = &t.st.buffer;
        let mut ranges: Vec<(u64, u64)> =
            (b.oldest()..b.total()).map(|i| b.get(i).map(|s| (s.episode_start, s.episode_end)).unwrap()).collect();
        ranges.dedup();
        ranges
    }

    #[test]
    fn the_moves_relabel_within_one_subgoal_or_within_the_whole_episode() {
        let per_option = stored_move_episodes(MoveHindsight::Option, 10);
        let per_episode = stored_move_episodes(MoveHindsight::Episode, 10);
        // The same random stream drives both: the same moves, cut differently.
        assert_eq!(per_option.last().unwrap().1, per_episode.last().unwrap().1);
        assert_eq!(per_episode.len(), 10, "one stored episode per episode: {per_episode:?}");
        assert!(per_option.len() > 10, "several subgoals in some episode: {per_option:?}");
        // A window subgoal gets at most subgoal_steps (8) moves.
        assert!(per_option.iter().all(|(a, b)| b - a <= 8), "{per_option:?}");
        assert!(per_episode.iter().any(|(a, b)| b - a > 8), "{per_episode:?}");
    }
}
