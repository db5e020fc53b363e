//! Recordings for the Rerun viewer: the terrain, episodes on the grid and in physics, the value map, the
//! training metrics and a text log, under stable entity paths.
//!
//! Entity paths (all in metres, x east, y north; `world` carries a static transform that flips y, since
//! Rerun's 2-D views draw +y downwards):
//!
//! | path | what | when |
//! |---|---|---|
//! | `world/terrain/boundary` | the field's edge | static |
//! | `world/terrain/rocks/obstacle`, `world/terrain/rocks/low` | rock outlines: obstacles, and rocks driven over | static |
//! | `world/terrain/craters` | crater discs (impassable interior) and rims | static |
//! | `world/terrain/sand` | sand patch outlines, labelled with their slip | static |
//! | `world/terrain/blocked` | the grid's blocked cells | static |
//! | `world/terrain/start` | the start | static |
//! | `world/values` | the low level's max-Q for the episode's goal, one disc per free cell | each recorded training episode |
//! | `world/{train,eval,grid,physics}/goal` | the episode's goal | per episode |
//! | `world/{…}/rover` | the rover's footprint (rotated), labelled with the move and its outcome | per move |
//! | `world/{…}/path` | the cells' centres (grid) or poses (physics) so far | per move |
//! | `world/{…}/subgoals` | the subgoals under way, labelled with the level that chose them | per move |
//! | `world/{…}/contacts` | contact points (physics) | per contact |
//! | `metrics/train/{success,collision,timeout,epsilon,loss,subgoal}` | per window of training episodes (`subgoal`: the hierarchies' share of level 1's subgoals reached) | per window |
//! | `metrics/eval/{success,spl}` | greedy evaluations | per evaluation |
//! | `log` | one line per recorded episode: where it went and how it ended | per episode |
//!
//! Timelines: `episode` (the training episode; for evaluation episodes, the training episode after which
//! the evaluation ran), `eval_episode` (running number of evaluation episodes), `step` (moves within an
//! episode) and `sim_time` (simulated seconds, physics). The recording opens with a map view beside the
//! metric plots and the log (its default blueprint).

use std::path::Path;

use rerun::blueprint::{Blueprint, Horizontal, Spatial2DView, TextLogView, TimeSeriesView, Vertical};
use rerun::{Color, LineStrips2D, Points2D, RecordingStream, RecordingStreamBuilder, Scalars, SeriesLines, TextLog};

use crate::config::RecordConfig;
use crate::env::{Action, ObsEncoding, Observation, Outcome, Step, Task};
use crate::error::Error;
use crate::eval::{EpisodeSink, EvalReport};
use crate::grid::{Cell, Move};
use crate::nn::Mlp;
use crate::physics::RoverConfig;
use crate::terrain::Terrain;
use crate::terrain::field::CraterObstacle;
use crate::train::{Progress, TrainObserver, TrainState, WindowStats};

/// The application id of marsnav's recordings.
pub const APP_ID: &str = "marsnav";

/// Where a recording goes besides its file.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub enum Viewer {
    /// The file only.
    #[default]
    None,
    /// Start a viewer found on PATH (`rerun`) and stream to it too.
    Spawn,
    /// Stream to a running viewer at this URL too (`rerun+http://HOST:PORT/proxy`).
    Connect(String),
}

fn rr_error(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::Report { path: path.into(), reason: format!("recording: {e}") }
}

/// What a recording's default blueprint shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layout {
    /// A training run: the episode log and the training and evaluation plots beside the map, on the
    /// `episode` timeline.
    Training,
    /// Greedy episodes (`record`, `transfer`): the episode log beside the map, on `eval_episode`.
    Episodes,
}

