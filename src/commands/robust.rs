//! `coati robust`: execute one plan many times under delays and noise, and say how likely
//! a contact is (`coati-robust/1`); with `--shard`, one slice of the trials for `coati merge`.
//!
//! The scenario, the plan check, the reference trajectories and the dependency graph are
//! built once ([`Execution`]); each trial keeps only its [`TrialOutcome`]. Trials run in
//! parallel and are collected by index, so the report does not depend on the threads.

use super::{Outcome, Written};
use crate::cli::{MergeArgs, RobustArgs};
use crate::files;
use crate::interrupt;
use crate::shell::{flags, sh};
use crate::table::fixed;
use anyhow::{Result, anyhow, bail};
use coati_model::{Kind, NoiseOptions, SimOptions, Trial};
use coati_pipeline::robust::{self, Batch};
use coati_pipeline::{Inputs, execute_trial};
use coati_record::{Destination, Recorder};
use coati_sim::{Execution, SimError};
use coati_validate::robust::{Quantiles, RobustReport, RobustShard, SHARD_FORMAT, Share, merge as merge_shards};
use coati_validate::suite::Shard;

pub fn run(args: &RobustArgs) -> Result<Outcome> {
    let shard = args.shard.as_deref().map(Shard::parse).transpose().map_err(|e| anyhow!(e))?;
    let scenario = files::load_scenario(&args.scenario)?;
    let (plan, bytes) = files::load_plan_file(&args.input, &scenario)?;
    let args = &RobustArgs { noise: files::with_delay_from(&args.noise)?, ..args.clone() };
    let written = Written::default();
    let doing = format!("executing {}", args.input.plan.display());
    let exec = Execution::new(&scenario, &plan, &args.sim, &args.noise).map_err(|e| written.sim_error(e, &doing))?;
    if !args.noise.any() {
        eprintln!("robust: no noise option is on, so every trial is the ideal run (see --delay, --actuation-noise)");
    }
    let batch = Batch { seed: args.seed, trials: args.trials, max_risk: args.max_risk };
    let control = interrupt::control();
    let header = robust::header(&exec, &plan, &bytes, batch, &control).map_err(|e| written.sim_error(e, &doing))?;
    let indices: Vec<u64> = (0..args.trials).filter(|&k| shard.is_none_or(|s| s.contains(k as usize))).collect();
    eprintln!(
        "robust: {} trials of {} ({} robots, policy {}) on {} threads",
        indices.len(),
        args.input.plan.display(),
        scenario.robots.len(),
        args.sim.policy,
        rayon::current_num_threads()
    );
    let outcomes = robust::trials(&exec, args.seed, &indices, &control).map_err(|e| written.sim_error(e, &doing))?;

    if let Some(shard) = shard {
        let path = args.results.as_ref().expect("clap: --shard requires --results");
        let file = RobustShard { format: SHARD_FORMAT.into(), shard: shard.to_string(), header, outcomes };
        files::write_atomic(path, file.to_json().as_bytes())?;
        println!(
            "shard {shard}: {} of {} trials written to {}; combine the shards with coati merge",
            file.outcomes.len(),
            args.trials,
            path.display()
        );
        return Ok(Outcome::Clean);
    }

    let report = RobustReport::summarise(header, &outcomes);
    print!("{}", robust_table(&report));
    if let Some(w) = &report.worst_trial {
        println!("the worst trial alone: {}", repeat_command(args, w.index));
    }
    let mut written = written;
    if let Some(path) = &args.report {
        files::write_atomic(path, report.to_json().as_bytes())?;
        written.add(path);
        println!("report written to {}", path.display());
    }
    if let (Some(path), Some(worst)) = (&args.rrd_worst, &report.worst_trial) {
        written.check("recording the worst trial")?;
        let mut recorder = Recorder::new(Destination::File(path.clone()), &scenario, &plan)?;
        let trial = Trial { seed: args.seed, index: worst.index };
        let inputs =
            Inputs { scenario: &scenario, plan: &plan, plan_bytes: &bytes, sim: &args.sim, noise: &args.noise };
        let worst_run = execute_trial(inputs, Some(trial), &mut [&mut recorder], &control)
            .map_err(|e| written.sim_error(e, "recording the worst trial"))?;
        recorder.close(&worst_run.report)?;
        println!("recording of the worst trial ({}) written to {}", worst.index, path.display());
    }
    if let Some(dir) = &args.plot {
        written.check("drawing the figure")?;
        let inputs =
            Inputs { scenario: &scenario, plan: &plan, plan_bytes: &bytes, sim: &args.sim, noise: &args.noise };
        let path = plot(args, inputs, batch, &report, dir).map_err(|e| match e.downcast::<SimError>() {
            Ok(e) => written.sim_error(e, "running the trials of the figure"),
            Err(e) => e,
        })?;
        println!("figure written to {}", path.display());
    }
    Ok(if report.passed { Outcome::Clean } else { Outcome::Violation })
}

