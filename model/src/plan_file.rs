//! Plan files of every format coati reads: `coati-plan/1` (JSON, from any planner), LaCAM's
//! result file and EECBS's paths file, told apart by their content ([`PlanFormat::detect`])
//! or named, and read into a [`Plan`] that fits a scenario ([`read_plan`]). A League of
//! Robot Runners output is read by [`crate::lorr::read_plan`].

use crate::input::{InputError, Problem};
use crate::lorr::{self, LorrPaths};
use crate::mapf::{SolverFormat, plans, solvers};
use crate::plan::Plan;
use crate::scenario::Scenario;
use serde::{Deserialize, Serialize};

/// The formats of the plan files coati reads.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[serde(rename_all = "kebab-case")]
pub enum PlanFormat {
    /// coati-plan/1 (JSON), from any planner.
    Coati,
    /// LaCAM's result file (`key=value` lines, `solution=`, one line per time step).
    Lacam,
    /// EECBS's paths file (`Agent i: (row,col)->…`).
    Eecbs,
    /// The output file of the League of Robot Runners' simulator (JSON with `actualPaths`).
    Lorr,
}

impl PlanFormat {
    pub const ALL: [PlanFormat; 4] = [PlanFormat::Coati, PlanFormat::Lacam, PlanFormat::Eecbs, PlanFormat::Lorr];

    pub fn name(self) -> &'static str {
        match self {
            PlanFormat::Coati => "coati",
            PlanFormat::Lacam => "lacam",
            PlanFormat::Eecbs => "eecbs",
            PlanFormat::Lorr => "lorr",
        }
    }

    /// The format of a file's text: JSON with LoRR's keys is a LoRR output, other JSON is
    /// coati's, else a solver's that its first line names; `None` when neither fits.
    pub fn detect(text: &str) -> Option<PlanFormat> {
        if lorr::looks_like(text) {
            return Some(PlanFormat::Lorr);
        }
        if text.trim_start().starts_with('{') {
            return Some(PlanFormat::Coati);
        }
        solvers::detect(text).map(|f| match f {
            SolverFormat::Lacam => PlanFormat::Lacam,
            SolverFormat::Eecbs => PlanFormat::Eecbs,
        })
    }
}

/// Reads the plan file `source` (its text `text`) in `format` (detected from the content
/// when `None`) and checks that it fits `scenario`; a solver's plan becomes a timed plan
/// through cell centres, `step_time` steps per solver step (validated by the caller: a
/// positive number).
pub fn read_plan(
    text: &str,
    source: &str,
    scenario: &Scenario,
    format: Option<PlanFormat>,
    step_time: f64,
) -> Result<Plan, InputError> {
    read_plan_with(text, source, scenario, format, step_time, LorrPaths::Actual)
}

/// [`read_plan`], with the paths of a LoRR output to execute (`lorr_paths`; other formats
/// have one set of paths).
pub fn read_plan_with(
    text: &str,
    source: &str,
    scenario: &Scenario,
    format: Option<PlanFormat>,
    step_time: f64,
    lorr_paths: LorrPaths,
) -> Result<Plan, InputError> {
    let Some(format) = format.or_else(|| PlanFormat::detect(text)) else {
        let names: Vec<&str> = PlanFormat::ALL.iter().map(|f| f.name()).collect();
        return Err(InputError::one(
            source,
            Problem::new(
                "",
                format!(
                    "is neither a coati-plan/1 file (JSON) nor a LaCAM result file nor an EECBS paths file nor a LoRR output; name its format with the plan format option ({})",
                    names.join(", ")
                ),
            ),
        ));
    };
    let solver = match format {
        PlanFormat::Coati => {
            let plan = Plan::parse(text, source)?;
            plan.check(scenario, source)?;
            return Ok(plan);
        }
        PlanFormat::Lacam => SolverFormat::Lacam,
        PlanFormat::Eecbs => SolverFormat::Eecbs,
        PlanFormat::Lorr => return lorr::read_plan(text, source, scenario, lorr_paths, step_time),
    };
    let solved = solvers::parse(text, source, solver)?;
    plans::from_solver(scenario, &solved, step_time, source)
}
