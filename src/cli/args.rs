//! The command line's arguments, as clap parses them.

use std::path::PathBuf;

use anyhow::Result;
use clap::{Parser, Subcommand};
use marsnav::agent::hierarchy::Levels;
use marsnav::agent::planner::Planner;
use marsnav::train::Algo;
#[cfg(feature = "rerun")]
use marsnav::usecase;
use marsnav::usecase::PaperTable;
use marsnav::world::WorldSettings;
use marsnav::world::env::{EnvKind, ObsEncoding};
use marsnav::world::terrain::RasterConfig;

#[cfg(feature = "rerun")]
use super::settings::load_terrain;

/// Train and check map-less navigation policies for a Mars rover.
#[derive(Parser)]
#[command(name = "marsnav", version, about)]
pub(super) struct Cli {
    #[command(subcommand)]
    pub(super) command: Command,
}

#[derive(Subcommand)]
pub(super) enum Command {
    /// Train a policy and evaluate it greedily on every reachable goal; writes a run folder.
    Train(TrainArgs),
    /// Evaluate a saved policy greedily on every reachable goal.
    Eval(EvalArgs),
    /// Evaluate a policy greedily in the grid world and the physics world on the same goals, side by side.
    Transfer(TransferArgs),
    /// Record greedy episodes of a saved policy for the Rerun viewer.
    Record(RecordArgs),
    /// Generate Mars-like fields and look at terrains.
    #[command(subcommand)]
    Terrain(TerrainCommand),
    /// Run the paper's Table 2 or Table 3 experiments on the reference maps and print our table beside
    /// the paper's.
    Reproduce(ReproduceArgs),
    /// Tabulate run folders from their summaries: one row per run (a single seed or the mean over seeds).
    Report(ReportArgs),
    /// Run a benchmark suite: fixed, versioned sets of fields (held out, or the validation fields
    /// choices are made on), every policy and planner named on the same goals, one table per set and
    /// pooled.
    Suite(SuiteArgs),
}

#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
pub(super) struct SuiteArgs {
    /// The suite: standard-v1 (held out: every preset, 30×30 to 300×300, the paper's maps), standard-v2
    /// (the same on four to eight times the fields), validation-v1 and validation-v2 (the fields to
    /// choose on: not held out; v2 adds dense ground from 50 starts) or smoke-v1 (two small sets)
    pub(super) name: String,
    /// Policy folder, or a run folder holding policy/ (repeatable)
    #[arg(long)]
    pub(super) policy: Vec<PathBuf>,
    /// A classical planner beside them, with the sensor's settings: astar or dstar-lite (repeatable)
    #[arg(long)]
    pub(super) planner: Vec<Planner>,
    /// The world: grid or physics
    #[arg(long, value_enum, default_value_t = EnvKind::Grid)]
    pub(super) env: EnvKind,
    /// Write the table as STEM.md and the report as STEM.json (files that exist are replaced only with
    /// --force)
    #[arg(long, value_name = "STEM")]
    pub(super) out: Option<PathBuf>,
    /// Replace the files --out names if they exist
    #[arg(long, requires = "out")]
    pub(super) force: bool,
    #[command(flatten)]
    pub(super) settings: SettingsArgs,
    /// Print the report as JSON on stdout instead of the table
    #[arg(long)]
    pub(super) json: bool,
    /// Run the policies with each move that leaves the belief's shortest way to its goal replaced by
    /// the belief planner's (the planners run as always): what their far levels are worth. A
    /// diagnostic that searches at act time: the table says its figures are not the policies'
    #[arg(long)]
    pub(super) teacher_moves: bool,
}