/// The default blueprint of `layout`, following the latest data; the side panels start collapsed to
/// leave the room to the views.
fn blueprint(layout: Layout) -> Blueprint {
    use rerun::blueprint::components::{PanelState, PlayState};
    use rerun::blueprint::{BlueprintPanel, SelectionPanel, TimePanel};
    // The map view's origin is the root so that `world`'s flip applies to what it shows.
    let map = Spatial2DView::new("map").with_origin("/").with_contents(["/world/**"]);
    let log = TextLogView::new("episodes").with_origin("log");
    let (left, timeline) = match layout {
        Layout::Training => (
            Vertical::new([
                log.into(),
                TimeSeriesView::new("training (per window)").with_origin("metrics/train").into(),
                TimeSeriesView::new("greedy evaluation").with_origin("metrics/eval").into(),
            ])
            .with_row_shares([0.44, 0.28, 0.28])
            .into(),
            "episode",
        ),
        Layout::Episodes => (log.into(), "eval_episode"),
    };
    Blueprint::new(Horizontal::new([left, map.into()]).with_column_shares([0.4, 0.6]))
        .with_blueprint_panel(BlueprintPanel::new().with_state(PanelState::Collapsed))
        .with_selection_panel(SelectionPanel::new().with_state(PanelState::Collapsed))
        .with_time_panel(TimePanel::new().with_timeline(timeline).with_play_state(PlayState::Following))
}

/// Opens a recording into `file` (its folder must exist), and to a viewer if asked, laid out as
/// `layout`. A viewer that cannot be reached is reported on stderr and the file is still written (never
/// a hang: `--connect` probes the address first).
pub fn open(file: &Path, viewer: &Viewer, layout: Layout) -> Result<RecordingStream, Error> {
    if let Some(dir) = file.parent().filter(|d| !d.as_os_str().is_empty() && !d.is_dir()) {
        return Err(rr_error(file, format!("the folder {} does not exist", dir.display())));
    }
    let file_sink =
        rerun::sink::FileSink::new(file).map_err(|e| rr_error(file, format!("cannot write the file: {e}")))?;
    let builder = RecordingStreamBuilder::new(APP_ID).with_blueprint(blueprint(layout));
    let grpc = match viewer {
        Viewer::None => None,
        Viewer::Spawn => match rerun::spawn(&rerun::SpawnOptions::default()) {
            Ok(_) => Some(format!("rerun+http://127.0.0.1:{}/proxy", rerun::DEFAULT_SERVER_PORT)),
            Err(e) => {
                let first = e.to_string().lines().next().unwrap_or_default().to_string();
                eprintln!("note: no viewer started ({first}); the recording is still written to {}", file.display());
                None
            }
        },
        Viewer::Connect(url) => {
            if reachable(url) {
                Some(url.clone())
            } else {
                eprintln!("note: no viewer answers at {url}; the recording is written to {} only", file.display());
                None
            }
        }
    };
    let rec = match grpc {
        Some(url) => {
            let uri: rerun::external::re_uri::ProxyUri =
                url.parse().map_err(|e| rr_error(file, format!("bad viewer address {url}: {e}")))?;
            builder.set_sinks((file_sink, rerun::sink::GrpcSink::new(uri)))
        }
        None => builder.set_sinks((file_sink,)),
    }
    .map_err(|e| rr_error(file, e))?;
    Ok(rec)
}

/// Whether a TCP connection to the host and port of `url` opens within a second.
fn reachable(url: &str) -> bool {
    use std::net::ToSocketAddrs;
    let rest = url.split("://").nth(1).unwrap_or(url);
    let host_port = rest.split('/').next().unwrap_or_default();
    let Ok(addrs) = host_port.to_socket_addrs() else { return false };
    addrs.into_iter().any(|a| std::net::TcpStream::connect_timeout(&a, std::time::Duration::from_secs(1)).is_ok())
}

/// A closed polygon as a line strip.
fn closed(points: &[[f32; 2]]) -> Vec<[f32; 2]> {
    let mut v = points.to_vec();
    if let Some(&first) = points.first() {
        v.push(first);
    }
    v
}

fn circle(centre: [f32; 2], r: f32) -> Vec<[f32; 2]> {
    (0..=48)
        .map(|k| k as f32 * std::f32::consts::TAU / 48.0)
        .map(|a| [centre[0] + r * a.cos(), centre[1] + r * a.sin()])
        .collect()
}

