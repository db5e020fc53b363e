//! The `marsnav` command line: argument parsing, progress display and printing over the library calls
//! of [`marsnav::run`]. Nothing here decides anything the library could.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};

use marsnav::config::{Algo, TrainConfig, merge_toml, set_key};
use marsnav::env::Task;
use marsnav::report::plot_field;
use marsnav::report::{eval_figures, eval_table, seeds_table, summary_table, transfer_table};
use marsnav::reproduce::{self, ReproduceSpec};
use marsnav::run::{self, RunSpec};
use marsnav::terrain::generate::{GeneratorConfig, generate};
use marsnav::terrain::survey::survey;
use marsnav::terrain::{DEFAULT_TERRAIN, GenSpec, RasterConfig, Terrain, parse_cells};
use marsnav::train::{Progress, TrainObserver};
use marsnav::transfer::{self, Goals, TransferSpec};

/// `print!` to stdout, except that a closed pipe (`marsnav … | head`) ends the program quietly instead of
/// panicking.
macro_rules! out {
    ($($arg:tt)*) => { emit(&format!($($arg)*)) };
}

/// `println!` as [`out!`] does it.
macro_rules! outln {
    ($($arg:tt)*) => { emit(&format!("{}\n", format!($($arg)*))) };
}

fn emit(text: &str) {
    use std::io::Write;
    let mut stdout = std::io::stdout().lock();
    if let Err(e) = stdout.write_all(text.as_bytes()).and_then(|()| stdout.flush()) {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            std::process::exit(0);
        }
        eprintln!("error: writing to stdout: {e}");
        std::process::exit(1);
    }
}

/// Train and check map-less navigation policies for a Mars rover.
#[derive(Parser)]
#[command(name = "marsnav", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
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
}

#[derive(clap::Args)]
struct TrainArgs {
    /// Learner: gdh-dqn, h-dqn, dqn-her, dqn or dqn-shape [default: gdh-dqn, or the config file's]
    #[arg(long)]
    algo: Option<String>,
    /// Levels of the hierarchy (gdh-dqn, h-dqn): a number from 1 (the low level alone) or "auto"
    /// (adaptive) [default: auto, or the config file's]
    #[arg(long)]
    levels: Option<String>,
    /// Terrain file (ASCII grid, or a continuous field as .json), generator spec gen:PRESET[:WxH][:SEED]
    /// (SEED may be a range A-B: a pool of fields, a new one every pool.episodes_per_field episodes), or
    /// bundled terrain name (paper-10x10, paper-20x20, paper-20x30)
    #[arg(long)]
    terrain: Option<String>,
    /// World to train in: grid or physics [default: grid, or the config file's]
    #[arg(long)]
    env: Option<String>,
    /// Training episodes [default: 10000, or the config file's]
    #[arg(long)]
    episodes: Option<u64>,
    /// Seed of every random stream [default: 0, or the config file's]
    #[arg(long)]
    seed: Option<u64>,
    /// Train this many seeds (SEED, SEED+1, …), each into OUT/seed-S/, and aggregate them in OUT
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..))]
    seeds: u64,
    /// Seeds trained at once [default: the number of cores]
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    jobs: Option<u64>,
    /// Output folder [default: runs/ALGO-TERRAIN-sSEED]
    #[arg(long)]
    out: Option<PathBuf>,
    /// TOML file of settings (see `config.toml` in any run folder for every key)
    #[arg(long)]
    config: Option<PathBuf>,
    /// Override one setting, e.g. --set dqn.gamma=0.9 (repeatable; applied after --config)
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Continue the run in this folder from its last saved state (up to --episodes, by default the
    /// number it was started with)
    #[arg(long, value_name = "DIR", conflicts_with_all = ["algo", "levels", "terrain", "env", "seed", "seeds", "out", "config", "set"])]
    resume: Option<PathBuf>,
    /// Print the summary as JSON on stdout
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    viewer: ViewerArgs,
    /// Record every N-th training episode in recording.rrd [default: 100, or the config file's]
    #[arg(long, value_name = "N")]
    record_every: Option<u64>,
    /// Write no recording
    #[arg(long, conflicts_with_all = ["spawn", "connect", "record_every"])]
    no_record: bool,
}

