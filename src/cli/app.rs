//! The command line's entry: parse the arguments, run the command, report an error on one line.

use std::process::ExitCode;

use clap::Parser;

use super::args::{Cli, Command, TerrainCommand};
use super::commands::{eval, record, report, reproduce, suite, terrain_generate, terrain_show, transfer};
use super::train::train;

/// Runs the command line; errors are printed on one line.
pub fn main() -> ExitCode {
    // A closed pipe (`marsnav … | head`) ends the command quietly, as it ends other Unix tools, instead
    // of a panic at the next line printed. Runs keep what they saved: every file is written whole.
    #[cfg(target_os = "linux")]
    // SAFETY: setting a signal's disposition to its default before any thread starts.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if !e.use_stderr() => {
            // --help and --version.
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            eprintln!("{}", one_line(&e.render().to_string()));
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
        Command::Suite(a) => suite(a),
    };
    match result {
        Ok(()) => match super::progress::stopped_by() {
            Some(signal) => ExitCode::from((128 + signal).clamp(0, 255) as u8),
            None => ExitCode::SUCCESS,
        },
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

/// clap's error message on one line: its first line, the arguments it lists under it, and its tips
/// ("a similar subcommand exists"), without the usage and the pointer to `--help`.
fn one_line(text: &str) -> String {
    let mut head = String::new();
    let mut listed = Vec::new();
    let mut tips = Vec::new();
    for line in text.lines().map(str::trim).filter(|l| !l.is_empty()) {
        if line.starts_with("Usage:") || line.starts_with("For more information") {
            break;
        }
        if head.is_empty() {
            head = line.to_string();
        } else if let Some(tip) = line.strip_prefix("tip:") {
            tips.push(tip.trim().to_string());
        } else {
            listed.push(line.to_string());
        }
    }
    if head.is_empty() {
        head = "error: bad arguments".into();
    }
    if !listed.is_empty() {
        head = format!("{} {}", head, listed.join(", "));
    }
    if !tips.is_empty() {
        head = format!("{head} ({})", tips.join("; "));
    }
    head
}

#[cfg(test)]
mod tests {
    #[test]
    fn clap_messages_keep_what_they_name_on_one_line() {
        let missing = "error: the following required arguments were not provided:\n  --policy <POLICY>\n\nUsage: marsnav eval --policy <POLICY>\n\nFor more information, try '--help'.\n";
        assert_eq!(
            super::one_line(missing),
            "error: the following required arguments were not provided: --policy <POLICY>"
        );
        let typo = "error: unrecognized subcommand 'trian'\n\n  tip: a similar subcommand exists: 'train'\n\nUsage: marsnav <COMMAND>\n";
        assert_eq!(
            super::one_line(typo),
            "error: unrecognized subcommand 'trian' (a similar subcommand exists: 'train')"
        );
    }
}