/// The figure of `--plot`: the share of trials with a contact against the delay
/// probability, under both policies ([`robust::delay_sweep`]).
fn plot(
    args: &RobustArgs,
    inputs: Inputs,
    batch: Batch,
    report: &RobustReport,
    dir: &std::path::Path,
) -> Result<std::path::PathBuf> {
    let delay = args.noise.delay.expect("clap: --plot requires --delay");
    let series = robust::delay_sweep(inputs, delay, batch, report, &interrupt::control())?;
    let named: Vec<(&str, Vec<(f64, Share)>)> = series.into_iter().map(|(p, points)| (p.name(), points)).collect();
    let title = format!(
        "{} · {}: contact in {} trials, stops of {}-{} steps",
        report.header.scenario, report.header.planner, args.trials, delay.min, delay.max
    );
    let svg = crate::plot::risk_vs_delay(&title, &named)?;
    files::ensure_dir(dir)?;
    let path = dir.join(format!("{}-{}-risk-vs-delay.svg", report.header.scenario, report.header.planner));
    files::write_atomic(&path, svg.as_bytes())?;
    Ok(path)
}

/// `coati merge` of `coati robust --shard` files: the report of the whole batch.
pub fn merge(args: &MergeArgs) -> Result<Outcome> {
    if args.junit.is_some() {
        bail!("--junit: the shards of coati robust have no JUnit form; leave the option out");
    }
    let mut parts = Vec::new();
    for path in &args.inputs {
        let source = path.display().to_string();
        let shard = RobustShard::parse(&files::read_text(path)?, &source).map_err(|e| anyhow!("{e}"))?;
        parts.push((source, shard));
    }
    let report = merge_shards(&parts).map_err(|e| anyhow!("{e}"))?;
    files::write_atomic(&args.results, report.to_json().as_bytes())?;
    print!("{}", robust_table(&report));
    println!("merged {} shards ({} trials) into {}", parts.len(), report.header.trials, args.results.display());
    Ok(if report.passed { Outcome::Clean } else { Outcome::Violation })
}

fn share(s: &Share) -> String {
    let trials = if s.count == 1 { "trial" } else { "trials" };
    format!("{:>6.2}%  [{:.2}%, {:.2}%]  ({} {trials})", s.share * 100.0, s.low * 100.0, s.high * 100.0, s.count)
}

fn quantiles(q: &Quantiles, d: usize) -> String {
    let f = |x: Option<f64>| x.map(|v| fixed(v, d)).unwrap_or_else(|| "-".into());
    format!("{:>9} {:>9} {:>9} {:>9} {:>9}", f(q.p01), f(q.p05), f(q.p50), f(q.p95), f(q.max))
}