/// Logs `terrain` as static entities under `world/terrain`; `hazard_height` separates obstacle rocks.
pub fn log_terrain(rec: &RecordingStream, terrain: &Terrain, hazard_height: f32) -> Result<(), Error> {
    let e = |e: rerun::RecordingStreamError| Error::Report { path: "recording".into(), reason: e.to_string() };
    let field = terrain.field();
    let [sx, sy] = field.size;
    rec.log_static("world", &rerun::Transform3D::from_scale([1.0, -1.0, 1.0])).map_err(e)?;
    rec.log_static(
        "world/terrain/boundary",
        &LineStrips2D::new([closed(&[[0.0, 0.0], [sx, 0.0], [sx, sy], [0.0, sy]])])
            .with_colors([Color::from_rgb(120, 120, 120)])
            .with_radii([0.08]),
    )
    .map_err(e)?;
    let (high, low): (Vec<_>, Vec<_>) = field.rocks.iter().partition(|r| r.height >= hazard_height);
    for (path, rocks, color) in [
        ("world/terrain/rocks/obstacle", high, Color::from_rgb(70, 45, 35)),
        ("world/terrain/rocks/low", low, Color::from_rgb(175, 140, 115)),
    ] {
        if !rocks.is_empty() {
            let strips: Vec<Vec<[f32; 2]>> = rocks.iter().map(|r| closed(&r.vertices)).collect();
            rec.log_static(path, &LineStrips2D::new(strips).with_colors([color]).with_radii([0.1])).map_err(e)?;
        }
    }
    if !field.craters.is_empty() {
        let mut strips = Vec::new();
        for c in &field.craters {
            strips.push(circle(c.centre, c.radius));
            if c.obstacle == CraterObstacle::Rim {
                strips.push(circle(c.centre, c.radius - c.rim_width));
            }
        }
        rec.log_static(
            "world/terrain/craters",
            &LineStrips2D::new(strips).with_colors([Color::from_rgb(120, 75, 50)]).with_radii([0.1]),
        )
        .map_err(e)?;
    }
    if !field.sand.is_empty() {
        let strips: Vec<Vec<[f32; 2]>> = field.sand.iter().map(|s| closed(&s.vertices)).collect();
        let labels: Vec<String> = field.sand.iter().map(|s| format!("sand, slip {:.2}", s.slip)).collect();
        rec.log_static(
            "world/terrain/sand",
            &LineStrips2D::new(strips)
                .with_colors([Color::from_rgb(225, 190, 90)])
                .with_radii([0.1])
                .with_labels(labels),
        )
        .map_err(e)?;
    }
    let g = &terrain.grid;
    let s = terrain.cell_size;
    let blocked: Vec<Cell> = (0..g.len()).map(|i| g.cell(i)).filter(|&c| g.is_blocked(c)).collect();
    if !blocked.is_empty() {
        let mins: Vec<[f32; 2]> = blocked.iter().map(|c| [c.x as f32 * s, c.y as f32 * s]).collect();
        rec.log_static(
            "world/terrain/blocked",
            &rerun::Boxes2D::from_mins_and_sizes(mins, vec![[s, s]; blocked.len()])
                .with_colors([Color::from_unmultiplied_rgba(60, 60, 140, 160)])
                .with_radii([0.05]),
        )
        .map_err(e)?;
    }
    rec.log_static(
        "world/terrain/start",
        &Points2D::new([field.start.position])
            .with_colors([Color::from_rgb(30, 90, 220)])
            .with_radii([0.6])
            .with_labels(["start"]),
    )
    .map_err(e)?;
    Ok(())
}

/// Colours of the levels' subgoals, level 1 first.
const LEVEL_COLORS: [(u8, u8, u8); 4] = [(230, 120, 20), (170, 40, 160), (20, 150, 150), (90, 90, 90)];

