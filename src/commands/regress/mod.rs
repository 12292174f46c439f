//! `coati regress`, `coati merge` and `coati trend`: the nightly comparison of a suite of
//! runs with the committed baselines, sharded over machines if wanted; the recordings of
//! what regressed; the Markdown summary; the history of the nights.
//!
//! Everything that can be wrong with the inputs (suite, scenarios, options, baselines and
//! their plans) is checked before the first run, so a bad suite fails in a second with exit
//! 2. Baselines (reports and plans) are only ever written by `--bless`, all or none.

mod merge;
mod prepared;
mod record;
mod text;

pub use merge::{merge, trend};

use super::{Interrupted, Outcome};
use crate::cli::RegressArgs;
use crate::files;
use crate::interrupt;
use crate::progress::Progress;
use anyhow::{Result, anyhow, bail};
use coati_model::Scenario;
use coati_pipeline::Inputs;
use coati_pipeline::robust::{self, Batch};
use coati_validate::regress::{self, Results, RunResult};
use coati_validate::report::digest;
use coati_validate::suite::{self, Shard, SuiteRun};
use prepared::Prepared;
use record::Recordings;
use std::collections::BTreeMap;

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
    let chosen = runs
        .into_iter()
        .filter(|r| shard.is_none_or(|s| s.contains(r.index)) && (args.only.is_empty() || args.only.contains(&r.id)));
    let (scenarios, prepared) = prepared::prepare(chosen, args, &source)?;
    prepared::check_outputs(args)?;

    // The runs, in parallel; results keep suite order. A signal stops the runs under way
    // at their next check (a recording being written is removed), starts no other, and
    // writes no results, JUnit file, summary or baseline.
    eprintln!("regress: running {} runs on {} threads", prepared.len(), rayon::current_num_threads());
    let progress = Progress::new(prepared.len());
    let outcomes: Vec<Option<Result<Done>>> = coati_pipeline::batch(&prepared, &interrupt::control(), |p| {
        let r = execute_one(p, &scenarios[p.scenario], args);
        progress.done(&p.run.id, r.as_ref().map(|x| text::status_name(x.result.status)).unwrap_or("error"));
        r
    });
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
    write_outputs(&results, &recordings, &prepared, args)?;

    if args.bless {
        return bless(&prepared, &results, &plans, args);
    }
    Ok(if results.failed() { Outcome::Violation } else { Outcome::Clean })
}

/// Writes each run's report (and robust report), the results, the JUnit file and the
/// Markdown summary, and prints the summary.
fn write_outputs(
    results: &Results,
    recordings: &BTreeMap<String, Recordings>,
    prepared: &[Prepared],
    args: &RegressArgs,
) -> Result<()> {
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
    let extras = text::extras(results, recordings, &runs, &commands);
    if let Some(path) = &args.summary {
        let md = coati_validate::summary::markdown("coati regress", results, &extras);
        files::write_atomic(path, md.as_bytes())?;
    }
    print!("{}", text::summary_text(results, recordings));
    println!("results written to {}", results_path.display());
    if let Some(path) = &args.summary {
        println!("summary written to {}", path.display());
    }
    Ok(())
}

/// Writes every baseline, its plan and its robust report under their temporary names, and
/// renames them into place only when all are written, so a failure or an interrupt leaves
/// the old set whole.
fn bless(prepared: &[Prepared], results: &Results, plans: &[String], args: &RegressArgs) -> Result<Outcome> {
    files::ensure_dir(&args.baseline)?;
    let mut staged = Vec::with_capacity(2 * prepared.len());
    for ((p, r), plan) in prepared.iter().zip(&results.runs).zip(plans) {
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
    Ok(Outcome::Clean)
}

fn zero_timing(mut r: RunResult) -> RunResult {
    r.report = r.report.without_timing();
    r
}

fn execute_one(p: &Prepared, scenario: &Scenario, args: &RegressArgs) -> Result<Done> {
    let control = interrupt::control();
    let (plan, json, report) = match (&p.request, &p.given_plan) {
        (Some(request), _) => {
            let (planned, executed) = coati_pipeline::plan_and_execute(scenario, request, &p.sim, &control)
                .map_err(|e| anyhow!("run {}: {e}", p.run.id))?;
            (planned.plan, planned.json, executed.report)
        }
        // A plan file: executed as `coati sim` executes it (its digest is the file's).
        (None, Some((plan, bytes))) => {
            let executed = coati_pipeline::execute(scenario, plan, bytes, &p.sim, &mut [], 0.0, &control)
                .map_err(|e| anyhow!("run {}: {e}", p.run.id))?;
            (plan.clone(), plan.to_json(), executed.report)
        }
        (None, None) => bail!("run {}: neither a planner nor a plan file", p.run.id),
    };
    files::write_atomic(&args.out.join(format!("{}.plan.json", p.run.id)), json.as_bytes())?;
    let mut findings = match &p.baseline {
        Some(b) => regress::compare(b, &report, regress::Strictness { tolerance: args.tolerance, exact: args.exact }),
        None => Vec::new(),
    };
    let robust = match p.run.trials {
        Some(trials) => {
            let inputs =
                Inputs { scenario, plan: &plan, plan_bytes: json.as_bytes(), sim: &p.sim, noise: &p.run.options.noise };
            // Any share of contacts is allowed: the regression compares shares.
            let batch = Batch { seed: p.run.seed, trials, max_risk: 1.0 };
            let r = robust::report(inputs, batch, &control).map_err(|e| anyhow!("run {}: {e}", p.run.id))?;
            if let Some(b) = &p.robust_baseline {
                findings.extend(coati_validate::robust::compare(b, &r));
                findings.sort_by_key(|f| f.kind);
            }
            Some(r)
        }
        None => None,
    };
    let status = coati_validate::finding::status(&findings);
    let recordings = record::record(p, scenario, &plan, json.as_bytes(), &report, &findings, args)?;
    let result = RunResult { index: p.run.index, id: p.run.id.clone(), status, findings, report, robust };
    Ok(Done { result, plan_json: json, recordings })
}
