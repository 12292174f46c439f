//! `coati sim`: execute a plan from anywhere, print what happened, write the report.

use super::Outcome;
use super::Written;
use crate::cli::{RecordOpts, SimArgs};
use crate::files;
use crate::interrupt;
use crate::table::fixed;
use anyhow::{Result, anyhow};
use coati_model::mapf::Motion;
use coati_model::plan::run_id;
use coati_model::trace::TraceCollector;
use coati_model::{Kind, Observer, Plan, Scenario, Trial};
use coati_pipeline::{Inputs, execute_trial};
use coati_record::{Destination, Recorder};
use coati_validate::Report;
use coati_validate::mapf::MapfFacts;
use std::path::{Path, PathBuf};

/// Where the options send the recording of one plan, whose default file is `default`:
/// `None` for `--no-rrd`. A `--rrd` directory (existing, or ending in a slash) takes the
/// default file name; directories are created, explicit files' parents are not.
pub fn destination(o: &RecordOpts, default: PathBuf) -> Result<Option<Destination>> {
    if let Some(addr) = &o.connect {
        return Ok(Some(Destination::Viewer(addr.clone())));
    }
    if o.no_rrd {
        return Ok(None);
    }
    let path = match &o.rrd {
        Some(p) if rrd_is_dir(p) => {
            files::ensure_dir(p)?;
            p.join(default.file_name().unwrap_or_default())
        }
        Some(p) => p.clone(),
        None => {
            if let Some(dir) = default.parent().filter(|d| !d.as_os_str().is_empty()) {
                files::ensure_dir(dir)?;
            }
            default
        }
    };
    Ok(Some(Destination::File(path)))
}

/// `--rrd` names a directory: an existing one, or a path ending in a separator.
pub fn rrd_is_dir(p: &Path) -> bool {
    let s = p.as_os_str().to_string_lossy();
    p.is_dir() || s.ends_with('/') || s.ends_with(std::path::MAIN_SEPARATOR)
}

/// `coati sim`'s default recording: beside the report (`X.report.json` or `X.json` gives
/// `X.rrd`), else `recordings/<scenario>-<planner>-s<seed>.rrd`.
fn default_recording(report: Option<&Path>, scenario: &Scenario, plan: &Plan) -> PathBuf {
    match report {
        Some(r) => {
            let name = r.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
            let stem = name.strip_suffix(".json").unwrap_or(&name);
            let stem = stem.strip_suffix(".report").unwrap_or(stem);
            r.with_file_name(format!("{stem}.rrd"))
        }
        None => {
            Path::new("recordings").join(format!("{}.rrd", run_id(&scenario.name, plan.planner.as_deref(), plan.seed)))
        }
    }
}

pub fn run(args: &SimArgs) -> Result<Outcome> {
    let scenario = files::load_scenario(&args.scenario)?;
    let (plan, bytes) = files::load_plan_file(&args.input, &scenario)?;
    let args = &SimArgs { noise: files::with_delay_from(&args.noise)?, ..args.clone() };
    let opts = args.sim;
    let default_rrd = default_recording(args.report.as_deref(), &scenario, &plan);
    let mut recorder = match destination(&args.record, default_rrd)? {
        Some(d) => Some(Recorder::new(d, &scenario, &plan)?),
        None => None,
    };
    let mut collector = TraceCollector::new();
    let mut observers: Vec<&mut dyn Observer> = Vec::new();
    if args.trace.is_some() {
        observers.push(&mut collector);
    }
    if let Some(r) = recorder.as_mut() {
        observers.push(r);
    }
    let mut written = Written::default();
    eprintln!("sim: executing {} ({} robots)", args.input.plan.display(), scenario.robots.len());
    let doing = format!("executing {}", args.input.plan.display());
    let trial =
        (args.trial.is_some() || args.noise.any()).then(|| Trial { seed: args.seed, index: args.trial.unwrap_or(0) });
    let inputs = Inputs { scenario: &scenario, plan: &plan, plan_bytes: &bytes, sim: &opts, noise: &args.noise };
    let report = execute_trial(inputs, trial, &mut observers, &interrupt::control())
        .map_err(|e| written.sim_error(e, &doing))?
        .report;
    print!("{}", robot_table(&report));
    if let Some(m) = &report.mapf {
        print!("{}", mapf_text(m, &report));
    }
    if let Some(l) = &report.lorr {
        print!("{}", lorr_text(l));
    }
    if let Some(path) = &args.report {
        files::write_atomic(path, report.to_json().as_bytes())?;
        written.add(path);
        println!("report written to {}", path.display());
    }
    if let Some(path) = &args.trace {
        written.check("writing the trace")?;
        let json = serde_json::to_string(&collector.into_trace()).map_err(|e| anyhow!("trace: {e}"))?;
        files::write_atomic(path, json.as_bytes())?;
        written.add(path);
        println!("trace written to {}", path.display());
    }
    if let Some(r) = recorder {
        written.check("writing the recording")?;
        let done = r.destination().done_text();
        r.close(&report)?;
        println!("{done}");
    }
    Ok(if report.verdict.clean() { Outcome::Clean } else { Outcome::Violation })
}