#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
pub(super) struct TrainArgs {
    /// Learner [default: gdh-dqn, or the config file's]
    #[arg(long)]
    pub(super) algo: Option<Algo>,
    /// Levels of the hierarchy (gdh-dqn, h-dqn): a number from 1 (the low level alone) or "auto"
    /// (adaptive) [default: auto, or the config file's]
    #[arg(long, value_parser = parse_levels)]
    pub(super) levels: Option<Levels>,
    /// Terrain file (ASCII grid, or a continuous field as .json), generator spec gen:PRESET[:WxH][:SEED]
    /// (SEED may be a range A-B: a pool of fields, a new one every pool.episodes_per_field episodes),
    /// bundled terrain name (paper-10x10, paper-20x20, paper-20x30) or pool file (.toml of [[fields]]);
    /// repeat it to train on a pool of every field named
    #[arg(long)]
    pub(super) terrain: Vec<String>,
    /// World to train in [default: grid, or the config file's]
    #[arg(long)]
    pub(super) env: Option<EnvKind>,
    /// Observation: the cells as coordinates or one-hot, or local (the sensed window around the rover,
    /// for any map size; it brings its own defaults, docs/perception.md) [default: one-hot, or the config
    /// file's]
    #[arg(long)]
    pub(super) obs: Option<ObsEncoding>,
    /// Training episodes [default: 10000 (4000 with --obs local), or the config file's]
    #[arg(long)]
    pub(super) episodes: Option<u64>,
    /// Seed of every random stream [default: 0, or the config file's]
    #[arg(long)]
    pub(super) seed: Option<u64>,
    /// Train this many seeds (SEED, SEED+1, …), each into OUT/seed-S/, and aggregate them in OUT
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..))]
    pub(super) seeds: u64,
    /// Seeds trained at once [default: the number of cores]
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub(super) jobs: Option<u64>,
    /// Output folder [default: runs/ALGO-TERRAIN-sSEED]
    #[arg(long)]
    pub(super) out: Option<PathBuf>,
    /// TOML file of settings (see `config.toml` in any run folder for every key)
    #[arg(long)]
    pub(super) config: Option<PathBuf>,
    /// Override one setting, e.g. --set dqn.gamma=0.9 (repeatable; applied after --config)
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub(super) set: Vec<String>,
    /// Continue the run in this folder from its last saved state (up to --episodes, by default the
    /// number it was started with)
    #[arg(long, value_name = "DIR", conflicts_with_all = ["algo", "levels", "terrain", "env", "obs", "seed", "seeds", "out", "config", "set"])]
    pub(super) resume: Option<PathBuf>,
    /// Print the summary as JSON on stdout
    #[arg(long)]
    pub(super) json: bool,
    /// Replace the run already in --out (by default such a folder is refused)
    #[arg(long)]
    pub(super) overwrite: bool,
    #[command(flatten)]
    pub(super) viewer: ViewerArgs,
    /// Record every N-th training episode in recording.rrd [default: 100, or the config file's]
    #[arg(long, value_name = "N")]
    pub(super) record_every: Option<u64>,
    /// Write no recording
    #[arg(long, conflicts_with_all = ["spawn", "connect", "record_every"])]
    pub(super) no_record: bool,
}

/// The settings of the worlds (the `[physics]` section with the rasterisation, and `[sensing]`) for the
/// commands that run a saved policy or a planner, or look at a terrain.
#[derive(clap::Args, Clone, Default)]
pub(super) struct SettingsArgs {
    /// TOML file of settings (a run's config.toml will do); its [physics] and [sensing] sections are read
    #[arg(long)]
    pub(super) config: Option<PathBuf>,
    /// Override one setting, e.g. --set physics.raster.margin=0 (repeatable)
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub(super) set: Vec<String>,
}

impl SettingsArgs {
    /// The settings `command` runs with: a file's (whole, as any run folder's `config.toml`), with
    /// `--set` assignments of the sections it reads: `physics` always, `sensing` for a planner (a policy
    /// senses as it was trained to). Any other `--set` is refused rather than ignored.
    pub(super) fn config_for(&self, command: &str, planner: bool) -> Result<WorldSettings> {
        let reads: &[&str] = if planner { &["physics", "sensing"] } else { &["physics"] };
        for s in &self.set {
            let key = s.split_once('=').map_or(s.as_str(), |(k, _)| k).trim();
            let section = key.split('.').next().unwrap_or_default();
            if !reads.contains(&section) {
                let why = if section == "sensing" {
                    "a policy senses as it was trained to (its policy.json)".to_string()
                } else {
                    format!("it reads only the {} settings", reads.join(" and "))
                };
                anyhow::bail!("--set {key}: {command} does not use this setting ({why})");
            }
        }
        let base = match &self.config {
            Some(path) => WorldSettings::from_file(path)?,
            None => WorldSettings::default(),
        };
        Ok(base.with_sets(&self.set)?)
    }
}

