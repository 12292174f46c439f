//! The `coati` command: parses arguments, loads files, wires the stages together, prints
//! and writes the results. The work itself is done by the library crates.
//!
//! Exit codes: 0 done and clean, 1 a gate found a violation, 2 bad input, bad usage or an
//! output that could not be written, 130 interrupted by SIGINT, 143 by SIGTERM.

mod check;
mod cli;
mod commands;
mod files;
mod interrupt;
mod plot;
mod progress;
mod shell;
mod table;
mod trend_plot;

use clap::FromArgMatches;
use commands::Outcome;
use std::process::ExitCode;

fn main() -> ExitCode {
    let matches = check::command().get_matches();
    let cli = match cli::Cli::from_arg_matches(&matches) {
        Ok(cli) => cli,
        Err(e) => e.exit(),
    };
    if let Err(message) = check::check(&cli) {
        eprintln!("error: {message}");
        return ExitCode::from(2);
    }
    // Without --threads, rayon's global pool follows RAYON_NUM_THREADS (else one thread
    // per core); rapier's parallel step and the simulator's per-step work run in it.
    if let Some(n) = cli.threads()
        && let Err(e) = rayon::ThreadPoolBuilder::new().num_threads(n).build_global()
    {
        eprintln!("error: --threads: {e}");
        return ExitCode::from(2);
    }
    if let Err(e) = interrupt::install() {
        eprintln!("error: {e:#}");
        return ExitCode::from(2);
    }
    let result = match &cli.command {
        cli::Command::Plan(a) => commands::plan::run(a),
        cli::Command::Sim(a) => commands::sim::run(a),
        cli::Command::Run(a) => commands::run::run(a),
        cli::Command::Regress(a) => commands::regress::run(a),
        cli::Command::Merge(a) => commands::regress::merge(a),
        cli::Command::Trend(a) => commands::regress::trend(a),
        cli::Command::Robust(a) => commands::robust::run(a),
        cli::Command::Compare(a) => commands::compare::run(a),
        cli::Command::Gen(a) => commands::generate::run(a),
        cli::Command::Import(cli::ImportCommand::Movingai(a)) => commands::import::movingai(a),
        cli::Command::Import(cli::ImportCommand::Lorr(a)) => commands::import::lorr(a),
    };
    match result {
        Ok(Outcome::Clean) => ExitCode::SUCCESS,
        Ok(Outcome::Violation) => ExitCode::from(1),
        Err(e) => match e.downcast_ref::<commands::Interrupted>() {
            Some(what) => {
                eprintln!("coati: {what}");
                ExitCode::from(interrupt::exit_code())
            }
            None => {
                eprintln!("error: {e:#}");
                ExitCode::from(2)
            }
        },
    }
}