/// The terminal table: the shares with their intervals, per robot and the worst pairs, the
/// quantiles, the worst trial and the verdict.
pub fn robust_table(r: &RobustReport) -> String {
    let h = &r.header;
    let mut out = format!(
        "{} · {} · policy {} · {} trials (seed {})\n",
        h.scenario, h.planner, h.options.policy, h.trials, h.seed
    );
    if let (Some(file), Some(d)) = (&h.noise.delay_from, &h.lorr_delay) {
        out.push_str(&format!("LoRR delays from {file}: {}\n", d.describe()));
    }
    let ideal_contacts = h.ideal.contacts.total();
    out.push_str(&format!(
        "ideal run: {} contacts, makespan {}, min clearance {}\n",
        ideal_contacts,
        h.ideal.makespan.map(|m| m.to_string()).unwrap_or_else(|| "- (not all arrived)".into()),
        h.ideal.min_clearance.map(|c| fixed(c, 3)).unwrap_or_else(|| "-".into())
    ));
    out.push_str(&format!("{:<22} {}\n", "any contact", share(&r.contact)));
    for k in Kind::ALL {
        out.push_str(&format!("{:<22} {}\n", k.label(), share(&r.contact_by_kind[k])));
    }
    out.push_str(&format!("{:<22} {}\n", "every robot arrived", share(&r.all_arrived)));
    let touched: Vec<_> = r.robots.iter().filter(|x| x.contact.count > 0).collect();
    if !touched.is_empty() {
        out.push_str("robots in a contact:\n");
        for x in touched {
            out.push_str(&format!("  {:<20} {}\n", x.id, share(&x.contact)));
        }
    }
    if !r.worst_pairs.is_empty() {
        out.push_str("worst robot pairs:\n");
        for p in &r.worst_pairs {
            out.push_str(&format!("  {:<20} {}\n", format!("{}–{}", p.a, p.b), share(&p.contact)));
        }
    }
    out.push_str(&format!("{:<22} {:>9} {:>9} {:>9} {:>9} {:>9}\n", "quantiles", "1%", "5%", "50%", "95%", "max"));
    out.push_str(&format!("{:<22} {}\n", "min clearance", quantiles(&r.min_clearance, 3)));
    out.push_str(&format!("{:<22} {}\n", "makespan (arrived)", quantiles(&r.makespan, 0)));
    out.push_str(&format!("{:<22} {}\n", "steps below d_safe", quantiles(&r.steps_below_d_safe, 0)));
    out.push_str(&format!("{:<22} {}\n", "tracking error", quantiles(&r.max_tracking_error, 3)));
    if let Some(w) = &r.worst_trial {
        out.push_str(&format!(
            "worst trial: {} (min clearance {}, {} contacts); coati sim --trial {} --seed {} with the same plan and options repeats it\n",
            w.index,
            w.min_clearance.map(|c| fixed(c, 3)).unwrap_or_else(|| "-".into()),
            w.contacts.total(),
            w.index,
            h.seed
        ));
    }
    out.push_str(&format!(
        "verdict: {} (share with a contact {:.2}% {} max risk {:.2}%)\n",
        if r.passed { "pass" } else { "FAIL" },
        r.contact.share * 100.0,
        if r.passed { "<=" } else { ">" },
        h.max_risk * 100.0
    ));
    out
}

/// The `coati sim` command that executes trial `k` of this batch alone, with every option
/// of the batch that is off its default.
fn repeat_command(args: &RobustArgs, k: u64) -> String {
    let mut cmd = format!(
        "coati sim {} --plan {}",
        sh(&args.scenario.display().to_string()),
        sh(&args.input.plan.display().to_string())
    );
    if let Some(f) = args.input.plan_format {
        cmd.push_str(&format!(" --plan-format {}", f.name()));
    }
    if args.input.step_time != 1.0 {
        cmd.push_str(&format!(" --step-time {}", args.input.step_time));
    }
    if args.input.lorr_paths != coati_model::lorr::LorrPaths::Actual {
        cmd.push_str(&format!(" --lorr-paths {}", args.input.lorr_paths.name()));
    }
    cmd.push_str(&flags(&coati_validate::suite::changed_keys(&args.sim, &SimOptions::default())));
    cmd.push_str(&flags(&coati_validate::suite::changed_keys(&args.noise, &NoiseOptions::default())));
    cmd.push_str(&format!(" --trial {k} --seed {}", args.seed));
    cmd
}
