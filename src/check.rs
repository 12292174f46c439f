//! Every option value checked before a command starts, under the flag the user typed:
//! `coati robust --actuation-noise -1` says `--actuation-noise: must be a non-negative
//! number …, got -1`, in a second, before any file is read.
//!
//! The option structs of the libraries check themselves (`validate`); this adds the
//! options of the commands. Numbers may be negative on the command line ([`command`]), so a
//! negative value reaches its check instead of being taken for a flag, and a whole-number
//! option given a negative or fractional value says what it takes.

use crate::cli::{Cli, Command, ImportCommand, PlanFile};
use clap::CommandFactory;
use clap::builder::ValueParser;
use coati_model::{OptionError, OptionNames};
use std::any::TypeId;

/// The command line as clap reads it.
pub fn command() -> clap::Command {
    fn adjust(cmd: clap::Command) -> clap::Command {
        cmd.allow_negative_numbers(true).mut_args(whole_numbers).mut_subcommands(adjust)
    }
    adjust(Cli::command())
}

/// A whole-number option parses its value with [`whole`], so that `-1` or `2.5` is told
/// what the option takes.
fn whole_numbers(arg: clap::Arg) -> clap::Arg {
    let id = arg.get_value_parser().type_id();
    if id == TypeId::of::<u64>() {
        arg.value_parser(ValueParser::new(whole::<u64>))
    } else if id == TypeId::of::<usize>() {
        arg.value_parser(ValueParser::new(whole::<usize>))
    } else if id == TypeId::of::<u32>() {
        arg.value_parser(ValueParser::new(whole::<u32>))
    } else {
        arg
    }
}

fn whole<T: std::str::FromStr>(s: &str) -> Result<T, String> {
    s.trim().parse().map_err(|_| format!("must be a whole number of 0 or more, got {s}"))
}

/// Checks every option of the command `cli` holds.
pub fn check(cli: &Cli) -> Result<(), String> {
    if let Some(n) = cli.threads() {
        at_least_one("--threads", n)?;
    }
    let flags = |e: OptionError| e.describe(OptionNames::Flags);
    match &cli.command {
        Command::Plan(a) => a.opts.options.validate().map_err(flags),
        Command::Run(a) => {
            a.opts.options.validate().map_err(flags)?;
            a.sim.validate().map_err(flags)
        }
        Command::Sim(a) => {
            plan_file(&a.input)?;
            a.sim.validate().map_err(flags)?;
            a.noise.validate().map_err(flags)
        }
        Command::Robust(a) => {
            plan_file(&a.input)?;
            a.sim.validate().map_err(flags)?;
            a.noise.validate().map_err(flags)?;
            if a.trials == 0 {
                return Err("--trials: must be at least 1, got 0".into());
            }
            share("--max-risk", a.max_risk, "a share of trials")
        }
        Command::Regress(a) => non_negative("--tolerance", a.tolerance, "map units"),
        Command::Compare(a) => at_least_one("--runs", a.runs),
        Command::Gen(a) => {
            at_least_one("--robots", a.robots)?;
            if !(a.world.is_finite() && a.world > 0.0) {
                return Err(format!("--world: must be a positive number of map units, got {}", a.world));
            }
            Ok(())
        }
        Command::Import(ImportCommand::Movingai(a)) => {
            if a.agents == Some(0) {
                return Err("--agents: must be at least 1, got 0; leave it out for every agent".into());
            }
            a.robots.validate().map_err(flags)
        }
        Command::Import(ImportCommand::Lorr(a)) => {
            if a.agents == Some(0) {
                return Err("--agents: must be at least 1, got 0; leave it out for every agent".into());
            }
            a.robots.validate().map_err(flags)
        }
        Command::Merge(_) | Command::Trend(_) => Ok(()),
    }
}

fn plan_file(p: &PlanFile) -> Result<(), String> {
    if p.step_time.is_finite() && p.step_time > 0.0 {
        Ok(())
    } else {
        Err(format!(
            "--step-time: is {}; give the steps (coati's unit of time) of one solver time step, above 0",
            p.step_time
        ))
    }
}

fn at_least_one(flag: &str, n: usize) -> Result<(), String> {
    if n >= 1 { Ok(()) } else { Err(format!("{flag}: must be at least 1, got {n}")) }
}

