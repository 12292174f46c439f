//! `coati gen`: a random valid scenario, for Monte Carlo suites and scale tests.

use super::Outcome;
use crate::cli::GenArgs;
use crate::files;
use anyhow::{Result, bail};
use coati_planner::generate::{GenOptions, generate};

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
    let text = generate(&o)?.to_toml();
    match &args.output {
        Some(path) => {
            files::write_atomic(path, text.as_bytes())?;
            eprintln!("scenario written to {}", path.display());
        }
        None => print!("{text}"),
    }
    Ok(Outcome::Clean)
}
