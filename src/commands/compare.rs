//! `coati compare`: many runs of many planners on many scenarios, each executed in
//! physics, summarised per scenario and planner.
//!
//! A stochastic planner runs once per seed (30 by default, the metaheuristic literature's
//! convention), a deterministic one once. A planner is given as `NAME` or
//! `NAME:key=value,key=value` with the options of `coati run` (`coa:warm-start=5`), so
//! variants of one planner can stand side by side.

use super::Written;
use crate::cli::{CompareArgs, CompareFormat};
use crate::files;
use crate::interrupt;
use crate::plot;
use crate::progress::Progress;
use crate::table::fixed;
use anyhow::{Result, anyhow, bail};
use coati_model::{Bounds, Kind, PlannerKind, Scenario, SimOptions};
use coati_planner::{PlanRequest, bounds};
use coati_validate::stats::{Row, RunOutcome, summarise};
use coati_validate::suite::RunOptions;

/// A planner with its options, as named on the command line.
pub struct Spec {
    pub label: String,
    pub kind: PlannerKind,
    pairs: Vec<(String, String)>,
}

impl Spec {
    pub fn parse(s: &str) -> Result<Spec> {
        let (name, rest) = s.split_once(':').unwrap_or((s, ""));
        let kind = PlannerKind::from_name(name).ok_or_else(|| {
            anyhow!(
                "--planner {s:?}: unknown planner {name:?}; use one of {} (optionally NAME:key=value,...)",
                PlannerKind::names()
            )
        })?;
        let mut pairs = Vec::new();
        for kv in rest.split(',').filter(|x| !x.is_empty()) {
            let (k, v) = kv.split_once('=').ok_or_else(|| anyhow!("--planner {s:?}: {kv:?} is not key=value"))?;
            pairs.push((k.trim().to_string(), v.trim().to_string()));
        }
        Ok(Spec { label: s.to_string(), kind, pairs })
    }

    fn request(&self, seed: u64) -> Result<(PlanRequest, SimOptions)> {
        let o = RunOptions::from_pairs(&self.pairs).map_err(|e| anyhow!("--planner {:?}: {e}", self.label))?;
        if o.noise.any() {
            bail!("--planner {:?}: compare executes the ideal run; noise options belong to coati robust", self.label);
        }
        Ok((PlanRequest { planner: self.kind, seed, options: o.plan }, o.sim))
    }
}

pub fn run(args: &CompareArgs) -> Result<super::Outcome> {
    let scenarios = args.scenarios.iter().map(|p| files::load_scenario(p)).collect::<Result<Vec<_>>>()?;
    let specs = specs(args, &scenarios)?;
    let tasks = tasks(args, &scenarios, &specs)?;
    eprintln!("compare: running {} runs on {} threads", tasks.len(), rayon::current_num_threads());
    let progress = Progress::new(tasks.len());
    // After a signal no run starts, and the ones under way stop at their next check.
    let outcomes: Vec<Option<Result<RunOutcome>>> =
        coati_pipeline::batch(&tasks, &interrupt::control(), |(si, pi, seed, req, sim)| {
            let sc = &scenarios[*si];
            let id = format!("{} {} s{seed}", sc.name, specs[*pi].label);
            let r = one_run(sc, req, sim, *seed).map_err(|e| anyhow!("{id}: {e:#}"));
            let status = match &r {
                Ok(o) if o.report.verdict.clean() => "clean",
                Ok(_) => "violation",
                Err(_) if interrupt::requested() => "interrupted",
                Err(_) => "error",
            };
            progress.done(&id, status);
            r
        });
    progress.finish();
    if interrupt::requested() {
        let done = outcomes.iter().flatten().filter(|o| o.is_ok()).count();
        let doing = format!("running the comparison ({done} of {} runs done, no table printed)", tasks.len());
        return Err(Written::default().interrupted(&doing));
    }
    let outcomes: Vec<Result<RunOutcome>> = outcomes.into_iter().flatten().collect();
    let mut results: Vec<Vec<Vec<RunOutcome>>> =
        scenarios.iter().map(|_| specs.iter().map(|_| Vec::new()).collect()).collect();
    for ((si, pi, ..), o) in tasks.iter().zip(outcomes) {
        results[*si][*pi].push(o?);
    }
    let mut rows = Vec::new();
    let mut all_bounds = Vec::with_capacity(scenarios.len());
    for (si, sc) in scenarios.iter().enumerate() {
        let b = bounds(sc, &interrupt::control())
            .map_err(|_| Written::default().interrupted("computing the lower bounds; no table printed"))?;
        for (pi, spec) in specs.iter().enumerate() {
            rows.push(summarise(&sc.name, &b, &spec.label, &results[si][pi]));
        }
        if let Some(dir) = &args.plot {
            files::ensure_dir(dir)?;
            let per: Vec<(&str, &[RunOutcome])> =
                specs.iter().zip(&results[si]).map(|(s, r)| (s.label.as_str(), r.as_slice())).collect();
            for (path, svg) in plot::figures(sc, &per)? {
                files::write_atomic(&dir.join(path), svg.as_bytes())?;
            }
        }
        all_bounds.push(b);
    }
    let out = match args.format {
        CompareFormat::Table => table(&scenarios, &all_bounds, &rows),
        CompareFormat::Markdown => markdown(&rows),
        CompareFormat::Csv => csv(&rows),
        CompareFormat::Json => serde_json::to_string_pretty(&rows).map_err(|e| anyhow!("{e}"))? + "\n",
    };
    print!("{out}");
    if let Some(dir) = &args.plot {
        eprintln!("figures written to {}", dir.display());
    }
    Ok(super::Outcome::Clean)
}

