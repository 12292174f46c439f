//! `coati gen`: a random valid scenario, for Monte Carlo suites and scale tests.

use super::Outcome;
use super::Written;
use crate::cli::GenArgs;
use crate::files;
use crate::interrupt;
use anyhow::{Result, bail};
use coati_planner::generate::{GenError, GenOptions, generate};

pub fn run(args: &GenArgs) -> Result<Outcome> {
    if !(args.world.is_finite() && args.world > 0.0) {
        bail!("--world must be a positive number of map units, got {}", args.world);
    }
    if args.robots == 0 {
        bail!("--robots must be at least 1");
    }
    let o = GenOptions {
        robots: args.robots,
        statics: args.statics,
        dynamics: args.dynamics,
        world: args.world,
        seed: args.seed,
    };
    eprintln!("gen: placing {} static obstacles, {} robots and {} dynamic obstacles", o.statics, o.robots, o.dynamics);
    let text = match generate(&o, &interrupt::control()) {
        Ok(s) => s.to_toml(),
        Err(GenError::Stopped(_)) => return Err(Written::default().interrupted("generating the scenario")),
        Err(e) => return Err(e.into()),
    };
    match &args.output {
        Some(path) => {
            files::write_atomic(path, text.as_bytes())?;
            eprintln!("scenario written to {}", path.display());
        }
        None => print!("{text}"),
    }
    Ok(Outcome::Clean)
}