/// Logs one episode's moves under `world/PREFIX/…` (a [`EpisodeSink`]).
pub struct EpisodeLogger {
    rec: RecordingStream,
    prefix: &'static str,
    cell_size: f32,
    rover: RoverConfig,
    /// (timeline, value) of the episode, set before every log call.
    episode: i64,
    eval_episode: Option<i64>,
    step: i64,
    path: Vec<[f32; 2]>,
    heading: f32,
    goal: Cell,
    start: Cell,
    values: Option<ValueMap>,
    /// Estimated bytes logged so far.
    pub bytes: u64,
}

/// What the value map needs: the task, the observation encoding and the low level's network.
struct ValueMap {
    task: Task,
    encoding: ObsEncoding,
    net: Option<Mlp>,
}

impl ValueMap {
    /// The low level's max-Q for `goal` over every free cell, as coloured discs under `world/values`;
    /// returns the estimated bytes.
    fn log(&self, rec: &RecordingStream, goal: Cell) -> u64 {
        let Some(net) = &self.net else { return 0 };
        let g = &self.task.terrain.grid;
        let mut x = vec![0.0; self.task.obs_dim(self.encoding)];
        let mut buf = net.single_buffer();
        let (mut points, mut values) = (Vec::new(), Vec::new());
        let s = self.task.terrain.cell_size;
        for i in 0..g.len() {
            let c = g.cell(i);
            if g.is_blocked(c) {
                continue;
            }
            self.task.encode(self.encoding, &Observation { agent: c, goal }, &mut x);
            let q = net.forward_one(&x, &mut buf);
            points.push([(c.x as f32 + 0.5) * s, (c.y as f32 + 0.5) * s]);
            values.push(q.iter().copied().fold(f32::NEG_INFINITY, f32::max));
        }
        // Values run from −1 (a collision ahead) to 1 (the goal next): red through yellow to green.
        let colors: Vec<Color> = values
            .iter()
            .map(|&v| {
                let t = ((v + 1.0) / 2.0).clamp(0.0, 1.0);
                Color::from_unmultiplied_rgba((255.0 * (1.0 - t)) as u8, (200.0 * t + 55.0) as u8, 60, 90)
            })
            .collect();
        let labels: Vec<String> = values.iter().map(|v| format!("max Q {v:.2}")).collect();
        let n = points.len() as u64;
        let arch =
            Points2D::new(points).with_colors(colors).with_radii([0.3 * s]).with_labels(labels).with_show_labels(false);
        let _ = rec.log("world/values", &arch);
        40 * n
    }
}

impl EpisodeLogger {
    /// A logger of episodes under `world/{prefix}` on `rec`.
    pub fn new(rec: RecordingStream, prefix: &'static str, cell_size: f32, rover: RoverConfig) -> Self {
        Self {
            rec,
            prefix,
            cell_size,
            rover,
            episode: 0,
            eval_episode: None,
            step: 0,
            path: Vec::new(),
            heading: std::f32::consts::FRAC_PI_2,
            goal: Cell::new(0, 0),
            start: Cell::new(0, 0),
            values: None,
            bytes: 0,
        }
    }

    /// Evaluation episodes: numbered on the `eval_episode` timeline from 1.
    pub fn numbered(mut self) -> Self {
        self.eval_episode = Some(0);
        self
    }

    /// Draws the value map of `net` over `task` for each episode's goal as it begins.
    pub fn with_values(mut self, task: Task, encoding: ObsEncoding) -> Self {
        self.values = Some(ValueMap { task, encoding, net: None });
        self
    }

    /// The network of the value map (the low level's).
    pub fn set_value_net(&mut self, net: &Mlp) {
        if let Some(v) = &mut self.values {
            v.net = Some(net.clone());
        }
    }

    /// The next episodes belong to training episode `episode`.
    pub fn at(&mut self, episode: u64) {
        self.episode = episode as i64;
    }