/// The planners to compare: those named, or by default every planner that plans every
/// scenario given (PIBT and LaCAM only grid ones).
fn specs(args: &CompareArgs, scenarios: &[Scenario]) -> Result<Vec<Spec>> {
    let names: Vec<String> = if args.planners.is_empty() {
        let all_grids = scenarios.iter().all(|s| s.grid.is_some());
        PlannerKind::ALL.iter().filter(|&&p| !p.grid_only() || all_grids).map(|p| p.name().to_string()).collect()
    } else {
        args.planners.clone()
    };
    names.iter().map(|s| Spec::parse(s)).collect()
}

/// One run per scenario, planner and seed (one seed for a deterministic planner), every
/// option checked before the first run: (scenario, planner, seed, request, options).
fn tasks(args: &CompareArgs, scenarios: &[Scenario], specs: &[Spec]) -> Result<Vec<Task>> {
    let mut tasks = Vec::new();
    for (si, _) in scenarios.iter().enumerate() {
        for (pi, spec) in specs.iter().enumerate() {
            let runs = if spec.kind.is_stochastic() { args.runs } else { 1 };
            for k in 0..runs {
                let seed = args.first_seed + k as u64;
                let (req, sim) = spec.request(seed)?;
                tasks.push((si, pi, seed, req, sim));
            }
        }
    }
    Ok(tasks)
}

/// One run of a comparison: the scenario's and the planner's index, the seed, the request
/// and the simulator's options.
type Task = (usize, usize, u64, PlanRequest, SimOptions);

fn one_run(sc: &Scenario, req: &PlanRequest, sim: &SimOptions, seed: u64) -> Result<RunOutcome> {
    let none = Written::default();
    let (planned, executed) =
        coati_pipeline::plan_and_execute(sc, req, sim, &interrupt::control()).map_err(|e| match e {
            coati_pipeline::Error::Plan(e) => none.plan_error(e, &format!("planning {} with {}", sc.name, req.planner)),
            coati_pipeline::Error::Sim(e) => none.sim_error(e, "executing a plan"),
        })?;
    Ok(RunOutcome { seed, plan: planned.plan, report: executed.report })
}

/// `1-30` for a run of consecutive seeds, the list otherwise.
fn seeds_text(seeds: &[u64]) -> String {
    match seeds {
        [] => String::new(),
        [one] => one.to_string(),
        [first, .., last] if seeds.windows(2).all(|w| w[1] == w[0] + 1) => format!("{first}-{last}"),
        _ => seeds.iter().map(u64::to_string).collect::<Vec<_>>().join(" "),
    }
}