/// The settings of the worlds (the `[physics]` section, rasterisation included) for the commands that
/// run a saved policy or look at a terrain.
#[derive(clap::Args, Clone, Default)]
struct SettingsArgs {
    /// TOML file of settings; its [physics] section configures the physics world and the rasterisation
    #[arg(long)]
    config: Option<PathBuf>,
    /// Override one setting, e.g. --set physics.raster.margin=0 (repeatable)
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
}

impl SettingsArgs {
    fn config(&self) -> Result<TrainConfig> {
        base_config(self.config.as_deref(), &self.set)
    }
}

/// Where a recording streams besides its file.
#[derive(clap::Args, Clone, Default)]
struct ViewerArgs {
    /// Also stream the recording to a Rerun viewer started from PATH (the file is written anyway)
    #[arg(long, conflicts_with = "connect")]
    spawn: bool,
    /// Also stream the recording to a running viewer, e.g. rerun+http://127.0.0.1:9876/proxy (if none
    /// answers, the file is written alone)
    #[arg(long, value_name = "URL")]
    connect: Option<String>,
}

/// The saved policy a command runs, and where: shared by `eval` and `record`.
#[derive(clap::Args)]
struct PolicyArgs {
    /// Policy folder, or a run folder holding policy/
    #[arg(long)]
    policy: PathBuf,
    /// Terrain file or bundled name [default: the terrain the policy was trained on]
    #[arg(long)]
    terrain: Option<String>,
    /// World to run the policy in: grid or physics
    #[arg(long, default_value = "grid")]
    env: String,
}

impl PolicyArgs {
    /// The evaluation these arguments and `cfg`'s physics describe.
    fn eval_spec(&self, cfg: &marsnav::config::TrainConfig) -> Result<run::EvalSpec> {
        let terrain = self.terrain.as_deref().map(|t| load_terrain(t, &cfg.physics.raster)).transpose()?;
        Ok(run::EvalSpec { terrain, env: self.env.parse()?, physics: cfg.physics })
    }
}

#[derive(clap::Args)]
struct RecordArgs {
    #[command(flatten)]
    target: PolicyArgs,
    /// Episodes: goals drawn from the goal set [default: every reachable goal once]
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    episodes: Option<u64>,
    /// Seed of the goal draw of --episodes
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// The recording to write [default: record-ENV.rrd in the run folder]
    #[arg(long)]
    out: Option<PathBuf>,
    #[command(flatten)]
    settings: SettingsArgs,
    #[command(flatten)]
    viewer: ViewerArgs,
}

#[derive(clap::Args)]
struct EvalArgs {
    #[command(flatten)]
    target: PolicyArgs,
    #[command(flatten)]
    settings: SettingsArgs,
    /// Print the results as JSON on stdout
    #[arg(long)]
    json: bool,
}

#[derive(Subcommand)]
enum TerrainCommand {
    /// Generate a field from a site preset and write it as a field file (JSON).
    Generate(GenerateArgs),
    /// Summarise a terrain (obstacles, reachable cells, measured rock abundance) and draw it.
    Show(ShowArgs),
}

#[derive(clap::Args)]
struct GenerateArgs {
    /// Site preset: phoenix, insight, gusev, jezero or pathfinder
    #[arg(long)]
    preset: String,
    /// Size in cells, WIDTHxHEIGHT [default: 30x30]
    #[arg(long)]
    cells: Option<String>,
    /// Rock abundance k, in (0, 1) [default: the preset's]
    #[arg(long)]
    rock_abundance: Option<f64>,
    /// Seed of the generator
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// The field file to write
    #[arg(long)]
    out: PathBuf,
    /// TOML file of generator settings, over the preset's (see the README for every key)
    #[arg(long)]
    config: Option<PathBuf>,
    /// Override one generator setting, e.g. --set rocks.placement=clustered (repeatable)
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Rasterisation margin the start cell is kept free under, m
    #[arg(long, default_value_t = RasterConfig::default().margin)]
    margin: f32,
}