/// Where a recording streams besides its file.
#[derive(clap::Args, Clone, Default)]
pub(super) struct ViewerArgs {
    /// Also stream the recording to a Rerun viewer started from PATH (the file is written anyway)
    #[arg(long, conflicts_with = "connect")]
    pub(super) spawn: bool,
    /// Also stream the recording to a running viewer, e.g. rerun+http://127.0.0.1:9876/proxy (if none
    /// answers, the file is written alone)
    #[arg(long, value_name = "URL")]
    pub(super) connect: Option<String>,
}

impl ViewerArgs {
    /// The viewer these arguments ask for; an address that is not a viewer's is refused.
    #[cfg(feature = "rerun")]
    pub(super) fn viewer(&self) -> Result<marsnav::output::recording::Viewer> {
        use marsnav::output::recording::{Viewer, check_viewer_url};
        Ok(match (&self.connect, self.spawn) {
            (Some(url), _) => {
                check_viewer_url(url)?;
                Viewer::Connect(url.clone())
            }
            (None, true) => Viewer::Spawn,
            (None, false) => Viewer::None,
        })
    }
}

/// The saved policy a command runs, and where: shared by `eval` and `record`.
#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
pub(super) struct PolicyArgs {
    /// Policy folder, or a run folder holding policy/ (or --planner)
    #[arg(long, conflicts_with = "planner")]
    pub(super) policy: Option<PathBuf>,
    /// Run a classical planner instead (needs --terrain)
    #[arg(long)]
    pub(super) planner: Option<Planner>,
    /// Terrain file or bundled name [default: the terrain the policy was trained on]
    #[arg(long)]
    pub(super) terrain: Option<String>,
    /// World to run the policy in
    #[arg(long, value_enum, default_value_t = EnvKind::Grid)]
    pub(super) env: EnvKind,
}

impl PolicyArgs {
    #[cfg(feature = "rerun")]
    /// The evaluation these arguments and `cfg`'s physics describe.
    pub(super) fn eval_spec(&self, cfg: &WorldSettings) -> Result<usecase::EvalSpec> {
        let terrain = self.terrain.as_deref().map(|t| load_terrain(t, &cfg.physics.raster)).transpose()?;
        Ok(usecase::EvalSpec { terrain, env: self.env, physics: cfg.physics })
    }
}

#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
pub(super) struct RecordArgs {
    #[command(flatten)]
    pub(super) target: PolicyArgs,
    /// Episodes: goals drawn from the goal set [default: every reachable goal once]
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub(super) episodes: Option<u64>,
    /// Seed of the goal draw of --episodes
    #[arg(long, default_value_t = 0)]
    pub(super) seed: u64,
    /// Record the episode to this goal, X,Y (column, row from the south-west corner; repeatable, run in
    /// order) instead of a draw: a goal an evaluation's --per-episode report names
    #[arg(long = "goal", value_name = "X,Y", conflicts_with = "episodes")]
    pub(super) goals: Vec<marsnav::world::Cell>,
    /// The recording to write, FILE.rrd [default: record-ENV.rrd in the run folder, record-ENV-TERRAIN.rrd
    /// for another terrain]
    #[arg(long)]
    pub(super) out: Option<PathBuf>,
    /// Replace the recording named by --out if it exists
    #[arg(long)]
    pub(super) force: bool,
    #[command(flatten)]
    pub(super) settings: SettingsArgs,
    #[command(flatten)]
    pub(super) viewer: ViewerArgs,
}

