//! `coati regress`, `coati merge` and `coati trend`: the nightly comparison of a suite of
//! runs with the committed baselines, sharded over machines if wanted; the recordings of
//! what regressed; the Markdown summary; the history of the nights.
//!
//! Everything that can be wrong with the inputs (suite, scenarios, options, baselines and
//! their plans) is checked before the first run, so a bad suite fails in a second with exit
//! 2. Baselines (reports and plans) are only ever written by `--bless`, all or none.

mod merge;
mod record;
mod text;

pub(crate) use text::{flags, sh};

pub use merge::{merge, trend};

use super::robust::suite_batch;
use super::sim::execute;
use super::{Interrupted, Outcome};
use crate::cli::RegressArgs;
use crate::files;
use crate::interrupt;
use crate::progress::Progress;
use anyhow::{Context, Result, anyhow, bail};
use coati_planner::{Plan, PlanRequest, Scenario};
use coati_sim::SimOptions;
use coati_validate::Report;
use coati_validate::regress::{self, Results, RunResult};
use coati_validate::report::digest;
use coati_validate::robust::RobustReport;
use coati_validate::suite::{self, Shard, SuiteRun};
use rayon::prelude::*;
use record::Recordings;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// One run, ready to go: every input loaded and checked.
struct Prepared {
    run: SuiteRun,
    scenario: usize,
    request: PlanRequest,
    sim: SimOptions,
    baseline: Option<Report>,
    baseline_path: PathBuf,
    /// `<baseline dir>/<id>.plan.json`: where the baseline's plan is (or is written).
    plan_path: PathBuf,
    /// The baseline's plan and its bytes, when one is beside the baseline.
    baseline_plan: Option<(Plan, Vec<u8>)>,
    /// The robust baseline of an entry with `trials`.
    robust_baseline: Option<RobustReport>,
    robust_path: PathBuf,
}

/// One finished run: its result, its plan as written, its recordings.
struct Done {
    result: RunResult,
    plan_json: String,
    recordings: Recordings,
}