#[derive(clap::Args)]
struct ShowArgs {
    /// Terrain file, gen:PRESET[:WxH][:SEED] or bundled name
    terrain: String,
    /// Draw it into this PNG
    #[arg(long)]
    png: Option<PathBuf>,
    #[command(flatten)]
    settings: SettingsArgs,
    /// Print the summary as JSON on stdout
    #[arg(long)]
    json: bool,
}

#[derive(clap::Args)]
struct TransferArgs {
    /// Policy folder, or a run folder holding policy/
    #[arg(long)]
    policy: PathBuf,
    /// Terrain file or bundled name [default: the terrain the policy was trained on]
    #[arg(long)]
    terrain: Option<String>,
    /// Episodes: goals drawn from the goal set (shuffled, repeated when needed) [default: every goal once]
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..), conflicts_with = "all_goals")]
    episodes: Option<u64>,
    /// One episode per reachable goal (the default)
    #[arg(long)]
    all_goals: bool,
    /// Seed of the goal draw of --episodes
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Output folder for transfer.json and transfer.png [default: TRANSFER next to the policy folder]
    #[arg(long)]
    out: Option<PathBuf>,
    #[command(flatten)]
    settings: SettingsArgs,
    /// Print the report as JSON on stdout
    #[arg(long)]
    json: bool,
    /// Write no recording of the episodes where the worlds disagree (transfer.rrd)
    #[arg(long)]
    no_record: bool,
}

#[derive(clap::Args)]
struct ReproduceArgs {
    /// The paper's table: 2 (DQN-HER, DQN, DQN-SHAPE on 10x10 and 20x20) or 3 (GDH-DQN, H-DQN, DQN-HER
    /// on 10x10, 20x20 and 20x30)
    #[arg(long)]
    table: String,
    /// Seeds per algorithm and map (0, 1, …)
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u64).range(1..))]
    seeds: u64,
    /// Episodes per seed on every map [default: per map, see the README]
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    episodes: Option<u64>,
    /// Training runs at once [default: the number of cores]
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    jobs: Option<u64>,
    /// Output folder
    #[arg(long, default_value = "runs/reproduce")]
    out: PathBuf,
    /// TOML file of settings every run starts from
    #[arg(long)]
    config: Option<PathBuf>,
    /// Override one setting of every run (repeatable; applied after --config)
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Print the table as JSON on stdout
    #[arg(long)]
    json: bool,
}

/// Runs the command line; errors are printed on one line.
pub fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if !e.use_stderr() => {
            // --help and --version.
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            let text = e.render().to_string();
            eprintln!("{}", text.lines().next().unwrap_or("error: bad arguments"));
            return ExitCode::from(2);
        }
    };
    let result = match cli.command {
        Command::Train(a) => train(a),
        Command::Eval(a) => eval(a),
        Command::Transfer(a) => transfer(a),
        Command::Record(a) => record(a),
        Command::Terrain(TerrainCommand::Generate(a)) => terrain_generate(a),
        Command::Terrain(TerrainCommand::Show(a)) => terrain_show(a),
        Command::Reproduce(a) => reproduce(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

/// The configuration of `--config` (or the defaults) with the `--set` overrides applied.
fn base_config(file: Option<&Path>, set: &[String]) -> Result<TrainConfig> {
    let mut cfg = match file {
        Some(path) => TrainConfig::from_file(path)?,
        None => TrainConfig::default(),
    };
    for s in set {
        cfg.set(s)?;
    }
    Ok(cfg)
}

fn default_jobs(jobs: Option<u64>) -> usize {
    jobs.map_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()), |j| j as usize)
}

