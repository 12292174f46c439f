//! `coati robust`: execute one plan many times under delays and noise, and say how likely
//! a contact is (`coati-robust/1`); with `--shard`, one slice of the trials for `coati merge`.
//!
//! The scenario, the plan check, the reference trajectories and the dependency graph are
//! built once ([`Execution`]); each trial keeps only its [`TrialOutcome`]. Trials run in
//! parallel and are collected by index, so the report does not depend on the threads.

use super::sim::execute_trial;
use super::{Outcome, Written};
use crate::cli::{MergeArgs, RobustArgs};
use crate::files;
use crate::interrupt;
use crate::table::fixed;
use anyhow::{Result, anyhow, bail};
use coati_record::{Destination, Recorder};
use coati_sim::{Execution, Kind, Trial};
use coati_validate::report::digest;
use coati_validate::robust::{
    IdealRun, Quantiles, RobustHeader, RobustReport, RobustShard, SHARD_FORMAT, Share, TrialOutcome,
    merge as merge_shards,
};
use coati_validate::suite::Shard;
use rayon::prelude::*;

pub fn run(args: &RobustArgs) -> Result<Outcome> {
    if args.trials == 0 {
        bail!("--trials: must be at least 1, got 0");
    }
    if !(args.max_risk.is_finite() && (0.0..=1.0).contains(&args.max_risk)) {
        bail!("--max-risk: must be a share of trials between 0 and 1, got {}", args.max_risk);
    }
    let shard = args.shard.as_deref().map(Shard::parse).transpose().map_err(|e| anyhow!(e))?;
    let scenario = files::load_scenario(&args.scenario)?;
    let plan = files::load_plan(&args.plan, &scenario)?;
    let bytes = files::read_text(&args.plan)?.into_bytes();
    let written = Written::default();
    let doing = format!("executing {}", args.plan.display());
    let exec = Execution::new(&scenario, &plan, &args.sim, &args.noise).map_err(|e| written.sim_error(e, &doing))?;
    if !args.noise.any() {
        eprintln!("robust: no noise option is on, so every trial is the ideal run (see --delay, --actuation-noise)");
    }
    let ideal = exec.run_ideal(&mut [], &interrupt::control()).map_err(|e| written.sim_error(e, &doing))?;
    let mut header = RobustHeader::new(&scenario, &plan, digest(&bytes), &args.sim);
    header.noise = args.noise;
    header.seed = args.seed;
    header.trials = args.trials;
    header.max_risk = args.max_risk;
    header.ideal = IdealRun::new(&ideal);

    let indices: Vec<u64> = (0..args.trials).filter(|&k| shard.is_none_or(|s| s.contains(k as usize))).collect();
    eprintln!(
        "robust: {} trials of {} ({} robots, policy {}) on {} threads",
        indices.len(),
        args.plan.display(),
        scenario.robots.len(),
        args.sim.policy,
        rayon::current_num_threads()
    );
    let results: Vec<Result<TrialOutcome, coati_sim::SimError>> = indices
        .par_iter()
        .map(|&k| {
            let s = exec.run(Trial { seed: args.seed, index: k }, &mut [], &interrupt::control())?;
            Ok(TrialOutcome::new(k, &s))
        })
        .collect();
    let mut outcomes = Vec::with_capacity(results.len());
    for r in results {
        outcomes.push(r.map_err(|e| written.sim_error(e, &doing))?);
    }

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
        let (_, trial_report) = execute_trial(
            &scenario,
            &plan,
            &bytes,
            &args.sim,
            &args.noise,
            Some(trial),
            &mut [&mut recorder],
            &interrupt::control(),
        )
        .map_err(|e| written.sim_error(e, "recording the worst trial"))?;
        recorder.close(&trial_report)?;
        println!("recording of the worst trial ({}) written to {}", worst.index, path.display());
    }
    Ok(if report.passed { Outcome::Clean } else { Outcome::Violation })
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
    format!("{:>6.2}%  [{:.2}%, {:.2}%]  ({} trials)", s.share * 100.0, s.low * 100.0, s.high * 100.0, s.count)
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
            "worst trial: {} (min clearance {}, {} contacts); repeat it with coati sim --trial {} --seed {}\n",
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
