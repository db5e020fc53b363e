//! The command line's entry: parse the arguments, run the command, report an error on one line.

use std::process::ExitCode;

use clap::Parser;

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