fn load_terrain(spec: &str, raster: &RasterConfig) -> Result<Terrain> {
    let terrain = Terrain::resolve(spec, raster)?;
    let task = Task::new(terrain.clone())?;
    if !task.unreachable.is_empty() {
        let shown: Vec<String> = task.unreachable.iter().take(8).map(ToString::to_string).collect();
        eprintln!(
            "note: terrain {}: {} free cell(s) cannot be reached from the start and are not goals: {}{}",
            terrain.name,
            task.unreachable.len(),
            shown.join(" "),
            if task.unreachable.len() > 8 { " …" } else { "" }
        );
    }
    Ok(terrain)
}

fn train(a: TrainArgs) -> Result<()> {
    if let Some(dir) = &a.resume {
        return resume(dir, a.episodes, a.json);
    }
    let mut cfg = base_config(a.config.as_deref(), &[])?;
    if let Some(algo) = &a.algo {
        cfg.algo = algo.parse::<Algo>()?;
    }
    if let Some(levels) = &a.levels {
        cfg.hier.levels = levels.parse()?;
    }
    if let Some(env) = &a.env {
        cfg.env = env.parse()?;
    }
    if let Some(n) = a.episodes {
        cfg.episodes = n;
    }
    if let Some(s) = a.seed {
        cfg.seed = s;
    }
    for s in &a.set {
        cfg.set(s)?;
    }
    if a.no_record {
        cfg.record.enabled = false;
    }
    if let Some(n) = a.record_every {
        cfg.record.every = n;
    }
    cfg.validate()?;
    let spec = a.terrain.as_deref().unwrap_or(DEFAULT_TERRAIN);
    // A generator spec with a seed range is a pool: train on its fields, starting with the first.
    let terrain = match GenSpec::parse(spec)? {
        Some(g) if g.last_seed.is_some() => {
            cfg.pool.fields = spec.to_string();
            g.terrain(&cfg.physics.raster)?
        }
        _ => load_terrain(spec, &cfg.physics.raster)?,
    };
    let out = a.out.clone().unwrap_or_else(|| run::default_out_dir(Path::new("runs"), &cfg, &terrain));
    let spec = RunSpec { terrain, config: cfg, out };
    if a.seeds > 1 {
        return train_several(&spec, a.seeds, default_jobs(a.jobs), a.json, &a.viewer);
    }
    let stop = interrupt_flag();
    let progress = ProgressDisplay::new(spec.config.episodes);
    let training = || format!("training into {}", spec.out.display());
    let summary = match recorder(&spec, &a.viewer, progress)? {
        #[cfg(feature = "rerun")]
        Recorded::Yes(mut rec) => {
            let (summary, _) = run::train_to_dir(&spec, rec.as_mut(), &stop).with_context(training)?;
            rec.flush();
            rec.inner().finish();
            summary
        }
        Recorded::No(mut progress) => {
            let (summary, _) = run::train_to_dir(&spec, &mut progress, &stop).with_context(training)?;
            progress.finish();
            summary
        }
    };
    report_single(&summary, &spec.out, a.json)
}

/// A run's observer, with or without a recording.
enum Recorded<O: TrainObserver> {
    /// `recording.rrd` in the run folder.
    #[cfg(feature = "rerun")]
    Yes(Box<marsnav::record::RunRecorder<O>>),
    /// No recording.
    No(O),
}