    fn times(&self) {
        // Only this episode's timelines: what an earlier episode set must not stick to its rows.
        self.rec.reset_time();
        self.rec.set_time_sequence("episode", self.episode);
        if let Some(e) = self.eval_episode {
            self.rec.set_time_sequence("eval_episode", e);
        }
        self.rec.set_time_sequence("step", self.step);
    }

    fn centre(&self, c: Cell) -> [f32; 2] {
        [(c.x as f32 + 0.5) * self.cell_size, (c.y as f32 + 0.5) * self.cell_size]
    }

    fn footprint(&self, at: [f32; 2], heading: f32) -> Vec<[f32; 2]> {
        let (hl, hw) = (self.rover.length / 2.0, self.rover.width / 2.0);
        let (c, s) = (heading.cos(), heading.sin());
        let corner = |dx: f32, dy: f32| [at[0] + dx * c - dy * s, at[1] + dx * s + dy * c];
        let mut v = vec![corner(hl, hw), corner(-hl, hw), corner(-hl, -hw), corner(hl, -hw)];
        v.push(v[0]);
        // A nose line shows the heading.
        v.push(corner(hl * 0.4, 0.0));
        v.push(corner(hl, -hw));
        v
    }

    fn log(&mut self, what: &str, arch: &impl rerun::AsComponents, bytes: u64) {
        // A failed log call only loses this entry; recording errors must not stop training.
        let _ = self.rec.log(format!("world/{}/{what}", self.prefix), arch);
        self.bytes += bytes + 64;
    }
}

impl EpisodeSink for EpisodeLogger {
    fn begin(&mut self, obs: &Observation) {
        self.step = 0;
        if let Some(e) = &mut self.eval_episode {
            *e += 1;
        }
        self.start = obs.agent;
        self.goal = obs.goal;
        self.heading = std::f32::consts::FRAC_PI_2;
        self.path = vec![self.centre(obs.agent)];
        self.times();
        let goal = self.centre(obs.goal);
        self.log(
            "goal",
            &Points2D::new([goal]).with_colors([Color::from_rgb(20, 170, 60)]).with_radii([0.9]).with_labels(["goal"]),
            16,
        );
        let rover = self.footprint(self.path[0], self.heading);
        self.log(
            "rover",
            &LineStrips2D::new([rover]).with_colors([Color::from_rgb(30, 90, 220)]).with_radii([0.1]),
            64,
        );
        self.log("path", &LineStrips2D::clear_fields(), 0);
        self.log("contacts", &Points2D::clear_fields(), 0);
        self.log("subgoals", &Points2D::clear_fields(), 0);
        if let Some(v) = &self.values {
            self.bytes += v.log(&self.rec, obs.goal);
        }
    }

