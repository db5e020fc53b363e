//! The command line's entry: parse the arguments, run the command, report an error on one line; and
//! the helpers every command uses.

use std::path::Path;
use std::process::ExitCode;

use anyhow::Result;
use clap::Parser;
use marsnav::train::TrainConfig;
use marsnav::world::env::Task;
use marsnav::world::terrain::{RasterConfig, Terrain};

use super::args::{Cli, Command, TerrainCommand};
use super::commands::{eval, record, report, reproduce, terrain_generate, terrain_show, transfer};
use super::train::train;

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
        Command::Report(a) => report(a),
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
pub(super) fn base_config(file: Option<&Path>, set: &[String]) -> Result<TrainConfig> {
    let mut cfg = match file {
        Some(path) => TrainConfig::from_file(path)?,
        None => TrainConfig::default(),
    };
    for s in set {
        cfg.set(s)?;
    }
    Ok(cfg)
}

pub(super) fn default_jobs(jobs: Option<u64>) -> usize {
    jobs.map_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()), |j| j as usize)
}

pub(super) fn load_terrain(spec: &str, raster: &RasterConfig) -> Result<Terrain> {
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