/// The observer of `spec`'s run: `inner`, under a recorder into `OUT/recording.rrd` when recording is on.
fn recorder<O: TrainObserver>(spec: &RunSpec, viewer: &ViewerArgs, inner: O) -> Result<Recorded<O>> {
    if !spec.config.record.enabled {
        return Ok(Recorded::No(inner));
    }
    #[cfg(feature = "rerun")]
    {
        use marsnav::record::{Layout, RecordSetup, RunRecorder, Viewer, open};
        // A run that cannot start must leave nothing behind: check it before making its folder.
        run::check(spec)?;
        std::fs::create_dir_all(&spec.out).with_context(|| format!("creating {}", spec.out.display()))?;
        let viewer = match (&viewer.connect, viewer.spawn) {
            (Some(url), _) => Viewer::Connect(url.clone()),
            (None, true) => Viewer::Spawn,
            (None, false) => Viewer::None,
        };
        let rec = open(&spec.out.join("recording.rrd"), &viewer, Layout::Training)?;
        let c = &spec.config;
        let setup =
            RecordSetup { hazard_height: c.physics.raster.hazard_height, rover: c.physics.rover, encoding: c.obs };
        Ok(Recorded::Yes(Box::new(RunRecorder::new(rec, &spec.terrain, setup, c.record.clone(), inner)?)))
    }
    #[cfg(not(feature = "rerun"))]
    {
        if viewer.spawn || viewer.connect.is_some() {
            anyhow::bail!("this marsnav was built without the rerun feature: no recording, no viewer");
        }
        Ok(Recorded::No(inner))
    }
}

/// `train --resume DIR`.
fn resume(dir: &Path, episodes: Option<u64>, json: bool) -> Result<()> {
    let stop = interrupt_flag();
    let planned = match episodes {
        Some(n) => n,
        None => TrainConfig::from_file(&dir.join("config.toml"))?.episodes,
    };
    let mut progress = ProgressDisplay::new(planned);
    let (summary, _) =
        run::resume_dir(dir, episodes, &mut progress, &stop).with_context(|| format!("resuming {}", dir.display()))?;
    progress.finish();
    report_single(&summary, dir, json)
}

/// `train --seeds N`: seeds `spec.config.seed` onwards, `jobs` at a time, a progress bar each (and a
/// recording each, in its seed's folder).
fn train_several(spec: &RunSpec, n: u64, jobs: usize, json: bool, viewer: &ViewerArgs) -> Result<()> {
    let seeds: Vec<u64> = (spec.config.seed..spec.config.seed + n).collect();
    let stop = interrupt_flag();
    let bars = indicatif::MultiProgress::new();
    let episodes = spec.config.episodes;
    // One viewer for all seeds would interleave their runs: each seed records to its own file only.
    if viewer.spawn || viewer.connect.is_some() {
        eprintln!(
            "note: with --seeds no viewer is used; each seed's recording is in its folder (OUT/seed-S/recording.rrd)"
        );
    }
    let observer = |one: &RunSpec| -> Box<dyn TrainObserver + Send> {
        let progress = ProgressDisplay::labelled(episodes, &format!("seed {}", one.config.seed), &bars);
        match recorder(one, &ViewerArgs::default(), progress) {
            #[cfg(feature = "rerun")]
            Ok(Recorded::Yes(rec)) => rec,
            Ok(Recorded::No(progress)) => Box::new(progress),
            Err(e) => {
                eprintln!("note: seed {}: no recording ({e:#})", one.config.seed);
                Box::new(ProgressDisplay::labelled(episodes, &format!("seed {}", one.config.seed), &bars))
            }
        }
    };
    let summary = run::train_seeds(spec, &seeds, jobs, &observer, &stop)
        .with_context(|| format!("training into {}", spec.out.display()))?;
    let _ = bars.clear();
    if json {
        outln!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        out!("{}", seeds_table(&summary));
        outln!("  results in {}", spec.out.display());
    }
    if summary.interrupted {
        eprintln!("interrupted: the checkpoints and results of what ran are in {}", spec.out.display());
    }
    Ok(())
}

fn report_single(summary: &marsnav::report::Summary, out: &Path, json: bool) -> Result<()> {
    if summary.updates == 0 {
        eprintln!(
            "note: no gradient step was taken: the run ended before dqn.learning_starts env steps; \
             train longer or lower dqn.learning_starts"
        );
    }
    if json {
        outln!("{}", serde_json::to_string_pretty(summary)?);
    } else {
        out!("{}", summary_table(summary));
        outln!("  results in {}", out.display());
    }
    if summary.interrupted {
        eprintln!(
            "interrupted: the checkpoint and results of the {} episodes run are in {}; `marsnav train --resume {}` continues",
            summary.episodes,
            out.display(),
            out.display()
        );
    }
    Ok(())
}