fn non_negative(flag: &str, x: f64, unit: &str) -> Result<(), String> {
    if x.is_finite() && x >= 0.0 {
        Ok(())
    } else {
        Err(format!("{flag}: must be a non-negative number of {unit}, got {x}"))
    }
}

fn share(flag: &str, x: f64, what: &str) -> Result<(), String> {
    if x.is_finite() && (0.0..=1.0).contains(&x) {
        Ok(())
    } else {
        Err(format!("{flag}: must be {what} between 0 and 1, got {x}"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::FromArgMatches;

    /// The positional arguments each command needs to parse (the files are not read).
    fn positionals(path: &[&str]) -> Vec<&'static str> {
        match path {
            ["plan"] => vec!["s.toml", "--planner", "coa"],
            ["run"] => vec!["s.toml"],
            ["sim"] | ["robust"] => vec!["s.toml", "--plan", "p.json"],
            ["merge"] => vec!["r.json", "--results", "out.json"],
            ["trend"] => vec!["h.jsonl", "--plot", "dir"],
            ["compare"] => vec!["s.toml"],
            ["gen"] => vec!["--robots", "3"],
            ["import", "movingai"] => vec!["m.map", "s.scen"],
            ["import", "lorr"] => vec!["p.json"],
            _ => vec![],
        }
    }

    fn numeric(arg: &clap::Arg) -> bool {
        let id = arg.get_value_parser().type_id();
        [TypeId::of::<f64>(), TypeId::of::<u64>(), TypeId::of::<usize>(), TypeId::of::<u32>()].iter().any(|t| id == *t)
    }

    /// Every numeric option of every command, given -1: rejected with a message that names
    /// the option and the value, by clap (whole numbers) or by the option's own check.
    #[test]
    fn every_numeric_option_rejects_minus_one_with_its_own_message() {
        let mut cases = Vec::new();
        let root = command();
        let mut stack: Vec<(Vec<String>, &clap::Command)> =
            root.get_subcommands().map(|c| (vec![c.get_name().to_string()], c)).collect();
        while let Some((path, cmd)) = stack.pop() {
            for sub in cmd.get_subcommands() {
                let mut p = path.clone();
                p.push(sub.get_name().to_string());
                stack.push((p, sub));
            }
            if cmd.has_subcommands() {
                continue;
            }
            for arg in cmd.get_arguments().filter(|a| numeric(a)) {
                let long = arg.get_long().expect("numeric options are long flags");
                cases.push((path.clone(), long.to_string()));
            }
        }
        assert!(cases.len() > 60, "{} numeric options found", cases.len());
        for (path, long) in &cases {
            let p: Vec<&str> = path.iter().map(String::as_str).collect();
            let flag = format!("--{long}");
            let mut argv = vec!["coati"];
            argv.extend(&p);
            // A required option under test (gen's --robots) is given only once, as -1.
            let needed = positionals(&p);
            if needed.contains(&flag.as_str()) {
                argv.extend(needed.iter().take_while(|a| **a != flag));
            } else {
                argv.extend(needed);
            }
            argv.extend([flag.as_str(), "-1"]);
            let message = match command().try_get_matches_from(&argv) {
                Err(e) => e.to_string(),
                Ok(m) => {
                    let cli = Cli::from_arg_matches(&m).unwrap_or_else(|e| panic!("{argv:?}: {e}"));
                    check(&cli).err().unwrap_or_else(|| panic!("{argv:?} was accepted"))
                }
            };
            assert!(message.contains(&format!("--{long}")), "{argv:?}: {message}");
            assert!(message.contains("-1"), "{argv:?}: {message}");
            assert!(!message.contains("tip: to pass '-1' as a value"), "{argv:?}: {message}");
        }
    }

    #[test]
    fn the_message_of_a_negative_noise_is_the_options_own() {
        let argv = ["coati", "robust", "s.toml", "--plan", "p.json", "--actuation-noise", "-1"];
        let cli = Cli::from_arg_matches(&command().try_get_matches_from(argv).unwrap()).unwrap();
        assert_eq!(
            check(&cli),
            Err("--actuation-noise: must be a non-negative number (a fraction of max_speed), got -1".into())
        );
        let e = command().try_get_matches_from(["coati", "robust", "s.toml", "--plan", "p.json", "--trials", "-1"]);
        let text = e.unwrap_err().to_string();
        assert!(
            text.contains("invalid value '-1' for '--trials <TRIALS>': must be a whole number of 0 or more, got -1"),
            "{text}"
        );
    }
}