#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
pub(super) struct EvalArgs {
    /// Policy folder, or a run folder holding policy/ (or --planner)
    #[arg(long, conflicts_with = "planner")]
    pub(super) policy: Option<PathBuf>,
    /// Evaluate a classical planner instead: astar (the true map) or dstar-lite (the belief map, the
    /// [sensing] settings' sensor)
    #[arg(long)]
    pub(super) planner: Option<Planner>,
    /// Terrain file, bundled name or generator spec; a seed range gen:PRESET:WxH:A-B is one field per
    /// seed (repeatable) [default: the terrain the policy was trained on]
    #[arg(long)]
    pub(super) terrain: Vec<String>,
    /// World to run in
    #[arg(long, value_enum, default_value_t = EnvKind::Grid)]
    pub(super) env: EnvKind,
    /// Goals per field, drawn by --seed without repeats [default: every reachable goal once]
    #[arg(long)]
    pub(super) goals: Option<usize>,
    /// Evaluate the episode to this goal, X,Y (column, row from the south-west corner; repeatable, run
    /// in order) on a single field, instead of a draw
    #[arg(long = "goal", value_name = "X,Y", conflicts_with = "goals")]
    pub(super) named: Vec<marsnav::world::Cell>,
    /// Seed of the goal draws of --goals (field i draws with SEED + i)
    #[arg(long, default_value_t = 0)]
    pub(super) seed: u64,
    #[command(flatten)]
    pub(super) settings: SettingsArgs,
    /// Print the results as JSON on stdout: {policy, algo, env, pooled, fields}
    #[arg(long)]
    pub(super) json: bool,
    /// With --json, list each field's episodes: goal, outcome, moves, shortest path and straight way
    #[arg(long, requires = "json")]
    pub(super) per_episode: bool,
    /// Also count how often the moves start a shortest way over the rover's belief to their goal (the
    /// low level's subgoal, or the goal): agreement with the belief planner, in all, in lost episodes,
    /// beyond the window and where the way bends. A diagnostic: the agent acts as always
    #[arg(long)]
    pub(super) agreement: bool,
    /// With --agreement, judge which moves the window settles by a window of R cells round the rover
    /// instead of the policy's own: how far out the cells that decide the moves lie
    #[arg(long, value_name = "R", requires = "agreement")]
    pub(super) settled_within: Option<u16>,
    /// Replace each move of the policy that leaves the belief's shortest way to its goal by the belief
    /// planner's move: what the levels above the moves are worth with moves that drive as D* Lite
    /// would. A diagnostic that searches at act time: its figures are not the policy's
    #[arg(long, conflicts_with = "planner")]
    pub(super) teacher_moves: bool,
}

#[derive(Subcommand)]
pub(super) enum TerrainCommand {
    /// Generate a field from a site preset and write it as a field file (JSON).
    Generate(GenerateArgs),
    /// Summarise a terrain (obstacles, reachable cells, measured rock abundance) and draw it.
    Show(ShowArgs),
}

#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
pub(super) struct GenerateArgs {
    /// Site preset: phoenix, insight, gusev, jezero or pathfinder
    #[arg(long)]
    pub(super) preset: String,
    /// Size in cells, WIDTHxHEIGHT [default: 30x30]
    #[arg(long)]
    pub(super) cells: Option<String>,
    /// Rock abundance k, in (0, 1) [default: the preset's]
    #[arg(long)]
    pub(super) rock_abundance: Option<f64>,
    /// Seed of the generator
    #[arg(long, default_value_t = 0)]
    pub(super) seed: u64,
    /// The field file to write, FILE.json (a file that exists is replaced only with --force)
    #[arg(long)]
    pub(super) out: PathBuf,
    /// Replace the file named by --out if it exists
    #[arg(long)]
    pub(super) force: bool,
    /// TOML file of generator settings, over the preset's (docs/generated-fields.md lists every key)
    #[arg(long)]
    pub(super) config: Option<PathBuf>,
    /// Override one generator setting, e.g. --set rocks.placement=clustered (repeatable)
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub(super) set: Vec<String>,
    /// Rasterisation margin the start cell is kept free under, m, in [0, 3) as physics.raster.margin
    #[arg(long, default_value_t = RasterConfig::default().margin)]
    pub(super) margin: f32,
}

