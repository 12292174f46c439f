//! One module per subcommand. Each returns the process's outcome; errors (bad input,
//! unwritable output) become exit code 2 in `main`.

pub mod compare;
pub mod generate;
pub mod plan;
pub mod regress;
pub mod run;
pub mod sim;

use crate::cli::{InitName, ObjectiveName, PlannerName, PlannerOpts, RandomnessName};
use anyhow::{Result, bail};
use coati_planner::coa::{Init, Randomness};
use coati_planner::{ObjectiveSettings, PlanRequest, PlannerKind, Scenario};
use std::path::{Path, PathBuf};

/// What a finished command tells the shell.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Outcome {
    /// Exit 0: done, nothing to report.
    Clean,
    /// Exit 1: a gate found a violation (or a regression).
    Violation,
    /// Exit 130: stopped by an interrupt (Ctrl-C), with what was and was not written.
    Interrupted(String),
}

pub fn planner_kind(p: PlannerName) -> PlannerKind {
    match p {
        PlannerName::Coa => PlannerKind::Coa,
        PlannerName::Astar => PlannerKind::Astar,
        PlannerName::Thetastar => PlannerKind::Thetastar,
        PlannerName::Prioritized => PlannerKind::Prioritized,
    }
}

/// The planner request the options describe, after checking them.
pub fn request(planner: PlannerKind, o: &PlannerOpts) -> Result<PlanRequest> {
    if let Some(m) = o.margin
        && !(m.is_finite() && m >= 0.0)
    {
        bail!("--margin must be a non-negative number, got {m}");
    }
    if !(o.max_wait.is_finite() && o.max_wait >= 0.0) {
        bail!("--max-wait must be a non-negative number of steps, got {}", o.max_wait);
    }
    if !(o.line_noise.is_finite() && o.line_noise >= 0.0) {
        bail!("--line-noise must be a non-negative number, got {}", o.line_noise);
    }
    let mut req = PlanRequest::new(planner, o.seed);
    req.objective = match o.objective {
        ObjectiveName::Paper => ObjectiveSettings::paper(),
        ObjectiveName::Sound => ObjectiveSettings::sound(o.margin.unwrap_or(coati_planner::DEFAULT_SOUND_MARGIN)),
    };
    req.warm_start = o.warm_start;
    if let Some(m) = o.margin {
        req.prioritized.margin = m;
    }
    req.prioritized.max_wait = o.max_wait;
    req.prioritized.retries = o.retries;
    req.coa.waypoints = o.waypoints;
    req.coa.iterations = o.iterations;
    req.coa.population = o.population;
    req.coa.init = match o.init {
        InitName::Uniform => Init::Uniform,
        InitName::Line => Init::Line,
    };
    req.coa.line_noise = o.line_noise;
    req.coa.randomness = match o.randomness {
        Some(RandomnessName::PerDimension) => Randomness::PerDimension,
        Some(RandomnessName::PerCoati) => Randomness::PerCoati,
        None => Randomness::default_for(req.objective.kind),
    };
    req.max_memory_mb = o.max_memory;
    req.grid.resolution = o.grid_resolution;
    req.grid.max_cells = o.max_cells;
    Ok(req)
}

/// `DIR/<scenario>-<planner>-s<seed>.<ext>`: the name of every output of one run.
pub fn output_path(dir: &Path, scenario: &Scenario, planner: PlannerKind, seed: u64, ext: &str) -> PathBuf {
    dir.join(format!("{}-{}-s{seed}.{ext}", scenario.name, planner.name()))
}

/// Planner and simulator options given as `key = value` pairs (a suite entry, a
/// `compare --planner NAME:key=value,...` spec), read with the command line's own parser:
/// the same names, defaults and checks as `coati run`.
pub fn options_from_pairs(
    planner: PlannerKind,
    seed: u64,
    pairs: &[(String, String)],
) -> Result<(PlanRequest, coati_sim::SimOptions)> {
    #[derive(clap::Parser, Debug)]
    #[command(no_binary_name = true)]
    struct Pairs {
        #[command(flatten)]
        planner: PlannerOpts,
        #[command(flatten)]
        sim: crate::cli::SimOpts,
    }
    let mut argv = vec!["--seed".to_string(), seed.to_string()];
    for (k, v) in pairs {
        argv.push(format!("--{}", k.replace('_', "-")));
        argv.push(v.clone());
    }
    let o = <Pairs as clap::Parser>::try_parse_from(&argv)
        .map_err(|e| anyhow::anyhow!("{}", e.to_string().lines().next().unwrap_or("").trim_start_matches("error: ")))?;
    Ok((request(planner, &o.planner)?, sim::sim_options(&o.sim)?))
}
