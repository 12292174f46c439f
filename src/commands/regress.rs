//! `coati regress` and `coati merge`: the nightly comparison of a suite of runs with the
//! committed baselines, sharded over machines if wanted.
//!
//! Everything that can be wrong with the inputs (suite, scenarios, options, baselines) is
//! checked before the first run, so a bad suite fails in a second with exit 2. Baselines
//! are only ever written by `--bless`, each atomically.

use super::robust::suite_batch;
use super::sim::execute;
use super::{Interrupted, Outcome};
use crate::cli::{MergeArgs, RegressArgs};
use crate::files;
use crate::interrupt;
use crate::progress::Progress;
use anyhow::{Context, Result, anyhow, bail};
use coati_planner::{PlanRequest, Scenario};
use coati_sim::{Kind, SimOptions};
use coati_validate::Report;
use coati_validate::regress::{self, Results, RunResult, Status, Strictness};
use coati_validate::report::digest;
use coati_validate::robust::RobustReport;
use coati_validate::suite::{self, Shard, SuiteRun};
use rayon::prelude::*;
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
    /// The robust baseline of an entry with `trials`.
    robust_baseline: Option<RobustReport>,
    robust_path: PathBuf,
}

pub fn run(args: &RegressArgs) -> Result<Outcome> {
    let suite_text = files::read_text(&args.suite)?;
    let source = args.suite.display().to_string();
    let runs = suite::parse(&suite_text, &source).map_err(|e| anyhow!("{e}"))?;
    let total = runs.len();
    let shard = args.shard.as_deref().map(Shard::parse).transpose().map_err(|e| anyhow!(e))?;
    let suite_dir = args.suite.parent().unwrap_or(Path::new(".")).to_path_buf();

    // Every input first.
    let mut scenarios: Vec<Scenario> = Vec::new();
    let mut scenario_index: BTreeMap<String, usize> = BTreeMap::new();
    let mut prepared = Vec::new();
    for run in runs.into_iter().filter(|r| shard.is_none_or(|s| s.contains(r.index))) {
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
            robust_baseline,
            robust_path,
        });
    }
    files::ensure_dir(&args.out)?;

    // The runs, in parallel; results keep suite order. A signal stops the runs under way
    // at their next check, starts no other, and writes no results, JUnit file or baseline.
    eprintln!("regress: running {} runs on {} threads", prepared.len(), rayon::current_num_threads());
    let progress = Progress::new(prepared.len());
    let outcomes: Vec<Option<Result<RunResult>>> = prepared
        .par_iter()
        .map(|p| {
            if interrupt::requested() {
                return None;
            }
            let r = execute_one(p, &scenarios[p.scenario], args);
            if interrupt::requested() {
                return None;
            }
            progress.done(&p.run.id, r.as_ref().map(|x| status_name(x.status)).unwrap_or("error"));
            Some(r)
        })
        .collect();
    progress.finish();
    if interrupt::requested() {
        let done = outcomes.iter().filter(|o| o.is_some()).count();
        return Err(anyhow::Error::new(Interrupted(format!(
            "interrupted by {} after {done} of {} runs; no results, JUnit file or baseline was written (the plans of finished runs stay in {})",
            interrupt::name(),
            prepared.len(),
            args.out.display()
        ))));
    }
    let mut results = Vec::with_capacity(outcomes.len());
    for o in outcomes.into_iter().flatten() {
        results.push(o?);
    }
    let results = Results {
        format: regress::RESULTS_FORMAT.into(),
        suite: source.clone(),
        suite_digest: digest(suite_text.as_bytes()),
        shard: shard.map(|s| s.to_string()),
        suite_runs: total,
        runs: if args.no_timings { results.into_iter().map(zero_timing).collect() } else { results },
    };
    for p in &prepared {
        let r = results.runs.iter().find(|r| r.index == p.run.index);
        if let Some(r) = r {
            files::write_atomic(&args.out.join(format!("{}.report.json", r.id)), r.report.to_json().as_bytes())?;
            if let Some(robust) = &r.robust {
                files::write_atomic(&args.out.join(format!("{}.robust.json", r.id)), robust.to_json().as_bytes())?;
            }
        }
    }
    let results_path = args.results.clone().unwrap_or_else(|| args.out.join("results.json"));
    files::write_atomic(&results_path, results.to_json().as_bytes())?;
    if let Some(j) = &args.junit {
        files::write_atomic(j, regress::junit(&results, !args.no_timings).as_bytes())?;
    }
    print!("{}", summary_text(&results));
    println!("results written to {}", results_path.display());

    if args.bless {
        // Every baseline is written under its temporary name first and renamed only when
        // all are written, so a failure or an interrupt leaves the old set whole.
        files::ensure_dir(&args.baseline)?;
        let mut staged = Vec::with_capacity(prepared.len());
        for (p, r) in prepared.iter().zip(&results.runs) {
            staged.push(files::stage(&p.baseline_path, r.report.without_timing().to_json().as_bytes())?);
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
        println!("blessed {} baselines in {}", prepared.len(), args.baseline.display());
        return Ok(Outcome::Clean);
    }
    Ok(if results.failed() { Outcome::Violation } else { Outcome::Clean })
}