#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
pub(super) struct ShowArgs {
    /// Terrain file, gen:PRESET[:WxH][:SEED] or bundled name
    pub(super) terrain: String,
    /// Draw it into this PNG (a file that exists is replaced only with --force)
    #[arg(long)]
    pub(super) png: Option<PathBuf>,
    /// Replace the picture named by --png if it exists
    #[arg(long, requires = "png")]
    pub(super) force: bool,
    #[command(flatten)]
    pub(super) settings: SettingsArgs,
    /// Print the summary as JSON on stdout
    #[arg(long)]
    pub(super) json: bool,
}

#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
pub(super) struct TransferArgs {
    /// Policy folder, or a run folder holding policy/
    #[arg(long)]
    pub(super) policy: PathBuf,
    /// Terrain file, bundled name or generator spec; a seed range is one field per seed, and several
    /// fields give one report each plus the pooled figures (repeatable) [default: the policy's terrain]
    #[arg(long)]
    pub(super) terrain: Vec<String>,
    /// Episodes per field: goals drawn from the goal set (shuffled, repeated when needed) [default: every goal once]
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..), conflicts_with = "all_goals")]
    pub(super) episodes: Option<u64>,
    /// One episode per reachable goal (the default)
    #[arg(long)]
    pub(super) all_goals: bool,
    /// Seed of the goal draw of --episodes
    #[arg(long, default_value_t = 0)]
    pub(super) seed: u64,
    /// Output folder for transfer.json, transfer.png and transfer.rrd [default: transfer/ in the run
    /// folder, transfer-TERRAIN/ for another terrain]
    #[arg(long)]
    pub(super) out: Option<PathBuf>,
    /// Replace the transfer report already in --out
    #[arg(long)]
    pub(super) force: bool,
    #[command(flatten)]
    pub(super) settings: SettingsArgs,
    /// Print the report as JSON on stdout
    #[arg(long)]
    pub(super) json: bool,
    /// Write no recording of the episodes where the worlds disagree (transfer.rrd)
    #[arg(long)]
    pub(super) no_record: bool,
}

#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
pub(super) struct ReproduceArgs {
    /// The paper's table: 2 (DQN-HER, DQN, DQN-SHAPE on 10x10 and 20x20) or 3 (GDH-DQN, H-DQN, DQN-HER
    /// on 10x10, 20x20 and 20x30)
    #[arg(long)]
    pub(super) table: PaperTable,
    /// Seeds per algorithm and map (0, 1, …)
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u64).range(1..))]
    pub(super) seeds: u64,
    /// Episodes per seed on every map [default: per map, see docs/results.md]
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub(super) episodes: Option<u64>,
    /// Training runs at once [default: the number of cores]
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub(super) jobs: Option<u64>,
    /// Only these of the table's maps, comma-separated (e.g. paper-10x10) [default: all]
    #[arg(long, value_delimiter = ',')]
    pub(super) maps: Vec<String>,
    /// Only these of the table's algorithms, comma-separated (e.g. dqn-her,gdh-dqn) [default: all]
    #[arg(long, value_delimiter = ',')]
    pub(super) algos: Vec<Algo>,
    /// Output folder
    #[arg(long, default_value = "runs/reproduce")]
    pub(super) out: PathBuf,
    /// TOML file of settings every run starts from
    #[arg(long)]
    pub(super) config: Option<PathBuf>,
    /// Override one setting of every run (repeatable; applied after --config)
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub(super) set: Vec<String>,
    /// Print the table as JSON on stdout
    #[arg(long)]
    pub(super) json: bool,
}

#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
pub(super) struct ReportArgs {
    /// Run folders (each with its `summary.json`)
    #[arg(required = true, value_name = "DIR")]
    pub(super) dirs: Vec<PathBuf>,
    /// Print a Markdown table, with the releases and machines of the runs and this command under it
    #[arg(long, conflicts_with = "json")]
    pub(super) markdown: bool,
    /// Print the rows as JSON
    #[arg(long)]
    pub(super) json: bool,
}

/// `--levels`: a number of levels or `auto`.
fn parse_levels(text: &str) -> Result<Levels, String> {
    text.parse().map_err(|e: marsnav::Error| e.to_string().trim_start_matches("configuration: ").to_string())
}
