//! One episode's moves as entities: the rover, its path, the goal, the subgoals, contacts, the value map,
//! and what the rover sensed (its belief map, the sensor's range, the local window, a planner's plan,
//! the coarse rings' blocks and the trace when the observation holds them). A subgoal beyond the
//! window (a far one, a block of a coarse ring) is labelled so and joined to the rover by a line.

use re_sdk::RecordingStream;
use re_sdk_types::archetypes::{Boxes2D, LineStrips2D, Points2D, TextLog};
use re_sdk_types::components::Color;

use crate::agent::nn::Mlp;
use crate::train::{EpisodeSink, Sensed};
use crate::world::env::{Action, ObsEncoding, Observation, Outcome, Step, Task};
use crate::world::physics::RoverConfig;
use crate::world::sensing::{Knowledge, RING_BLOCKS, View, block_offset};
use crate::world::{Cell, Move};

/// Colours of the levels' subgoals, level 1 first.
const LEVEL_COLORS: [(u8, u8, u8); 4] = [(230, 120, 20), (170, 40, 160), (20, 150, 150), (90, 90, 90)];

/// Logs one episode's moves under `world/PREFIX/…` (a [`EpisodeSink`]).
pub struct EpisodeLogger {
    pub(super) rec: RecordingStream,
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
    /// Cells the belief knew when it was last logged (it is logged again only when it grew).
    known: usize,
    /// The local window's radius, as last sensed (a subgoal beyond it is a far one).
    window: Option<u16>,
    /// Whether a far subgoal's line is on view (cleared when none is left).
    far_shown: bool,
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
        // A local policy's values depend on what it sensed from each cell, which no map of the truth
        // can say: its recording shows the belief and the window instead.
        if self.encoding == ObsEncoding::Local {
            return 0;
        }
        let g = &self.task.terrain.grid;
        let sensing = crate::world::sensing::SensingConfig::default();
        let mut x = vec![0.0; self.task.obs_dim(self.encoding, &sensing)];
        let mut buf = net.single_buffer();
        let (mut points, mut values) = (Vec::new(), Vec::new());
        let s = self.task.terrain.cell_size;
        for i in 0..g.len() {
            let c = g.cell(i);
            if g.is_blocked(c) {
                continue;
            }
            self.task.encode(self.encoding, &sensing, &Observation::at(c, goal), &mut x);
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
            known: usize::MAX,
            window: None,
            far_shown: false,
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

    /// The coarse rings' blocks as the network sees them (shaded by their blocked fraction, labelled
    /// with all three), and the trace (the cells visited this episode, larger the more often), when the
    /// observation holds them.
    fn rings_and_trace(&mut self, s: &Sensed) {
        let layout = s.sensing.layout();
        if layout.scales > 0 {
            let view = View::capture(s.belief, s.agent, layout);
            let (mut centres, mut sizes, mut colors, mut labels) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
            for (ring, &side) in layout.scales().iter().enumerate() {
                for b in 0..RING_BLOCKS {
                    let (ox, oy) = block_offset(side, b);
                    let [blocked, unknown, visited] = view.block(ring, b);
                    let c = self.centre(s.agent);
                    centres.push([c[0] + ox as f32 * self.cell_size, c[1] + oy as f32 * self.cell_size]);
                    let w = side as f32 * self.cell_size;
                    sizes.push([w, w]);
                    colors.push(Color::from_unmultiplied_rgba(120, 20, 20, 30 + blocked / 2));
                    let pct = |q: u8| q as f32 / 2.55;
                    labels.push(format!(
                        "ring {} ({side}×{side} cells), block {b}: blocked {:.0} %, unknown {:.0} %, visited {:.0} %",
                        ring + 1,
                        pct(blocked),
                        pct(unknown),
                        pct(visited)
                    ));
                }
            }
            let n = centres.len() as u64;
            let boxes = Boxes2D::from_centers_and_sizes(centres, sizes).with_colors(colors).with_labels(labels);
            self.log("rings", &boxes, 80 * n);
        }
        if layout.trace {
            let b = s.belief;
            let (mut points, mut radii) = (Vec::new(), Vec::new());
            for y in 0..b.height() {
                for x in 0..b.width() {
                    let n = b.visits_at(x as i32, y as i32);
                    if n > 0 {
                        points.push(self.centre(Cell::new(x, y)));
                        radii.push(0.12 * self.cell_size * n.min(3) as f32);
                    }
                }
            }
            let n = points.len() as u64;
            let trace = Points2D::new(points).with_radii(radii).with_colors([Color::from_rgb(150, 60, 200)]);
            self.log("trace", &trace, 12 * n);
        }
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

    fn log(&mut self, what: &str, arch: &impl re_sdk::AsComponents, bytes: u64) {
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
        self.log("far_subgoal", &LineStrips2D::clear_fields(), 0);
        self.far_shown = false;
        self.log("plan", &LineStrips2D::clear_fields(), 0);
        self.known = usize::MAX;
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
            let agent = step.obs.agent;
            let far = |c: Cell| self.window.is_some_and(|r| c.chebyshev(agent) > r);
            let labels: Vec<String> = subgoals
                .iter()
                .map(|&(l, c)| match far(c) {
                    true => format!("level {l}: far subgoal {c}, {} cells away", agent.manhattan(c)),
                    false => format!("level {l}: {c}"),
                })
                .collect();
            let lines: Vec<Vec<[f32; 2]>> =
                subgoals.iter().filter(|&&(_, c)| far(c)).map(|&(_, c)| vec![at, self.centre(c)]).collect();
            self.log("subgoals", &Points2D::new(points).with_colors(colors).with_radii([0.7]).with_labels(labels), 24);
            if lines.is_empty() {
                if std::mem::take(&mut self.far_shown) {
                    self.log("far_subgoal", &LineStrips2D::clear_fields(), 0);
                }
            } else {
                self.far_shown = true;
                let n = lines.len() as u64;
                let (r, g, b) = LEVEL_COLORS[0];
                let strips = LineStrips2D::new(lines).with_colors([Color::from_rgb(r, g, b)]).with_radii([0.2]);
                self.log("far_subgoal", &strips, 16 * n);
            }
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

    fn sensed(&mut self, s: &Sensed) {
        let b = s.belief;
        if b.known() != self.known {
            self.known = b.known();
            // Known cells only, free pale and blocked dark red: the unknown ones leave the truth beneath
            // in view.
            let (mut free, mut blocked) = (Vec::new(), Vec::new());
            for (i, &k) in b.cells().iter().enumerate() {
                let c = Cell::new((i % b.width() as usize) as u16, (i / b.width() as usize) as u16);
                match k {
                    Knowledge::Free => free.push(self.centre(c)),
                    Knowledge::Blocked => blocked.push(self.centre(c)),
                    Knowledge::Unknown => {}
                }
            }
            let n = (free.len() + blocked.len()) as u64;
            let r = [0.3 * self.cell_size];
            self.log(
                "belief/free",
                &Points2D::new(free).with_colors([Color::from_rgb(150, 200, 240)]).with_radii(r),
                0,
            );
            self.log(
                "belief/blocked",
                &Points2D::new(blocked).with_colors([Color::from_rgb(120, 20, 20)]).with_radii(r),
                0,
            );
            self.bytes += 8 * n;
        }
        let at = self.centre(s.agent);
        self.window = Some(s.sensing.window);
        self.rings_and_trace(s);
        let w = (2 * s.sensing.window as usize + 1) as f32 * self.cell_size;
        self.log(
            "window",
            &Boxes2D::from_centers_and_sizes([at], [[w, w]])
                .with_colors([Color::from_rgb(240, 170, 30)])
                .with_labels([format!("local window r = {}", s.sensing.window)]),
            32,
        );
        let range = s.sensing.range * self.cell_size;
        let circle: Vec<[f32; 2]> = (0..=48)
            .map(|i| {
                let a = i as f32 / 48.0 * std::f32::consts::TAU;
                [at[0] + range * a.cos(), at[1] + range * a.sin()]
            })
            .collect();
        self.log(
            "sensor",
            &LineStrips2D::new([circle]).with_colors([Color::from_rgb(240, 170, 30)]).with_radii([0.05]),
            400,
        );
        if !s.plan.is_empty() {
            let plan: Vec<[f32; 2]> = s.plan.iter().map(|&c| self.centre(c)).collect();
            let n = plan.len() as u64;
            self.log(
                "plan",
                &LineStrips2D::new([plan]).with_colors([Color::from_rgb(20, 170, 60)]).with_radii([0.12]),
                8 * n,
            );
        }
    }

    fn end(&mut self, outcome: Outcome) {
        self.window = None;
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
