//! The validation report as the recording shows it: [`report_markdown`], its verdict,
//! contacts, minimum clearances and totals, then a row per robot.

use coati_sim::Kind;
use coati_validate::Report;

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
