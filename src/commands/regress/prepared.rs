//! Everything a regression run needs, loaded and checked before the first run: the
//! scenarios (each once), each run's planner request and options, its baseline report,
//! plan and robust report; and the directories the outputs go to. A bad suite or baseline
//! fails here in a second with exit 2.

use crate::cli::RegressArgs;
use crate::files;
use anyhow::{Context, Result, anyhow, bail};
use coati_model::{Plan, Scenario, SimOptions};
use coati_planner::PlanRequest;
use coati_validate::Report;
use coati_validate::robust::RobustReport;
use coati_validate::suite::SuiteRun;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// One run, ready to go: every input loaded and checked.
pub(super) struct Prepared {
    pub run: SuiteRun,
    pub scenario: usize,
    /// The planner's request; `None` for a run that executes a plan file.
    pub request: Option<PlanRequest>,
    /// The plan file such a run executes (read and checked against its scenario) and its bytes.
    pub given_plan: Option<(Plan, Vec<u8>)>,
    pub sim: SimOptions,
    pub baseline: Option<Report>,
    pub baseline_path: PathBuf,
    /// `<baseline dir>/<id>.plan.json`: where the baseline's plan is (or is written).
    pub plan_path: PathBuf,
    /// The baseline's plan and its bytes, when one is beside the baseline.
    pub baseline_plan: Option<(Plan, Vec<u8>)>,
    /// The robust baseline of an entry with `trials`.
    pub robust_baseline: Option<RobustReport>,
    pub robust_path: PathBuf,
}

/// The scenarios and the prepared runs of the `chosen` runs of the suite `source`.
pub(super) fn prepare(
    chosen: impl Iterator<Item = SuiteRun>,
    args: &RegressArgs,
    source: &str,
) -> Result<(Vec<Scenario>, Vec<Prepared>)> {
    let suite_dir = args.suite.parent().unwrap_or(Path::new(".")).to_path_buf();

    // Every input first.
    let mut scenarios: Vec<Scenario> = Vec::new();
    let mut scenario_index: BTreeMap<String, usize> = BTreeMap::new();
    let mut prepared = Vec::new();
    for mut run in chosen {
        if let Some(file) = &run.options.noise.delay_from {
            let model = files::load_delay_from(&suite_dir.join(file))
                .with_context(|| format!("{source}: run {} ({}): options.delay_from", run.index, run.id))?;
            run.options.noise.lorr_delay = Some(model);
        }
        let context = || format!("{source}: run {} ({})", run.index, run.id);
        let idx = match scenario_index.get(&run.scenario) {
            Some(&i) => i,
            None => {
                let sc = files::load_scenario(&suite_dir.join(&run.scenario)).with_context(context)?;
                scenarios.push(sc);
                scenario_index.insert(run.scenario.clone(), scenarios.len() - 1);
                scenarios.len() - 1
            }
        };
        let request =
            run.planner.map(|planner| PlanRequest { planner, seed: run.seed, options: run.options.plan.clone() });
        let given_plan = match &run.plan {
            Some(file) => Some(
                files::load_plan(&suite_dir.join(file), &scenarios[idx], None, run.options.plan.step_time)
                    .with_context(context)?,
            ),
            None => None,
        };
        let sim = run.options.sim;
        let baseline_path = args.baseline.join(format!("{}.report.json", run.id));
        let plan_path = args.baseline.join(format!("{}.plan.json", run.id));
        let baseline = if baseline_path.exists() {
            let text = files::read_text(&baseline_path)?;
            Some(Report::parse(&text, &baseline_path.display().to_string()).map_err(|e| anyhow!("{e}"))?)
        } else if args.bless {
            None
        } else {
            bail!(
                "{}: no baseline for run {} ({}); create the baselines with coati regress --bless",
                baseline_path.display(),
                run.index,
                run.id
            );
        };
        // A baseline made before baselines kept their plans still compares; only its
        // recording needs a new bless. A bless replaces the plan, so a broken one does not
        // stop it (its pair is then not recorded).
        let load = || -> Result<(Plan, Vec<u8>)> {
            files::load_plan(&plan_path, &scenarios[idx], Some(coati_model::PlanFormat::Coati), 1.0)
        };
        let baseline_plan = match (plan_path.exists(), args.bless) {
            (false, _) => None,
            (true, false) => Some(load()?),
            (true, true) => load().ok(),
        };
        let robust_path = args.baseline.join(format!("{}.robust.json", run.id));
        let robust_baseline = if run.trials.is_none() || (args.bless && !robust_path.exists()) {
            None
        } else if robust_path.exists() {
            let text = files::read_text(&robust_path)?;
            Some(RobustReport::parse(&text, &robust_path.display().to_string()).map_err(|e| anyhow!("{e}"))?)
        } else {
            bail!(
                "{}: no robust baseline for run {} ({}, trials = {}); create it with coati regress --bless",
                robust_path.display(),
                run.index,
                run.id,
                run.trials.unwrap_or(0)
            );
        };
        prepared.push(Prepared {
            run,
            scenario: idx,
            request,
            given_plan,
            sim,
            baseline,
            baseline_path,
            plan_path,
            baseline_plan,
            robust_baseline,
            robust_path,
        });
    }
    Ok((scenarios, prepared))
}

/// Checks the directories of the outputs written after the runs, so a directory that is not
/// there fails now, not after the suite has run; creates the output directory.
pub(super) fn check_outputs(args: &RegressArgs) -> Result<()> {
    files::ensure_dir(&args.out)?;
    for (option, path) in [("--summary", &args.summary), ("--junit", &args.junit), ("--results", &args.results)] {
        if let Some(dir) = path.as_deref().and_then(Path::parent).filter(|d| !d.as_os_str().is_empty())
            && !dir.is_dir()
        {
            bail!(
                "{option} {}: the directory {} does not exist; create it or write elsewhere",
                path.as_deref().unwrap_or(dir).display(),
                dir.display()
            );
        }
    }
    Ok(())
}