fn zero_timing(mut r: RunResult) -> RunResult {
    r.report = r.report.without_timing();
    r
}

fn execute_one(p: &Prepared, scenario: &Scenario, args: &RegressArgs) -> Result<RunResult> {
    let started = Instant::now();
    let control = interrupt::control().with_deadline(Some(p.request.options.deadline()));
    let plan = coati_planner::plan(scenario, &p.request, &control).map_err(|e| anyhow!("run {}: {e}", p.run.id))?;
    let plan_ms = started.elapsed().as_secs_f64() * 1e3;
    let json = plan.to_json();
    files::write_atomic(&args.out.join(format!("{}.plan.json", p.run.id)), json.as_bytes())?;
    let (_, report) = execute(scenario, &plan, json.as_bytes(), &p.sim, &mut [], plan_ms, &interrupt::control())
        .map_err(|e| anyhow!("run {}: {e}", p.run.id))?;
    let mut findings = match &p.baseline {
        Some(b) => regress::compare(b, &report, Strictness { tolerance: args.tolerance, exact: args.exact }),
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
    Ok(RunResult {
        index: p.run.index,
        id: p.run.id.clone(),
        status: regress::status(&findings),
        findings,
        report,
        robust,
    })
}

/// One line per run, then the findings of every run that has any.
fn summary_text(results: &Results) -> String {
    let mut out = String::new();
    let count = |s: Status| results.runs.iter().filter(|r| r.status == s).count();
    for r in &results.runs {
        let c = r.report.contacts;
        out.push_str(&format!(
            "{:<10} {:<36} contacts {}/{}/{}/{}  {}\n",
            status_name(r.status),
            r.id,
            c[Kind::Robot],
            c[Kind::Static],
            c[Kind::Dynamic],
            c[Kind::Wall],
            if r.report.verdict.clean() { "clean" } else { "violation" }
        ));
        if let Some(b) = &r.robust {
            let c = b.contact;
            out.push_str(&format!(
                "{:<10} {:<36} robust: contact in {:.1}% [{:.1}%, {:.1}%] of {} trials (policy {})\n",
                "",
                "",
                c.share * 100.0,
                c.low * 100.0,
                c.high * 100.0,
                b.header.trials,
                b.header.options.policy
            ));
        }
        for f in &r.findings {
            out.push_str(&format!("    {} {}\n", f.kind.label(), f.message));
        }
    }
    out.push_str(&format!(
        "{} runs: {} pass, {} improved, {} regressed (contacts are robot-robot/static/dynamic/wall)\n",
        results.runs.len(),
        count(Status::Pass),
        count(Status::Improved),
        count(Status::Regressed)
    ));
    out
}

fn status_name(s: Status) -> &'static str {
    match s {
        Status::Pass => "pass",
        Status::Improved => "improved",
        Status::Regressed => "REGRESSED",
    }
}

/// `coati merge`: shard results into one results file and one JUnit file.
pub fn merge(args: &MergeArgs) -> Result<Outcome> {
    if let Some(first) = args.inputs.first()
        && coati_validate::robust::RobustShard::is_shard(&files::read_text(first)?)
    {
        return super::robust::merge(args);
    }
    let mut parts = Vec::new();
    for path in &args.inputs {
        let source = path.display().to_string();
        let r = Results::parse(&files::read_text(path)?, &source).map_err(|e| anyhow!("{e}"))?;
        parts.push((source, r));
    }
    let merged = regress::merge(&parts).map_err(|e| anyhow!(e))?;
    files::write_atomic(&args.results, merged.to_json().as_bytes())?;
    if let Some(j) = &args.junit {
        files::write_atomic(j, regress::junit(&merged, !args.no_timings).as_bytes())?;
    }
    print!("{}", summary_text(&merged));
    println!("merged {} runs into {}", merged.runs.len(), args.results.display());
    Ok(if merged.failed() { Outcome::Violation } else { Outcome::Clean })
}