const HEADERS: [&str; 15] = [
    "scenario",
    "planner",
    "runs",
    "seeds",
    "distance mean",
    "std",
    "best",
    "worst",
    "gap %",
    "makespan",
    "arrival steps",
    "contacts r/s/d/w",
    "clean",
    "min clearance",
    "plan ms",
];

fn cells(r: &Row) -> Vec<String> {
    let c = r.contacts_mean;
    vec![
        r.scenario.clone(),
        r.planner.clone(),
        r.runs.to_string(),
        seeds_text(&r.seeds),
        fixed(r.distance_mean, 2),
        fixed(r.distance_std, 2),
        fixed(r.distance_best, 2),
        fixed(r.distance_worst, 2),
        r.gap_percent.map(|g| fixed(g, 2)).unwrap_or_else(|| "-".into()),
        r.makespan_mean.map(|m| fixed(m, 1)).unwrap_or_else(|| "not all arrived".into()),
        fixed(r.arrival_steps_mean, 1),
        Kind::ALL.map(|k| fixed(c[k], 1)).join("/"),
        format!("{}%", fixed(100.0 * r.clean_share, 0)),
        r.min_clearance.map(|m| fixed(m, 3)).unwrap_or_else(|| "-".into()),
        fixed(r.plan_ms_mean, 1),
    ]
}

fn table(scenarios: &[Scenario], bounds: &[Bounds], rows: &[Row]) -> String {
    let mut all: Vec<Vec<String>> = vec![HEADERS.iter().map(|s| s.to_string()).collect()];
    all.extend(rows.iter().map(cells));
    let widths: Vec<usize> = (0..HEADERS.len()).map(|c| all.iter().map(|r| r[c].len()).max().unwrap_or(0)).collect();
    let mut out = String::new();
    for (i, r) in all.iter().enumerate() {
        let line: Vec<String> = r
            .iter()
            .zip(&widths)
            .enumerate()
            .map(|(c, (s, w))| if c < 2 { format!("{s:<w$}") } else { format!("{s:>w$}") })
            .collect();
        out.push_str(line.join("  ").trim_end());
        out.push('\n');
        if i == 0 {
            out.push_str(&"-".repeat(widths.iter().sum::<usize>() + 2 * (widths.len() - 1)));
            out.push('\n');
        }
    }
    for (sc, b) in scenarios.iter().zip(bounds) {
        out.push_str(&format!(
            "{}: lower bounds {} (straight lines), {} (shortest paths among the inflated static obstacles)\n",
            sc.name,
            fixed(b.straight, 2),
            b.shortest.map(|x| fixed(x, 2)).unwrap_or_else(|| "none".into())
        ));
    }
    out.push_str(
        "contacts: episodes per run, robot-robot/static/dynamic/wall; clean: no contact, margins kept, all arrived\n",
    );
    out
}

fn markdown(rows: &[Row]) -> String {
    let mut out =
        format!("| {} |\n|{}|\n", HEADERS.join(" | "), HEADERS.iter().map(|_| "---").collect::<Vec<_>>().join("|"));
    for r in rows {
        out.push_str(&format!("| {} |\n", cells(r).join(" | ")));
    }
    out
}

fn csv(rows: &[Row]) -> String {
    let contacts = Kind::ALL.map(|k| format!("contacts_{}", k.name())).join(",");
    let mut out = format!(
        "scenario,planner,runs,seeds,distance_mean,distance_std,distance_best,distance_worst,gap_percent,makespan_mean,arrival_steps_mean,{contacts},clean_share,min_clearance,plan_ms_mean\n",
    );
    let opt = |x: Option<f64>| x.map(|v| v.to_string()).unwrap_or_default();
    for r in rows {
        let c = r.contacts_mean;
        out.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
            r.scenario,
            r.planner.replace(',', ";"),
            r.runs,
            seeds_text(&r.seeds),
            r.distance_mean,
            r.distance_std,
            r.distance_best,
            r.distance_worst,
            opt(r.gap_percent),
            opt(r.makespan_mean),
            r.arrival_steps_mean,
            c[Kind::Robot],
            c[Kind::Static],
            c[Kind::Dynamic],
            c[Kind::Wall],
            r.clean_share,
            opt(r.min_clearance),
            r.plan_ms_mean
        ));
    }
    out
}
