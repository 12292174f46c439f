//! One module per subcommand. Each returns the process's outcome; errors (bad input,
//! unwritable output) become exit code 2 in `main`.

pub mod compare;
pub mod generate;
pub mod plan;
pub mod regress;
pub mod run;
pub mod sim;

use crate::cli::PlannerOpts;
use anyhow::anyhow;
use coati_planner::plan::run_id;
use coati_planner::{OptionNames, PlanError, PlanRequest, PlannerKind, Scenario};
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

/// The planner request the command line describes.
pub fn request(planner: PlannerKind, o: &PlannerOpts) -> PlanRequest {
    PlanRequest { planner, seed: o.seed, options: o.options.clone() }
}

/// A planner's error as the command line says it: options named as its flags.
pub fn flag_error(e: PlanError) -> anyhow::Error {
    anyhow!(e.describe(OptionNames::Flags))
}

/// `DIR/<scenario>-<planner>-s<seed>.<ext>`: the name of every output of one run.
pub fn output_path(dir: &Path, scenario: &Scenario, planner: PlannerKind, seed: u64, ext: &str) -> PathBuf {
    dir.join(format!("{}.{ext}", run_id(&scenario.name, Some(planner.name()), Some(seed))))
}
