//! `coati sim`: execute a plan from anywhere, print what happened, write the report.

use super::Outcome;
use crate::cli::{SimArgs, SimOpts};
use crate::files;
use crate::table::fixed;
use anyhow::{Result, anyhow};
use coati_planner::{Plan, Scenario};
use coati_sim::{Observer, SimOptions, Summary, TraceCollector};
use coati_validate::Report;
use coati_validate::report::TimingMs;
use std::time::Instant;

/// The simulator's options from the command line, checked.
pub fn sim_options(o: &SimOpts) -> Result<SimOptions> {
    let opts = SimOptions {
        substeps: o.substeps,
        max_steps: o.max_steps,
        arrival_tolerance: o.arrival_tolerance,
        ..SimOptions::default()
    };
    opts.validate().map_err(|e| anyhow!("{}", e.to_string().replace("simulation option ", "--").replace('_', "-")))?;
    Ok(opts)
}

/// Executes `plan` with `observers` and builds its report. `plan_ms` is the planning time.
pub fn execute(
    scenario: &Scenario,
    plan: &Plan,
    plan_bytes: &[u8],
    opts: &SimOptions,
    observers: &mut [&mut dyn Observer],
    plan_ms: f64,
) -> Result<(Summary, Report)> {
    let started = Instant::now();
    let summary = coati_sim::simulate(scenario, plan, opts, observers).map_err(|e| anyhow!("{e}"))?;
    let sim_ms = started.elapsed().as_secs_f64() * 1e3;
    let report = Report::build(scenario, plan, plan_bytes, &summary, TimingMs { plan: plan_ms, sim: sim_ms });
    Ok((summary, report))
}

pub fn run(args: &SimArgs) -> Result<Outcome> {
    let scenario = files::load_scenario(&args.scenario)?;
    let plan = files::load_plan(&args.plan, &scenario)?;
    let bytes = files::read_text(&args.plan)?.into_bytes();
    let opts = sim_options(&args.sim)?;
    let mut collector = TraceCollector::new();
    let mut observers: Vec<&mut dyn Observer> = Vec::new();
    if args.trace.is_some() {
        observers.push(&mut collector);
    }
    let (_, report) = execute(&scenario, &plan, &bytes, &opts, &mut observers, 0.0)?;
    print!("{}", robot_table(&report));
    if let Some(path) = &args.report {
        files::write_atomic(path, report.to_json().as_bytes())?;
        println!("report written to {}", path.display());
    }
    if let Some(path) = &args.trace {
        let json = serde_json::to_string(&collector.into_trace()).map_err(|e| anyhow!("trace: {e}"))?;
        files::write_atomic(path, json.as_bytes())?;
        println!("trace written to {}", path.display());
    }
    Ok(if report.verdict.clean() { Outcome::Clean } else { Outcome::Violation })
}

/// Per robot: arrival, lengths, contacts, minimum clearances; then the totals, the
/// verdict and any flags on the plan's timing.
pub fn robot_table(r: &Report) -> String {
    let opt = |x: Option<f64>| x.map(|v| fixed(v, 3)).unwrap_or_else(|| "-".into());
    let mut out = format!(
        "{} · {} (seed {}): {} steps simulated\n{:<8} {:>8} {:>9} {:>10} {:>6} {:>6} {:>6} {:>6} {:>8} {:>8} {:>8}\n",
        r.scenario,
        r.planner,
        r.seed.map(|s| s.to_string()).unwrap_or_else(|| "-".into()),
        r.steps_simulated,
        "robot",
        "arrival",
        "planned",
        "travelled",
        "c:rob",
        "c:stat",
        "c:dyn",
        "c:wall",
        "min:rob",
        "min:stat",
        "min:dyn"
    );
    for rr in &r.robots {
        out.push_str(&format!(
            "{:<8} {:>8} {:>9} {:>10} {:>6} {:>6} {:>6} {:>6} {:>8} {:>8} {:>8}\n",
            rr.id,
            rr.arrival_step.map(|s| s.to_string()).unwrap_or_else(|| "never".into()),
            fixed(rr.planned_length, 3),
            fixed(rr.travelled_length, 3),
            rr.contacts.robot_robot,
            rr.contacts.robot_static,
            rr.contacts.robot_dynamic,
            rr.contacts.robot_wall,
            opt(rr.min_clearance.robot_robot),
            opt(rr.min_clearance.robot_static),
            opt(rr.min_clearance.robot_dynamic),
        ));
    }
    let c = r.contacts;
    out.push_str(&format!(
        "{:<8} {:>8} {:>9} {:>10} {:>6} {:>6} {:>6} {:>6} {:>8} {:>8} {:>8}\n",
        "total",
        r.totals.arrival_steps,
        fixed(r.totals.planned_length, 3),
        fixed(r.totals.travelled_length, 3),
        c.robot_robot,
        c.robot_static,
        c.robot_dynamic,
        c.robot_wall,
        opt(r.min_clearance.robot_robot),
        opt(r.min_clearance.robot_static),
        opt(r.min_clearance.robot_dynamic),
    ));
    out.push_str(&format!("verdict: {}\n", verdict_text(&r.verdict)));
    for rr in &r.robots {
        for f in &rr.flags {
            out.push_str(&format!("flag: {}: the plan's times ask too much: {f}\n", rr.id));
        }
    }
    out
}

pub fn verdict_text(v: &coati_validate::Verdict) -> String {
    let yes = |b: bool| if b { "yes" } else { "NO" };
    format!(
        "{} (collision-free {}, margins kept {}, all arrived {})",
        if v.clean() { "clean" } else { "VIOLATION" },
        yes(v.collision_free),
        yes(v.margins_ok),
        yes(v.all_arrived)
    )
}