/// The most robots `robot_table` lists all of.
const ROBOT_ROWS: usize = 40;

/// Per robot: arrival, lengths, contacts, minimum clearances, steps below `d_safe` and the
/// largest tracking error; then the totals, the verdict and any flags on the plan's timing.
pub fn robot_table(r: &Report) -> String {
    let mut out = format!(
        "{} · {} (seed {}): {} steps simulated\n{:<8} {:>8} {:>9} {:>10} {:>6} {:>6} {:>6} {:>6} {:>8} {:>8} {:>8} {:>7} {:>6}\n",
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
        "min:dyn",
        "<d_safe",
        "track"
    );
    // A large team lists only the robots with something to say: a contact, a step below
    // d_safe, or no arrival.
    let many = r.robots.len() > ROBOT_ROWS;
    let noteworthy =
        |rr: &&coati_validate::report::RobotReport| !rr.arrived || rr.contacts.total() > 0 || rr.steps_below_d_safe > 0;
    let listed: Vec<_> = r.robots.iter().filter(|rr| !many || noteworthy(rr)).collect();
    for rr in &listed {
        let arrival = rr.arrival_step.map(|s| s.to_string()).unwrap_or_else(|| "never".into());
        let lengths = (rr.planned_length, rr.travelled_length);
        out.push_str(&row(
            &rr.id,
            &arrival,
            lengths,
            &rr.contacts,
            &rr.min_clearance,
            rr.steps_below_d_safe,
            rr.max_tracking_error,
        ));
    }
    if many {
        out.push_str(&format!(
            "({} of {} robots listed: those with a contact, a step below d_safe or no arrival; the report has every robot)\n",
            listed.len(),
            r.robots.len()
        ));
    }
    let t = &r.totals;
    let lengths = (t.planned_length, t.travelled_length);
    let arrivals = t.arrival_steps.to_string();
    out.push_str(&row(
        "total",
        &arrivals,
        lengths,
        &r.contacts,
        &r.min_clearance,
        t.steps_below_d_safe,
        r.max_tracking_error,
    ));
    out.push_str(&heading_line(r));
    out.push_str(&format!("verdict: {}\n", verdict_text(&r.verdict)));
    if !r.verdict.all_arrived {
        let missing: Vec<&str> = r.robots.iter().filter(|x| !x.arrived).map(|x| x.id.as_str()).collect();
        out.push_str(&format!(
            "step limit {} reached: {} never arrived; raise --max-steps if they only needed longer\n",
            r.steps_simulated,
            missing.join(", ")
        ));
    }
    for rr in &r.robots {
        for f in &rr.flags {
            out.push_str(&format!("flag: {}: the plan's times ask too much: {f}\n", rr.id));
        }
    }
    out
}

/// The largest heading error of each differential robot (of a large team, the largest of
/// all), or nothing when every robot is omni.
fn heading_line(r: &Report) -> String {
    let errors: Vec<(&str, f64)> =
        r.robots.iter().filter_map(|rr| rr.max_heading_error.map(|e| (rr.id.as_str(), e))).collect();
    if errors.is_empty() {
        return String::new();
    }
    let listed = if let (true, Some(e)) = (errors.len() > ROBOT_ROWS, r.max_heading_error) {
        format!("{e:.3} over {} differential robots (the report has each robot's)", errors.len())
    } else {
        errors.iter().map(|(id, e)| format!("{id} {e:.3}")).collect::<Vec<_>>().join(", ")
    };
    format!("largest heading error (rad): {listed}\n")
}

/// One line of [`robot_table`]: a robot's, or the totals.
fn row(
    id: &str,
    arrival: &str,
    (planned, travelled): (f64, f64),
    contacts: &coati_validate::report::Contacts,
    clearance: &coati_validate::report::MinClearance,
    below: u64,
    tracking: f64,
) -> String {
    let opt = |x: Option<f64>| x.map(|v| fixed(v, 3)).unwrap_or_else(|| "-".into());
    format!(
        "{:<8} {:>8} {:>9} {:>10} {:>6} {:>6} {:>6} {:>6} {:>8} {:>8} {:>8} {:>7} {:>6}\n",
        id,
        arrival,
        fixed(planned, 3),
        fixed(travelled, 3),
        contacts[Kind::Robot],
        contacts[Kind::Static],
        contacts[Kind::Dynamic],
        contacts[Kind::Wall],
        opt(clearance[Kind::Robot]),
        opt(clearance[Kind::Static]),
        opt(clearance[Kind::Dynamic]),
        below,
        fixed(tracking, 3),
    )
}