fn reproduce(a: ReproduceArgs) -> Result<()> {
    let spec = ReproduceSpec {
        table: a.table.parse()?,
        seeds: (0..a.seeds).collect(),
        episodes: a.episodes,
        jobs: default_jobs(a.jobs),
        out: a.out.clone(),
        config: base_config(a.config.as_deref(), &a.set)?,
    };
    let stop = interrupt_flag();
    let bars = indicatif::MultiProgress::new();
    let observer = |one: &RunSpec| -> Box<dyn TrainObserver + Send> {
        let label = format!("{} {} seed {}", one.config.algo, one.terrain.name, one.config.seed);
        Box::new(ProgressDisplay::labelled(one.config.episodes, &label, &bars).quiet_evals())
    };
    let table = reproduce::reproduce(&spec, &observer, &stop)
        .with_context(|| format!("reproducing table {} into {}", a.table, a.out.display()))?;
    let _ = bars.clear();
    if a.json {
        outln!("{}", serde_json::to_string_pretty(&table)?);
    } else {
        out!("{}", reproduce::markdown(&table));
        outln!("\nresults in {}", a.out.display());
    }
    if table.interrupted {
        eprintln!("interrupted: the table covers the runs that ended; their folders are in {}", a.out.display());
    }
    Ok(())
}

fn eval(a: EvalArgs) -> Result<()> {
    let spec = a.target.eval_spec(&a.settings.config()?)?;
    let (summary, _) = run::eval_policy(&a.target.policy, &spec)?;
    if a.json {
        outln!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        outln!("{} policy {} on {} ({} world)", summary.algo, summary.policy.display(), summary.terrain, summary.env);
        out!("{}", eval_table(&summary.eval));
    }
    Ok(())
}

/// Where a command writes by default for `policy` (a run folder or a policy folder in one): `stem` and
/// `ext` in the run folder, with the policy folder's name after `stem` for any policy but the last (so
/// that `policy-best/` does not overwrite what `policy/` wrote).
fn beside_policy(policy: &Path, stem: &str, ext: &str) -> PathBuf {
    if policy.join(marsnav::agent::POLICY_DIR).is_dir() {
        return policy.join(format!("{stem}{ext}"));
    }
    let name = policy.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let suffix = if name.is_empty() || name == marsnav::agent::POLICY_DIR { String::new() } else { format!("-{name}") };
    policy.join("..").join(format!("{stem}{suffix}{ext}"))
}

fn transfer(a: TransferArgs) -> Result<()> {
    let cfg = a.settings.config()?;
    let terrain = a.terrain.as_deref().map(|t| load_terrain(t, &cfg.physics.raster)).transpose()?;
    let goals = match a.episodes {
        Some(n) => Goals::Sample { n: n as usize, seed: a.seed },
        None => Goals::All,
    };
    let spec = TransferSpec { policy: a.policy.clone(), terrain, goals, physics: cfg.physics };
    let report = transfer::transfer(&spec)?;
    let out = a.out.clone().unwrap_or_else(|| beside_policy(&a.policy, "transfer", ""));
    let shown = match &spec.terrain {
        Some(t) => t.clone(),
        None => run::policy_terrain(&a.policy)?,
    };
    transfer::write_transfer(&out, &report, &shown).with_context(|| format!("writing {}", out.display()))?;
    #[cfg(feature = "rerun")]
    if !a.no_record {
        let file = out.join("transfer.rrd");
        let rec = marsnav::record::open(&file, &marsnav::record::Viewer::None, marsnav::record::Layout::Episodes)?;
        let n = transfer::record_disagreements(&spec, &report, &rec)?;
        let _ = rec.flush_blocking();
        eprintln!("{n} episode(s) where the worlds disagree recorded in {}", file.display());
    }
    if a.json {
        outln!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        out!("{}", transfer_table(&report));
        outln!("  results in {}", out.display());
    }
    Ok(())
}