    fn step(&mut self, action: Action, step: &Step, subgoals: &[(usize, Cell)]) {
        self.step += 1;
        self.times();
        let (at, heading) = match &step.info.physics {
            Some(p) => {
                self.rec.set_duration_secs("sim_time", p.sim_time as f64);
                ([p.pose.x, p.pose.y], p.pose.heading)
            }
            None => {
                let (dx, dy) = Move::from_index(action).map_or((0, 1), Move::delta);
                (self.centre(step.obs.agent), (dy as f32).atan2(dx as f32))
            }
        };
        self.heading = heading;
        self.path.push(at);
        let color = match step.outcome() {
            Some(Outcome::Collision) => Color::from_rgb(210, 40, 40),
            Some(Outcome::Success) => Color::from_rgb(20, 170, 60),
            _ => Color::from_rgb(30, 90, 220),
        };
        // Each move's outcome, on the footprint: the move, the cell it ended in, and how the episode ended.
        let m = Move::from_index(action).map_or_else(|| "?".to_string(), |m| format!("{m:?}").to_lowercase());
        let end = match step.outcome() {
            Some(o) => format!(": {o:?}"),
            None if step.info.physics.is_some_and(|p| !p.arrived) => ": stopped short".to_string(),
            None => String::new(),
        };
        let label = format!("move {}: {m} → {}{end}", self.step, step.obs.agent);
        let rover = LineStrips2D::new([self.footprint(at, heading)])
            .with_colors([color])
            .with_radii([0.1])
            .with_labels([label]);
        self.log("rover", &rover, 96);
        let path = self.path.clone();
        let n = path.len() as u64;
        self.log(
            "path",
            &LineStrips2D::new([path]).with_colors([Color::from_rgb(30, 90, 220)]).with_radii([0.15]),
            8 * n,
        );
        if !subgoals.is_empty() {
            let points: Vec<[f32; 2]> = subgoals.iter().map(|&(_, c)| self.centre(c)).collect();
            let colors: Vec<Color> = subgoals
                .iter()
                .map(|&(l, _)| {
                    let (r, g, b) = LEVEL_COLORS[(l.max(1) - 1).min(LEVEL_COLORS.len() - 1)];
                    Color::from_rgb(r, g, b)
                })
                .collect();
            let labels: Vec<String> = subgoals.iter().map(|&(l, c)| format!("level {l}: {c}")).collect();
            self.log("subgoals", &Points2D::new(points).with_colors(colors).with_radii([0.7]).with_labels(labels), 24);
        }
        if let Some(c) = step.info.physics.and_then(|p| p.contact) {
            self.log(
                "contacts",
                &Points2D::new([c.point])
                    .with_colors([Color::from_rgb(230, 30, 30)])
                    .with_radii([0.4])
                    .with_labels([format!("contact {:?}, impulse {:.1} N·s", c.obstacle, c.impulse)]),
                32,
            );
        }
    }

    fn end(&mut self, outcome: Outcome) {
        let what = match self.eval_episode {
            Some(e) if self.episode > 0 => {
                format!("{} episode {e} (after training episode {})", self.prefix, self.episode)
            }
            Some(e) => format!("{} episode {e}", self.prefix),
            None => format!("{} episode {}", self.prefix, self.episode),
        };
        let level = if outcome == Outcome::Success { "INFO" } else { "WARN" };
        let text = format!("{what}: {} → {}: {outcome:?} in {} moves", self.start, self.goal, self.step);
        let _ = self.rec.log("log", &TextLog::new(text).with_level(level));
        self.bytes += 128;
    }
}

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
    /// Records a run on `terrain` into `rec` (opened with [`open`]) as `cfg` says, passing every event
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

    fn on_best(&mut self, best: &crate::train::BestPolicy) -> Result<(), Error> {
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

/// Which goals [`record_policy`] runs.
#[derive(Clone, Debug)]
pub struct RecordSpec {
    /// Where and in which world ([`crate::run::EvalSpec`]).
    pub eval: crate::run::EvalSpec,
    /// Episodes: goals drawn from the goal set as the transfer check draws them (`None`: every goal).
    pub episodes: Option<usize>,
    /// Seed of that draw.
    pub seed: u64,
}

/// Records greedy episodes of the saved policy `policy` into `rec` (`marsnav record`); returns their
/// evaluation.
pub fn record_policy(policy: &Path, spec: &RecordSpec, rec: &RecordingStream) -> Result<EvalReport, Error> {
    let (ckpt, mut env) = crate::run::load_for(policy, &spec.eval)?;
    let terrain = env.task().terrain.clone();
    let physics = &spec.eval.physics;
    log_terrain(rec, &terrain, physics.raster.hazard_height)?;
    let goals = crate::transfer::draw_goals(&env.task().goals, spec.episodes, spec.seed);
    let prefix = if env.kind() == "physics" { "physics" } else { "grid" };
    let mut logger = EpisodeLogger::new(rec.clone(), prefix, terrain.cell_size, physics.rover)
        .numbered()
        .with_values(Task::new(terrain.clone())?, ckpt.meta.obs);
    logger.set_value_net(&ckpt.net);
    let mut greedy = ckpt.policy(terrain.grid.len());
    crate::eval::evaluate_with(&mut *env, greedy.as_mut(), Some(&goals), Some(&mut logger))
}
