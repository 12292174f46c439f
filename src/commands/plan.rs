//! `coati plan`: one planner, the paper's per-robot table, the plan file.

use super::{Outcome, Written, output_path, plan_with_progress, request};
use crate::cli::PlanArgs;
use crate::files;
use crate::interrupt;
use crate::table::{PaperTable, fixed};
use anyhow::Result;
use coati_model::{Plan, Scenario};
use coati_pipeline::Planned;
use std::path::Path;

pub fn run(args: &PlanArgs) -> Result<Outcome> {
    let scenario = files::load_scenario(&args.scenario)?;
    let kind = args.planner;
    let req = request(kind, &args.opts);
    let out = match &args.output {
        Some(p) => p.clone(),
        None => {
            let dir = Path::new("recordings");
            files::ensure_dir(dir)?;
            output_path(dir, &scenario, kind, req.seed, "plan.json")
        }
    };
    let written = Written::default();
    let Planned { plan, json, plan_ms } = plan_with_progress("plan", &scenario, &req, &written)?;
    files::write_atomic(&out, json.as_bytes())?;
    let mut written = written;
    written.add(&out);
    print!("{}", plan_table(&scenario, &[&plan]));
    if let Some(o) = &plan.objective {
        println!(
            "objective ({}): {} = length {} + static {} + robot {} + dynamic {}",
            plan.options.get("objective").and_then(|v| v.as_str()).unwrap_or("?"),
            fixed(o.total, 4),
            fixed(o.length, 4),
            fixed(o.static_, 4),
            fixed(o.robot, 4),
            fixed(o.dynamic, 4)
        );
    }
    if let Some(note) = time_limit_note(&plan) {
        println!("{note}");
    }
    let b = coati_planner::bounds(&scenario, &interrupt::control())
        .map_err(|_| written.interrupted("computing the lower bounds"))?;
    let total = plan.total_length();
    match (b.shortest, b.gap_percent(total)) {
        (Some(sp), Some(gap)) => println!(
            "lower bounds: straight lines {}, shortest paths {}; this plan is {}% above the shortest paths",
            fixed(b.straight, 4),
            fixed(sp, 4),
            fixed(gap, 2)
        ),
        _ => println!("lower bounds: straight lines {}; shortest paths {}", fixed(b.straight, 4), b.why_no_shortest()),
    }
    println!("planned in {:.3} s; plan written to {}", plan_ms / 1e3, out.display());
    Ok(Outcome::Clean)
}

/// What to say when a time limit or the memory budget cut the planner short (the plan
/// records it, with what makes the plan again): COA's iterations, LaCAM's search or its
/// refinement.
pub fn time_limit_note(plan: &Plan) -> Option<String> {
    let o = &plan.options;
    let limit = |cut: &serde_json::Value| match cut["by"].as_str() {
        Some("max_memory") => format!("the memory budget of {} MB", cut["max_memory"]),
        _ => format!("the time limit of {} s", cut["time_limit"]),
    };
    if let Some(cut) = o.get("cut_short") {
        let done = o.get("iterations")?;
        return Some(match cut.get("iterations_asked") {
            Some(asked) => format!(
                "{} reached after {done} of {asked} iterations: this is COA's best plan so far, and --iterations {done} makes it again",
                limit(cut)
            ),
            None => format!(
                "{} reached in LaCAM's search after {done} iterations: this is its best solution so far, and --lacam-iterations {done} makes it again",
                limit(cut)
            ),
        });
    }
    let refine = o.get("refine")?;
    let cut = refine.get("cut_short")?;
    let done = &refine["iterations"];
    Some(format!(
        "{} reached in the refinement after {done} groups: --lacam-refine {done} makes this plan again",
        limit(cut)
    ))
}

/// The paper's Tables 1 and 2 for one or more plans: nominal steps (ceil(length /
/// max_speed)) and distance per robot, planners as rows, then the total.
/// The most robots whose columns the paper's tables print; beyond, only the totals.
const PER_ROBOT_COLUMNS: usize = 40;

pub fn plan_table(scenario: &Scenario, plans: &[&Plan]) -> String {
    let per_robot = scenario.robots.len() <= PER_ROBOT_COLUMNS;
    let mut columns: Vec<String> =
        if per_robot { scenario.robots.iter().map(|r| r.id.clone()).collect() } else { Vec::new() };
    columns.push("total".into());
    let left_out = if per_robot {
        String::new()
    } else {
        format!(" (totals of {} robots; the plan file has each robot's path)", scenario.robots.len())
    };
    let mut steps =
        PaperTable::new(format!("Steps per robot (nominal: ceil(length / max_speed)){left_out}"), columns.clone());
    let mut dist = PaperTable::new(format!("Travel distance per robot (planned){left_out}"), columns);
    for plan in plans {
        let label = plan.planner.clone().unwrap_or_else(|| "plan".into());
        let nominal = plan.nominal(scenario);
        let (mut s_cells, mut d_cells) = (Vec::new(), Vec::new());
        if per_robot {
            for &(len, steps) in &nominal.robots {
                s_cells.push(steps.to_string());
                d_cells.push(fixed(len, 4));
            }
        }
        let (s_total, d_total) = (nominal.total_steps, nominal.total_length);
        s_cells.push(s_total.to_string());
        d_cells.push(fixed(d_total, 4));
        steps.row(label.clone(), s_cells);
        dist.row(label, d_cells);
    }
    format!("{}\n{}", steps.render(100), dist.render(100))
}
