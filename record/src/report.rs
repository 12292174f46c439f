//! The validation report as the recording shows it: [`report_markdown`], its verdict,
//! contacts, minimum clearances and totals, then a row per robot; and what a comparison
//! pair shows beside it, [`comparison_markdown`].

use coati_model::Kind;
use coati_validate::Report;
use coati_validate::finding::{Finding, FindingKind};
use coati_validate::regress::short;

/// A comparison of a run with its baseline, as the pair's layout shows it: the verdict,
/// what changed, whether the baseline's run was reproduced, and both runs' numbers side by
/// side. `baseline` is the committed report, `rerun` the report of its plan executed again
/// for the recording, `notes` anything else the reader should know.
pub fn comparison_markdown(
    run: &str,
    findings: &[Finding],
    baseline: &Report,
    rerun: &Report,
    current: &Report,
    notes: &[String],
) -> String {
    let regressed = findings.iter().any(Finding::is_regression);
    let mut s = format!(
        "# {run}: {}\n\nLeft: the baseline, its committed plan executed again. Right: this run.\n\n## What changed\n\n",
        if regressed { "REGRESSED" } else { "compared with its baseline" }
    );
    if findings.is_empty() {
        s.push_str("Nothing.\n");
    }
    for f in findings {
        let label = f.kind.label();
        let label = if f.kind == FindingKind::Regression { format!("**{label}**") } else { label.to_string() };
        s.push_str(&format!("- {label} {}\n", f.message));
    }
    s.push_str("\n## The baseline's run\n\n");
    if rerun.trace_digest == baseline.trace_digest && rerun.plan_digest == baseline.plan_digest {
        s.push_str(&format!(
            "Its plan executed again gives the baseline's trace digest `{}`: the left side is the run the baseline was blessed from.\n",
            short(&baseline.trace_digest)
        ));
    }
    for n in coati_validate::regress::rerun_notes(baseline, rerun).iter().chain(notes) {
        s.push_str(&format!("- {n}\n"));
    }
    let opt = |x: Option<f64>| x.map(|v| format!("{v:.3}")).unwrap_or_else(|| "–".into());
    let contacts = |r: &Report| {
        let c = r.contacts;
        format!("{}/{}/{}/{}", c[Kind::Robot], c[Kind::Static], c[Kind::Dynamic], c[Kind::Wall])
    };
    let verdict = |r: &Report| if r.verdict.clean() { "clean" } else { "VIOLATION" };
    let arrived = |r: &Report| r.robots.iter().filter(|x| x.arrived).count().to_string();
    s.push_str("\n| | baseline | this run |\n| --- | --- | --- |\n");
    s.push_str(&format!("| verdict | {} | {} |\n", verdict(baseline), verdict(current)));
    s.push_str(&format!("| contacts r/s/d/w | {} | {} |\n", contacts(baseline), contacts(current)));
    for (kind, what) in [(Kind::Robot, "robots"), (Kind::Static, "static"), (Kind::Dynamic, "dynamic")] {
        s.push_str(&format!(
            "| min clearance to {what} | {} | {} |\n",
            opt(baseline.min_clearance[kind]),
            opt(current.min_clearance[kind])
        ));
    }
    s.push_str(&format!("| robots arrived | {} | {} |\n", arrived(baseline), arrived(current)));
    s.push_str(&format!(
        "| trace digest | `{}` | `{}` |\n",
        short(&baseline.trace_digest),
        short(&current.trace_digest)
    ));
    s
}

/// The report's verdict and totals as markdown.
pub fn report_markdown(r: &Report) -> String {
    let yes = |b: bool| if b { "yes" } else { "**NO**" };
    let opt = |x: Option<f64>| x.map(|v| format!("{v:.3}")).unwrap_or_else(|| "–".into());
    let v = &r.verdict;
    let mut s = format!(
        "# {} · {} · seed {}\n\n## Verdict: {}\n\n| collision-free | margins kept | all arrived |\n| --- | --- | --- |\n| {} | {} | {} |\n\n",
        r.scenario,
        r.planner,
        r.seed.map(|s| s.to_string()).unwrap_or_else(|| "–".into()),
        if v.clean() { "clean" } else { "VIOLATION" },
        yes(v.collision_free),
        yes(v.margins_ok),
        yes(v.all_arrived),
    );
    let c = r.contacts;
    s.push_str(&format!(
        "**Contact episodes:** {} (robot-robot {}, robot-static {}, robot-dynamic {}, robot-wall {})\n\n",
        c.total(),
        c[Kind::Robot],
        c[Kind::Static],
        c[Kind::Dynamic],
        c[Kind::Wall]
    ));
    let m = r.min_clearance;
    s.push_str(&format!(
        "**Minimum clearance:** to robots {}, to static {}, to dynamic {}\n\n",
        opt(m[Kind::Robot]),
        opt(m[Kind::Static]),
        opt(m[Kind::Dynamic])
    ));
    s.push_str(&format!(
        "**Totals:** planned length {:.3}, travelled {:.3}, arrival steps {}; makespan {}; {} steps simulated\n\n",
        r.totals.planned_length,
        r.totals.travelled_length,
        r.totals.arrival_steps,
        r.makespan.map(|m| m.to_string()).unwrap_or_else(|| "– (not all arrived)".into()),
        r.steps_simulated
    ));
    s.push_str(&format!(
        "**Danger zone and tracking:** {} robot-steps below d_safe; largest tracking error {:.3}\n\n",
        r.totals.steps_below_d_safe, r.max_tracking_error
    ));
    if let Some(e) = r.max_heading_error {
        s.push_str(&format!("**Heading:** largest heading error of a differential robot {e:.3} rad\n\n"));
    }
    s.push_str(
        "| robot | arrival | planned | travelled | contacts | min to robots | min to static | min to dynamic |\n",
    );
    s.push_str("| --- | --- | --- | --- | --- | --- | --- | --- |\n");
    for rr in &r.robots {
        s.push_str(&format!(
            "| {} | {} | {:.3} | {:.3} | {} | {} | {} | {} |\n",
            rr.id,
            rr.arrival_step.map(|a| a.to_string()).unwrap_or_else(|| "never".into()),
            rr.planned_length,
            rr.travelled_length,
            rr.contacts.total(),
            opt(rr.min_clearance[Kind::Robot]),
            opt(rr.min_clearance[Kind::Static]),
            opt(rr.min_clearance[Kind::Dynamic])
        ));
    }
    s
}
