//! A training run's recording: the metrics, the text log, and the episodes that fit its budget.

use re_sdk::RecordingStream;
use re_sdk_types::archetypes::{Scalars, SeriesLines, TextLog};
use re_sdk_types::components::Color;

use super::episode::EpisodeLogger;
use super::stream::rr_error;
use super::terrain::log_terrain;
use crate::agent::nn::Mlp;
use crate::error::Error;
use crate::train::{
    BestPolicy, EpisodeSink, EvalReport, Progress, RecordConfig, TrainObserver, TrainState, WindowStats,
};
use crate::world::env::{ObsEncoding, Task};
use crate::world::physics::RoverConfig;
use crate::world::terrain::Terrain;

/// A training observer that records the run (and passes every event on to `inner`).
pub struct RunRecorder<O> {
    logger: EpisodeLogger,
    evals: EpisodeLogger,
    cfg: RecordConfig,
    full: bool,
    inner: O,
}

/// What a run's recording shows besides the episodes.
#[derive(Clone, Copy, Debug)]
pub struct RecordSetup {
    /// Rocks lower than this are drawn as driven over.
    pub hazard_height: f32,
    /// The rover's footprint.
    pub rover: RoverConfig,
    /// The observation encoding (for the value map).
    pub encoding: ObsEncoding,
}

impl<O: TrainObserver> RunRecorder<O> {
    /// Records a run on `terrain` into `rec` (opened with [`open`](super::open)) as `cfg` says, passing every event
    /// on to `inner`.
    pub fn new(
        rec: RecordingStream,
        terrain: &Terrain,
        setup: RecordSetup,
        cfg: RecordConfig,
        inner: O,
    ) -> Result<Self, Error> {
        log_terrain(&rec, terrain, setup.hazard_height)?;
        for (path, name, (r, g, b)) in [
            ("metrics/train/success", "success", (30, 140, 60)),
            ("metrics/train/collision", "collision", (200, 40, 40)),
            ("metrics/train/timeout", "timeout", (230, 150, 20)),
            ("metrics/train/epsilon", "ε", (110, 110, 110)),
            ("metrics/train/loss", "loss", (40, 80, 200)),
            ("metrics/train/subgoal", "subgoals reached", (140, 60, 170)),
            ("metrics/eval/success", "greedy success", (30, 140, 60)),
            ("metrics/eval/spl", "SPL", (40, 80, 200)),
        ] {
            let series = SeriesLines::new().with_names([name]).with_colors([Color::from_rgb(r, g, b)]);
            rec.log_static(path, &series).map_err(|e| rr_error(path.as_ref(), e))?;
        }
        let s = terrain.cell_size;
        let logger = EpisodeLogger::new(rec.clone(), "train", s, setup.rover)
            .with_values(Task::new(terrain.clone())?, setup.encoding);
        Ok(Self { logger, evals: EpisodeLogger::new(rec, "eval", s, setup.rover).numbered(), cfg, full: false, inner })
    }

    /// Estimated bytes logged.
    pub fn bytes(&self) -> u64 {
        self.logger.bytes + self.evals.bytes
    }

    /// The observer events are passed on to.
    pub fn inner(&self) -> &O {
        &self.inner
    }

    /// Writes what is buffered (the file's footer follows when the last handle of the stream drops).
    pub fn flush(&self) {
        let _ = self.logger.rec.flush_blocking();
    }

    fn room(&mut self) -> bool {
        if !self.full && self.bytes() > self.cfg.max_mb * 1_000_000 {
            self.full = true;
            let text =
                format!("the recording reached record.max_mb = {} MB: no more episodes are recorded", self.cfg.max_mb);
            let _ = self.logger.rec.log("log", &TextLog::new(text).with_level("WARN"));
        }
        !self.full
    }
}

impl<O: TrainObserver> TrainObserver for RunRecorder<O> {
    fn on_episode(&mut self, progress: &Progress) {
        self.inner.on_episode(progress);
    }

    fn on_window(&mut self, w: &WindowStats) {
        let rec = &self.logger.rec;
        rec.reset_time();
        rec.set_time_sequence("episode", w.episode as i64);
        for (path, v) in [
            ("metrics/train/success", w.success_rate),
            ("metrics/train/collision", w.collision_rate),
            ("metrics/train/timeout", w.timeout_rate),
            ("metrics/train/epsilon", w.epsilon),
            ("metrics/train/loss", w.loss),
            ("metrics/train/subgoal", w.subgoal_rate),
        ] {
            // NaN: no gradient step yet, or no subgoals (a flat learner).
            if v.is_nan() {
                continue;
            }
            let _ = rec.log(path, &Scalars::single(v));
        }
        self.inner.on_window(w);
    }

    fn on_eval(&mut self, episode: u64, report: &EvalReport, nets: &[Mlp]) -> Result<(), Error> {
        let rec = &self.logger.rec;
        rec.reset_time();
        rec.set_time_sequence("episode", episode as i64);
        let _ = rec.log("metrics/eval/success", &Scalars::single(report.stats.success_rate));
        let _ = rec.log("metrics/eval/spl", &Scalars::single(report.stats.spl));
        if let Some(net) = nets.first() {
            self.logger.set_value_net(net);
        }
        self.inner.on_eval(episode, report, nets)
    }

    fn on_best(&mut self, best: &BestPolicy) -> Result<(), Error> {
        self.inner.on_best(best)
    }

    fn on_state(&mut self, state: &TrainState) -> Result<(), Error> {
        self.inner.on_state(state)
    }

    fn train_sink(&mut self, episode: u64) -> Option<&mut dyn EpisodeSink> {
        if self.cfg.every == 0 || !episode.is_multiple_of(self.cfg.every) || !self.room() {
            return None;
        }
        self.logger.at(episode);
        Some(&mut self.logger)
    }

    fn eval_sink(&mut self, episode: u64) -> Option<&mut dyn EpisodeSink> {
        if !self.cfg.evals || !self.room() {
            return None;
        }
        self.evals.at(episode);
        Some(&mut self.evals)
    }
}