fn terrain_generate(a: GenerateArgs) -> Result<()> {
    let mut cfg = GeneratorConfig::preset(&a.preset)?;
    if let Some(path) = &a.config {
        let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
        cfg = merge_toml(&cfg, &text, &path.display().to_string())?;
    }
    for s in &a.set {
        cfg = set_key(&cfg, s)?;
    }
    if let Some(cells) = &a.cells {
        cfg.cells = parse_cells(cells).map_err(|e| anyhow::anyhow!("--cells {e}"))?;
    }
    if let Some(k) = a.rock_abundance {
        cfg.rocks.abundance = k;
    }
    let raster = RasterConfig { margin: a.margin, ..RasterConfig::default() };
    let name = a.out.file_stem().map_or_else(|| a.preset.clone(), |s| s.to_string_lossy().into_owned());
    let field = generate(&cfg, a.seed, &raster, &name)?;
    let rocks = field.rocks.len();
    let craters = field.craters.len();
    let json = field.to_json();
    std::fs::write(&a.out, json).with_context(|| format!("writing {}", a.out.display()))?;
    eprintln!(
        "{}: {}×{} cells ({} m × {} m), {rocks} rocks, {craters} craters, {} sand patches",
        a.out.display(),
        cfg.cells[0],
        cfg.cells[1],
        field.size[0],
        field.size[1],
        field.sand.len()
    );
    Ok(())
}

fn terrain_show(a: ShowArgs) -> Result<()> {
    let cfg = a.settings.config()?;
    let raster = cfg.physics.raster;
    let terrain = Terrain::resolve(&a.terrain, &raster)?;
    let s = survey(&terrain, raster.hazard_height);
    if let Some(png) = &a.png {
        plot_field(png, &terrain.name, &terrain, raster.hazard_height)?;
    }
    if a.json {
        outln!("{}", serde_json::to_string_pretty(&s)?);
        return Ok(());
    }
    outln!("{}: {}×{} cells, {} m × {} m", s.name, s.cells[0], s.cells[1], s.size_m[0], s.size_m[1]);
    outln!(
        "  rocks {} ({} obstacles, ≥ {} m high), rock cover {:.2} %{}",
        s.rocks,
        s.hazard_rocks,
        raster.hazard_height,
        100.0 * s.rock_area_fraction,
        s.estimated_abundance.map_or(String::new(), |k| format!(
            ", rock abundance k ≈ {k:.3} (Golombek–Rapp, from the cover of rocks ≥ {:.2} m)",
            s.smallest_rock_m
        ))
    );
    outln!("  craters {}, sand patches {}", s.craters, s.sand_patches);
    outln!(
        "  blocked cells {:.1} % (margin {} m), reachable cells {}, unreachable free cells {}",
        100.0 * s.obstacle_fraction,
        raster.margin,
        s.reachable_cells,
        s.unreachable_cells
    );
    if let Some(png) = &a.png {
        outln!("  picture in {}", png.display());
    }
    Ok(())
}

#[cfg(feature = "rerun")]
fn record(a: RecordArgs) -> Result<()> {
    use marsnav::record::{RecordSpec, Viewer, open, record_policy};
    let spec = RecordSpec {
        eval: a.target.eval_spec(&a.settings.config()?)?,
        episodes: a.episodes.map(|n| n as usize),
        seed: a.seed,
    };
    let (policy, env) = (&a.target.policy, spec.eval.env);
    let out = a.out.clone().unwrap_or_else(|| beside_policy(policy, &format!("record-{env}"), ".rrd"));
    let viewer = match (&a.viewer.connect, a.viewer.spawn) {
        (Some(url), _) => Viewer::Connect(url.clone()),
        (None, true) => Viewer::Spawn,
        (None, false) => Viewer::None,
    };
    let rec = open(&out, &viewer, marsnav::record::Layout::Episodes)?;
    let report = record_policy(policy, &spec, &rec)?;
    let _ = rec.flush_blocking();
    outln!("{} greedy episodes ({} world) recorded in {}", report.stats.goals, env, out.display());
    out!("{}", eval_table(&report.stats));
    Ok(())
}