/// A grid plan read as MAPF: validity with its first findings, sum of costs and makespan,
/// and the classes of motion behind the robot-robot contacts.
pub fn mapf_text(m: &MapfFacts, r: &Report) -> String {
    let mut out = format!(
        "as MAPF ({} steps per solver step): sum of costs {}, makespan {}, ",
        fixed(m.step_time, 3),
        m.sum_of_costs,
        m.makespan
    );
    if m.valid {
        out.push_str("valid (no vertex or swap conflict, no jump, no blocked cell)\n");
    } else {
        let counts: Vec<String> = m.counts.iter().map(|(k, n)| format!("{n} {k}")).collect();
        out.push_str(&format!("INVALID: {}\n", counts.join(", ")));
        for f in m.findings.iter().take(10) {
            out.push_str(&format!("  {} ({})\n", f.text, f.robots.join(", ")));
        }
        let total: usize = m.counts.values().sum();
        if total > 10 {
            let listed = if m.findings.len() < total {
                format!("the report lists the first {}", m.findings.len())
            } else {
                "the report lists them all".to_string()
            };
            out.push_str(&format!("  … and {} more ({listed})\n", total - 10));
        }
    }
    let mut by_motion = std::collections::BTreeMap::<&str, usize>::new();
    for e in r.contact_episodes.iter().filter(|e| e.kind == Kind::Robot) {
        *by_motion.entry(e.motion.as_deref().unwrap_or("not classified")).or_default() += 1;
    }
    for (motion, n) in by_motion {
        let why = Motion::ALL.iter().find(|m| m.as_str() == motion).map(|m| m.assumption()).unwrap_or("");
        out.push_str(&format!("robot-robot contacts while {motion}: {n}"));
        out.push_str(&if why.is_empty() { "\n".to_string() } else { format!(" (assumption broken: {why})\n") });
    }
    out
}

pub fn verdict_text(v: &coati_validate::Verdict) -> String {
    let yes = |b: bool| if b { "yes" } else { "NO" };
    let arrivals = if v.arrivals_judged {
        format!("all arrived {}", yes(v.all_arrived))
    } else {
        "arrivals not judged: a lifelong run".to_string()
    };
    format!(
        "{} (collision-free {}, margins kept {}, {arrivals})",
        if v.clean() { "clean" } else { "VIOLATION" },
        yes(v.collision_free),
        yes(v.margins_ok),
    )
}

/// The kit's verdict on a League of Robot Runners run beside physics': the file's counts,
/// then the pairs of robots each found in conflict.
pub fn lorr_text(l: &coati_validate::lorr::LorrFacts) -> String {
    let k = &l.kit;
    let opt = |x: Option<u64>| x.map_or("-".to_string(), |n| n.to_string());
    let mut out = format!(
        "LoRR run ({} paths, {} robots, {} ticks, {} ticks per action): the kit found {} errors ({} planner errors, {} schedule errors, {} entry timeouts, {} tasks finished)\n",
        k.paths.name(),
        k.robots,
        k.ticks,
        k.agent_max_counter,
        k.error_count,
        opt(k.num_planner_errors),
        opt(k.num_schedule_errors),
        opt(k.num_entry_timeouts),
        opt(k.num_task_finished)
    );
    out.push_str(&format!(
        "pairs of robots in conflict: kit {}, physics {}, both {}, kit only {}, physics only {}\n",
        l.kit_pairs,
        l.physics_pairs,
        l.both,
        l.kit_pairs - l.both,
        l.physics_pairs - l.both
    ));
    for p in l.pairs.iter().take(10) {
        let kit = match (p.kit, p.kit_tick) {
            (true, Some(t)) => format!("kit at tick {t}"),
            (true, None) => "kit".to_string(),
            (false, _) => "not the kit".to_string(),
        };
        let physics = p.physics_step.map_or("no contact in physics".to_string(), |s| format!("contact from step {s}"));
        out.push_str(&format!("  {} - {}: {kit}, {physics}\n", p.a, p.b));
    }
    if l.pairs.len() > 10 {
        out.push_str(&format!("  … and {} more pairs (the report lists them all)\n", l.pairs.len() - 10));
    }
    out
}