pub fn run(args: &RegressArgs) -> Result<Outcome> {
    let suite_text = files::read_text(&args.suite)?;
    let source = args.suite.display().to_string();
    let runs = suite::parse(&suite_text, &source).map_err(|e| anyhow!("{e}"))?;
    let total = runs.len();
    let shard = args.shard.as_deref().map(Shard::parse).transpose().map_err(|e| anyhow!(e))?;
    if let Some(unknown) = args.only.iter().find(|id| !runs.iter().any(|r| &r.id == *id)) {
        let ids: Vec<&str> = runs.iter().map(|r| r.id.as_str()).collect();
        bail!("--only {unknown}: {source} has no run of this id; its runs are {}", ids.join(", "));
    }
    let suite_dir = args.suite.parent().unwrap_or(Path::new(".")).to_path_buf();

    // Every input first.
    let mut scenarios: Vec<Scenario> = Vec::new();
    let mut scenario_index: BTreeMap<String, usize> = BTreeMap::new();
    let mut prepared = Vec::new();
    let chosen =
        |r: &SuiteRun| shard.is_none_or(|s| s.contains(r.index)) && (args.only.is_empty() || args.only.contains(&r.id));
    for run in runs.into_iter().filter(chosen) {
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
        let request = PlanRequest { planner: run.planner, seed: run.seed, options: run.options.plan.clone() };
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
            files::load_plan(&plan_path, &scenarios[idx], Some(files::PlanFormat::Coati), 1.0)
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
            sim,
            baseline,
            baseline_path,
            plan_path,
            baseline_plan,
            robust_baseline,
            robust_path,
        });
    }
    files::ensure_dir(&args.out)?;
    // Outputs written after the runs are checked before them: a directory that is not
    // there fails now, not after the suite has run.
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

    // The runs, in parallel; results keep suite order. A signal stops the runs under way
    // at their next check (a recording being written is removed), starts no other, and
    // writes no results, JUnit file, summary or baseline.
    eprintln!("regress: running {} runs on {} threads", prepared.len(), rayon::current_num_threads());
    let progress = Progress::new(prepared.len());
    let outcomes: Vec<Option<Result<Done>>> = prepared
        .par_iter()
        .map(|p| {
            if interrupt::requested() {
                return None;
            }
            let r = execute_one(p, &scenarios[p.scenario], args);
            if interrupt::requested() {
                return None;
            }
            progress.done(&p.run.id, r.as_ref().map(|x| text::status_name(x.result.status)).unwrap_or("error"));
            Some(r)
        })
        .collect();
    progress.finish();
    if interrupt::requested() {
        let done = outcomes.iter().filter(|o| o.is_some()).count();
        return Err(anyhow::Error::new(Interrupted(format!(
            "interrupted by {} after {done} of {} runs; no results, JUnit file, summary or baseline was written (the plans and recordings of finished runs stay in {})",
            interrupt::name(),
            prepared.len(),
            args.out.display()
        ))));
    }
    let mut done = Vec::with_capacity(outcomes.len());
    for o in outcomes.into_iter().flatten() {
        done.push(o?);
    }
    let (mut results, mut plans, mut recordings) = (Vec::new(), Vec::new(), BTreeMap::new());
    for d in done {
        plans.push(d.plan_json);
        recordings.insert(d.result.id.clone(), d.recordings);
        results.push(d.result);
    }
    let results = Results {
        format: regress::RESULTS_FORMAT.into(),
        suite: source.clone(),
        suite_digest: digest(suite_text.as_bytes()),
        shard: shard.map(|s| s.to_string()),
        suite_runs: total,
        runs: if args.no_timings { results.into_iter().map(zero_timing).collect() } else { results },
    };
    for r in &results.runs {
        files::write_atomic(&args.out.join(format!("{}.report.json", r.id)), r.report.to_json().as_bytes())?;
        if let Some(robust) = &r.robust {
            files::write_atomic(&args.out.join(format!("{}.robust.json", r.id)), robust.to_json().as_bytes())?;
        }
    }
    let results_path = args.results.clone().unwrap_or_else(|| args.out.join("results.json"));
    files::write_atomic(&results_path, results.to_json().as_bytes())?;
    if let Some(j) = &args.junit {
        files::write_atomic(j, regress::junit(&results, !args.no_timings).as_bytes())?;
    }
    let runs: BTreeMap<String, &SuiteRun> = prepared.iter().map(|p| (p.run.id.clone(), &p.run)).collect();
    let commands = text::Commands::new(&args.suite, &args.baseline, args.tolerance, args.exact);
    let extras = text::extras(&results, &recordings, &runs, &commands);
    if let Some(path) = &args.summary {
        let md = coati_validate::summary::markdown("coati regress", &results, &extras);
        files::write_atomic(path, md.as_bytes())?;
    }
    print!("{}", text::summary_text(&results, &recordings));
    println!("results written to {}", results_path.display());
    if let Some(path) = &args.summary {
        println!("summary written to {}", path.display());
    }

    if args.bless {
        // Every baseline and its plan is written under its temporary name first and
        // renamed only when all are written, so a failure or an interrupt leaves the old set
        // whole.
        files::ensure_dir(&args.baseline)?;
        let mut staged = Vec::with_capacity(2 * prepared.len());
        for ((p, r), plan) in prepared.iter().zip(&results.runs).zip(&plans) {
            staged.push(files::stage(&p.baseline_path, r.report.without_timing().to_json().as_bytes())?);
            staged.push(files::stage(&p.plan_path, plan.as_bytes())?);
            if let Some(robust) = &r.robust {
                staged.push(files::stage(&p.robust_path, robust.to_json().as_bytes())?);
            }
        }
        if interrupt::requested() {
            return Err(anyhow::Error::new(Interrupted(format!(
                "interrupted by {} before the baselines were renamed into place; they are unchanged",
                interrupt::name()
            ))));
        }
        for s in staged {
            s.commit()?;
        }
        println!("blessed {} baselines and their plans in {}", prepared.len(), args.baseline.display());
        return Ok(Outcome::Clean);
    }
    Ok(if results.failed() { Outcome::Violation } else { Outcome::Clean })
}

fn zero_timing(mut r: RunResult) -> RunResult {
    r.report = r.report.without_timing();
    r
}

fn execute_one(p: &Prepared, scenario: &Scenario, args: &RegressArgs) -> Result<Done> {
    let started = Instant::now();
    let control = interrupt::control().with_deadline(Some(p.request.options.deadline()));
    let plan = coati_planner::plan(scenario, &p.request, &control).map_err(|e| anyhow!("run {}: {e}", p.run.id))?;
    let plan_ms = started.elapsed().as_secs_f64() * 1e3;
    let json = plan.to_json();
    files::write_atomic(&args.out.join(format!("{}.plan.json", p.run.id)), json.as_bytes())?;
    let (_, report) = execute(scenario, &plan, json.as_bytes(), &p.sim, &mut [], plan_ms, &interrupt::control())
        .map_err(|e| anyhow!("run {}: {e}", p.run.id))?;
    let mut findings = match &p.baseline {
        Some(b) => regress::compare(b, &report, regress::Strictness { tolerance: args.tolerance, exact: args.exact }),
        None => Vec::new(),
    };
    let robust = match p.run.trials {
        Some(trials) => {
            let o = &p.run.options;
            let r = suite_batch(scenario, &plan, json.as_bytes(), &p.sim, &o.noise, p.run.seed, trials)
                .map_err(|e| anyhow!("run {}: {e}", p.run.id))?;
            if let Some(b) = &p.robust_baseline {
                findings.extend(coati_validate::robust::compare(b, &r));
                findings.sort_by_key(|f| f.kind);
            }
            Some(r)
        }
        None => None,
    };
    let status = regress::status(&findings);
    let recordings = record::record(p, scenario, &plan, json.as_bytes(), &report, &findings, args)?;
    let result = RunResult { index: p.run.index, id: p.run.id.clone(), status, findings, report, robust };
    Ok(Done { result, plan_json: json, recordings })
}