#[cfg(not(feature = "rerun"))]
fn record(_: RecordArgs) -> Result<()> {
    anyhow::bail!("this marsnav was built without the rerun feature: `record` is not available")
}

/// Set by the first Ctrl-C (training stops after the episode, writing its checkpoint and results);
/// a second Ctrl-C exits at once.
fn interrupt_flag() -> Arc<AtomicBool> {
    let flag = Arc::new(AtomicBool::new(false));
    let f = flag.clone();
    let _ = ctrlc::set_handler(move || {
        if f.swap(true, Ordering::SeqCst) {
            std::process::exit(130);
        }
        eprintln!("\nstopping after this episode (Ctrl-C again to quit at once)…");
    });
    flag
}

/// A progress bar on a terminal, a plain line every 5 % otherwise.
struct ProgressDisplay {
    bar: Option<ProgressBar>,
    every: u64,
    /// Put before plain lines (the seed, in multi-seed runs).
    label: String,
    /// Print the periodic evaluations.
    evals: bool,
}

impl ProgressDisplay {
    fn new(episodes: u64) -> Self {
        let bar = std::io::stderr().is_terminal().then(|| Self::bar(episodes, "{elapsed_precise} "));
        Self { bar, every: (episodes / 20).max(1), label: String::new(), evals: true }
    }

    /// One job's bar among others.
    fn labelled(episodes: u64, label: &str, bars: &indicatif::MultiProgress) -> Self {
        let bar = std::io::stderr()
            .is_terminal()
            .then(|| bars.add(Self::bar(episodes, &format!("{label} {{elapsed_precise}} "))));
        Self { bar, every: (episodes / 20).max(1), label: format!("{label}: "), evals: true }
    }

    /// Without a line per periodic evaluation (many jobs at once).
    fn quiet_evals(mut self) -> Self {
        self.evals = false;
        self.every = self.every.max(self.every * 4);
        self
    }

    fn bar(episodes: u64, prefix: &str) -> ProgressBar {
        let bar = ProgressBar::new(episodes);
        bar.set_style(
            ProgressStyle::with_template(&format!("{prefix}[{{bar:30}}] {{pos}}/{{len}} episodes  {{msg}}"))
                .expect("valid template")
                .progress_chars("=> "),
        );
        bar
    }

    fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}

impl TrainObserver for ProgressDisplay {
    fn on_episode(&mut self, p: &Progress) {
        let msg = format!(
            "success {:5.1} %  ε {:.3}  {:.0} steps/s",
            100.0 * p.window_success,
            p.epsilon,
            p.env_steps as f64 / p.elapsed_s.max(1e-9)
        );
        match &self.bar {
            Some(bar) => {
                bar.set_position(p.episode);
                if p.episode.is_multiple_of(50) || p.episode == p.episodes {
                    bar.set_message(msg);
                }
            }
            None if p.episode.is_multiple_of(self.every) => {
                eprintln!("{}episode {}/{}  {msg}", self.label, p.episode, p.episodes)
            }
            None => {}
        }
    }

    fn on_eval(
        &mut self,
        episode: u64,
        r: &marsnav::eval::EvalReport,
        _nets: &[marsnav::nn::Mlp],
    ) -> marsnav::Result<()> {
        if !self.evals {
            return Ok(());
        }
        let line =
            format!("{}eval at episode {episode} ({} goals): {}", self.label, r.stats.goals, eval_figures(&r.stats));
        match &self.bar {
            Some(bar) => bar.println(line),
            None => eprintln!("{line}"),
        }
        Ok(())
    }
}
