//! The regression comparison: a run's report against its committed baseline, the results
//! file of a (possibly sharded) suite run, merging shards, and JUnit XML.
//!
//! A change regresses a run when any contact count rises, a robot that arrived no longer
//! does, a verdict part that held no longer holds, or a minimum clearance drops by more
//! than the tolerance. The opposite changes are improvements; they are reported and pass.
//! A plan or trace digest that differs from the baseline's is reported as a change (the
//! run is no longer what it was, even if every count is), and fails only when asked for
//! exact runs.

use crate::finding::{Finding, FindingKind, Status};
use crate::report::{REPORT_FORMAT, Report};
use coati_model::Kind;
use coati_model::input::{InputError, JsonFormat, Problem, read_json, write_json};
use serde::{Deserialize, Serialize};

/// Version 2: findings carry their kind (regression, improvement, change).
pub const RESULTS_FORMAT: &str = "coati-regress/2";
const FORMAT: JsonFormat = JsonFormat { tag: RESULTS_FORMAT, what: "results file of coati regress" };

/// Minimum clearances may drop by this much (map units) before it counts as a regression:
/// physics in f32 moves the last digits when anything upstream changes.
pub const DEFAULT_CLEARANCE_TOLERANCE: f64 = 0.05;

/// How strict the comparison is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Strictness {
    /// How far a minimum clearance may drop (map units) before it is a regression.
    pub tolerance: f64,
    /// A changed plan or trace digest is a regression, not only a change.
    pub exact: bool,
}

impl Default for Strictness {
    fn default() -> Self {
        Strictness { tolerance: DEFAULT_CLEARANCE_TOLERANCE, exact: false }
    }
}

/// Every difference that matters between `baseline` and `current`: regressions first, then
/// improvements, then changes.
pub fn compare(baseline: &Report, current: &Report, strictness: Strictness) -> Vec<Finding> {
    let tolerance = strictness.tolerance;
    let mut found = Vec::new();
    let mut note = |kind: FindingKind, message: String| found.push(Finding { kind, message });
    let worse_or_better = |worse: bool| if worse { FindingKind::Regression } else { FindingKind::Improvement };
    for (kind, &b) in baseline.contacts.iter() {
        let c = current.contacts[kind];
        if c != b {
            note(worse_or_better(c > b), format!("contacts {kind}: {b} -> {c}"));
        }
    }
    let (bv, cv) = (baseline.verdict, current.verdict);
    for (name, b, c) in [
        ("collision_free", bv.collision_free, cv.collision_free),
        ("margins_ok", bv.margins_ok, cv.margins_ok),
        ("all_arrived", bv.all_arrived, cv.all_arrived),
    ] {
        if b != c {
            note(worse_or_better(b), format!("verdict {name}: {b} -> {c}"));
        }
    }
    for rb in &baseline.robots {
        let Some(rc) = current.robots.iter().find(|r| r.id == rb.id) else {
            note(FindingKind::Regression, format!("robot {} is in the baseline but not in the run", rb.id));
            continue;
        };
        if rb.arrived != rc.arrived {
            let step =
                |s: Option<u64>| s.map(|s| format!("arrived at step {s}")).unwrap_or_else(|| "never arrived".into());
            note(
                worse_or_better(rb.arrived),
                format!("robot {}: {} -> {}", rb.id, step(rb.arrival_step), step(rc.arrival_step)),
            );
        }
    }
    for kind in Kind::MARGIN {
        if let (Some(b), Some(c)) = (baseline.min_clearance[kind], current.min_clearance[kind]) {
            if c < b - tolerance {
                note(
                    FindingKind::Regression,
                    format!("min clearance {kind}: {b} -> {c} (down {:.4}, tolerance {tolerance})", b - c),
                );
            } else if c > b + tolerance {
                note(FindingKind::Improvement, format!("min clearance {kind}: {b} -> {c} (up {:.4})", c - b));
            }
        }
    }
    let changed = if strictness.exact { FindingKind::Regression } else { FindingKind::Change };
    for (what, b, c) in [
        ("plan", &baseline.plan_digest, &current.plan_digest),
        ("trace", &baseline.trace_digest, &current.trace_digest),
    ] {
        if b != c {
            note(changed, format!("{what} digest {} -> {}", short(b), short(c)));
        }
    }
    found.sort_by_key(|f| f.kind);
    found
}

/// What executing a baseline's committed plan again (`rerun`) says about the baseline:
/// nothing when it gives the baseline's plan and trace digests (execution is
/// deterministic, so it is the baseline's run), else why its recording is not quite the run
/// the baseline was blessed from.
pub fn rerun_notes(baseline: &Report, rerun: &Report) -> Vec<String> {
    let mut notes = Vec::new();
    if rerun.plan_digest != baseline.plan_digest {
        notes.push(format!(
            "the plan beside the baseline is not the one its report was made from (plan digest {} against the report's {}); bless again to keep the two together",
            short(&rerun.plan_digest),
            short(&baseline.plan_digest)
        ));
    }
    if rerun.trace_digest != baseline.trace_digest {
        notes.push(format!(
            "the baseline's plan, executed now, gives trace digest {}, not the baseline's {}: the simulator changed since the baseline was blessed, so its recording shows the baseline's plan in today's physics",
            short(&rerun.trace_digest),
            short(&baseline.trace_digest)
        ));
    }
    notes
}

/// The first twelve hex digits of a digest: enough to tell two apart in a summary.
pub fn short(digest: &str) -> &str {
    digest.get(..12).unwrap_or(digest)
}

/// One run of a suite: what it is, how it compared, and its report.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunResult {
    pub index: usize,
    pub id: String,
    pub status: Status,
    pub findings: Vec<Finding>,
    pub report: Report,
    /// The robust trials of an entry that asks for them (`trials`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robust: Option<crate::robust::RobustReport>,
}

/// A suite run, or a shard of one.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Results {
    pub format: String,
    /// The suite file, as named on the command line.
    pub suite: String,
    /// SHA-256 of the suite file: shards of different suites must not be merged.
    pub suite_digest: String,
    /// `K/N` for a shard, `None` for the whole suite.
    pub shard: Option<String>,
    /// Runs in the whole suite.
    pub suite_runs: usize,
    pub runs: Vec<RunResult>,
}

impl Results {
    pub fn failed(&self) -> bool {
        self.runs.iter().any(|r| r.status == Status::Regressed)
    }

    pub fn to_json(&self) -> String {
        write_json(self)
    }

    pub fn parse(text: &str, source: &str) -> Result<Results, InputError> {
        let r: Results = read_json(text, source, FORMAT)?;
        if let Some(bad) = r.runs.iter().find(|x| x.report.format != REPORT_FORMAT) {
            let message = format!("is {:?}; expected {REPORT_FORMAT:?}", bad.report.format);
            return Err(InputError::one(source, Problem::new(format!("runs[{}].report.format", bad.index), message)));
        }
        Ok(r)
    }
}

/// Combines shard results into the results of the whole suite: every run exactly once,
/// in suite order, identical to a single-machine run.
pub fn merge(parts: &[(String, Results)]) -> Result<Results, String> {
    let Some((_, first)) = parts.first() else {
        return Err("nothing to merge: give the --results files of the shards".into());
    };
    let mut runs: Vec<RunResult> = Vec::new();
    for (source, p) in parts {
        if p.suite_digest != first.suite_digest || p.suite_runs != first.suite_runs {
            return Err(format!(
                "{source}: comes from a different suite than {} (suite digest or size differs)",
                parts[0].0
            ));
        }
        runs.extend(p.runs.iter().cloned());
    }
    runs.sort_by_key(|r| r.index);
    for w in runs.windows(2) {
        if w[0].index == w[1].index {
            return Err(format!(
                "run {} ({}) is in more than one of the files; merge each shard once",
                w[0].index, w[0].id
            ));
        }
    }
    // `runs` is sorted and has no index twice: count and find the missing ones from it,
    // never by walking 0..suite_runs (a results file may claim any size).
    let within: Vec<usize> = runs.iter().map(|r| r.index).take_while(|&i| i < first.suite_runs).collect();
    let missing = first.suite_runs - within.len();
    if missing > 0 {
        let first_missing = within.iter().enumerate().find(|&(k, &i)| i != k).map_or(within.len(), |(k, _)| k);
        return Err(format!(
            "{missing} of {} runs are missing (first: run {first_missing}); merge the results of every shard",
            first.suite_runs,
        ));
    }
    Ok(Results {
        format: RESULTS_FORMAT.into(),
        suite: first.suite.clone(),
        suite_digest: first.suite_digest.clone(),
        shard: None,
        suite_runs: first.suite_runs,
        runs,
    })
}

/// JUnit XML: one test case per run, a failure for each regressed one.
/// `times` gives each run's seconds (plan + simulation); pass `false` to write zeros.
pub fn junit(results: &Results, times: bool) -> String {
    let suite_name = results.suite.as_str();
    let failures = results.runs.iter().filter(|r| r.status == Status::Regressed).count();
    let secs = |r: &RunResult| if times { (r.report.timing_ms.plan + r.report.timing_ms.sim) / 1e3 } else { 0.0 };
    let total: f64 = results.runs.iter().map(secs).sum();
    let mut x = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    x.push_str(&format!(
        "<testsuites name=\"{n}\" tests=\"{t}\" failures=\"{failures}\" time=\"{total:.3}\">\n  <testsuite name=\"{n}\" tests=\"{t}\" failures=\"{failures}\" time=\"{total:.3}\">\n",
        n = xml(suite_name),
        t = results.runs.len()
    ));
    for r in &results.runs {
        x.push_str(&format!(
            "    <testcase classname=\"{}\" name=\"{}\" time=\"{:.3}\">",
            xml(&r.report.scenario),
            xml(&r.id),
            secs(r)
        ));
        match r.status {
            Status::Regressed => {
                let text: Vec<String> =
                    r.findings.iter().filter(|f| f.is_regression()).map(|f| f.message.clone()).collect();
                x.push_str(&format!(
                    "\n      <failure message=\"{}\">{}</failure>\n    ",
                    xml(&text.join("; ")),
                    xml(&text.join("\n"))
                ));
            }
            Status::Pass | Status::Improved => {
                if !r.findings.is_empty() {
                    let text: Vec<String> =
                        r.findings.iter().map(|f| format!("{} {}", f.kind.label(), f.message)).collect();
                    x.push_str(&format!("\n      <system-out>{}</system-out>\n    ", xml(&text.join("\n"))));
                }
            }
        }
        x.push_str("</testcase>\n");
    }
    x.push_str("  </testsuite>\n</testsuites>\n");
    x
}

fn xml(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::finding::status;
    use crate::report::{Contacts, MinClearance, RobotReport, TimingMs, Totals, Verdict};
    use coati_model::PerKind;

    fn contacts(kind: Kind, n: u32) -> Contacts {
        let mut c = Contacts::default();
        c[kind] = n;
        c
    }

    fn report(contacts: Contacts, min_rr: f64, arrived: bool) -> Report {
        let clean = contacts.total() == 0;
        Report {
            format: REPORT_FORMAT.into(),
            scenario: "s".into(),
            planner: "coa".into(),
            seed: Some(1),
            plan_digest: "p".into(),
            trace_digest: "t".into(),
            verdict: Verdict {
                collision_free: clean,
                margins_ok: clean && min_rr >= 1.0,
                all_arrived: arrived,
                arrivals_judged: true,
            },
            contacts,
            min_clearance: PerKind([Some(min_rr), Some(2.0), None, None]),
            makespan: arrived.then_some(40),
            steps_simulated: 50,
            totals: Totals { planned_length: 10.0, travelled_length: 10.1, arrival_steps: 40, steps_below_d_safe: 0 },
            max_tracking_error: 0.0,
            max_heading_error: None,
            execution: None,
            robots: vec![RobotReport {
                id: "R1".into(),
                arrived,
                arrival_step: arrived.then_some(40),
                nominal_steps: 10,
                planned_length: 10.0,
                travelled_length: 10.1,
                contacts,
                min_clearance: MinClearance::default(),
                flags: vec![],
                steps_below_d_safe: 0,
                max_tracking_error: 0.0,
                max_heading_error: None,
            }],
            contact_episodes: vec![],
            mapf: None,
            lorr: None,
            events: vec![],
            timing_ms: TimingMs::default(),
        }
    }

    #[test]
    fn more_contacts_fewer_arrivals_and_lost_clearance_regress() {
        let base = report(Contacts::default(), 1.5, true);
        let cur = report(contacts(Kind::Static, 2), 1.3, false);
        let f = compare(&base, &cur, Strictness::default());
        let msgs: Vec<&str> = f.iter().map(|x| x.message.as_str()).collect();
        assert_eq!(
            msgs,
            [
                "contacts robot_static: 0 -> 2",
                "verdict collision_free: true -> false",
                "verdict margins_ok: true -> false",
                "verdict all_arrived: true -> false",
                "robot R1: arrived at step 40 -> never arrived",
                "min clearance robot_robot: 1.5 -> 1.3 (down 0.2000, tolerance 0.05)",
            ]
        );
        assert_eq!(status(&f), Status::Regressed);
    }

    #[test]
    fn improvements_pass_and_small_clearance_changes_are_noise() {
        let base = report(contacts(Kind::Robot, 1), 0.9, true);
        let cur = report(Contacts::default(), 0.93, true);
        let f = compare(&base, &cur, Strictness::default());
        assert!(f.iter().all(|x| !x.is_regression()), "{f:?}");
        assert_eq!(f[0].message, "contacts robot_robot: 1 -> 0");
        assert_eq!(status(&f), Status::Improved);
        assert_eq!(status(&compare(&base, &base, Strictness::default())), Status::Pass);
    }

    #[test]
    fn a_baseline_run_again_is_its_run_unless_a_digest_differs() {
        let base = report(Contacts::default(), 1.5, true);
        assert!(rerun_notes(&base, &base).is_empty());
        let mut again = base.clone();
        again.trace_digest = "0123456789abcdef".into();
        assert_eq!(
            rerun_notes(&base, &again),
            [
                "the baseline's plan, executed now, gives trace digest 0123456789ab, not the baseline's t: the simulator changed since the baseline was blessed, so its recording shows the baseline's plan in today's physics"
            ]
        );
        again.plan_digest = "feedfeedfeedfeed".into();
        let notes = rerun_notes(&base, &again);
        assert!(notes[0].starts_with("the plan beside the baseline is not the one its report was made from (plan digest feedfeedfeed against the report's p)"), "{notes:?}");
    }

    #[test]
    fn a_changed_digest_is_a_change_and_fails_only_when_exact() {
        let base = report(Contacts::default(), 1.5, true);
        let mut cur = base.clone();
        cur.trace_digest = "0123456789abcdef0123".into();
        let f = compare(&base, &cur, Strictness::default());
        assert_eq!(f, [Finding { kind: FindingKind::Change, message: "trace digest t -> 0123456789ab".into() }]);
        assert_eq!(status(&f), Status::Pass);
        let f = compare(&base, &cur, Strictness { exact: true, ..Strictness::default() });
        assert_eq!(f[0].kind, FindingKind::Regression);
        assert_eq!(status(&f), Status::Regressed);
    }

    fn results(indices: &[usize], shard: Option<&str>) -> Results {
        let runs = indices
            .iter()
            .map(|&i| RunResult {
                index: i,
                id: format!("r{i}"),
                status: Status::Pass,
                findings: vec![],
                report: report(Contacts::default(), 2.0, true),
                robust: None,
            })
            .collect();
        Results {
            format: RESULTS_FORMAT.into(),
            suite: "nightly".into(),
            suite_digest: "d".into(),
            shard: shard.map(String::from),
            suite_runs: 5,
            runs,
        }
    }

    #[test]
    fn merged_shards_equal_the_whole_suite() {
        let parts = vec![
            ("a".to_string(), results(&[0, 3], Some("1/3"))),
            ("b".into(), results(&[1, 4], Some("2/3"))),
            ("c".into(), results(&[2], Some("3/3"))),
        ];
        let merged = merge(&parts).unwrap();
        assert_eq!(merged.to_json(), results(&[0, 1, 2, 3, 4], None).to_json());
        assert_eq!(junit(&merged, false), junit(&results(&[0, 1, 2, 3, 4], None), false));
        let e = merge(&parts[..2]).unwrap_err();
        assert_eq!(e, "1 of 5 runs are missing (first: run 2); merge the results of every shard");
        let twice = vec![parts[0].clone(), parts[0].clone()];
        assert!(merge(&twice).unwrap_err().starts_with("run 0 (r0) is in more than one of the files"));
    }

    // Found while writing the `report` fuzz target, which times out on such a file: `merge`
    // listed the missing runs by walking every index below `suite_runs`, so a results file
    // claiming a huge suite made `coati merge` run for hours and fill the memory before it
    // could say that runs are missing.
    #[test]
    fn merge_of_results_with_a_huge_suite_size_does_not_hang() {
        let mut huge = results(&[0, 1, 3], Some("1/2"));
        huge.suite_runs = usize::MAX;
        let e = merge(&[("a".to_string(), huge)]).unwrap_err();
        assert_eq!(
            e,
            format!(
                "{} of {} runs are missing (first: run 2); merge the results of every shard",
                usize::MAX - 3,
                usize::MAX
            )
        );
    }

    /// The count and the first missing run, against a walk over every index, for every set
    /// of run indices below 8 (some beyond the suite's size) and suite sizes up to 6.
    #[test]
    fn merge_finds_missing_runs_like_a_walk_over_every_index() {
        for size in 0..=6usize {
            for mask in 0u32..256 {
                let indices: Vec<usize> = (0..8).filter(|i| mask & (1 << i) != 0).collect();
                let mut r = results(&indices, None);
                r.suite_runs = size;
                let missing: Vec<usize> = (0..size).filter(|i| !indices.contains(i)).collect();
                let got = merge(&[("a".to_string(), r)]);
                if missing.is_empty() {
                    assert!(got.is_ok(), "{size} {indices:?}: {got:?}");
                } else {
                    let expected = format!(
                        "{} of {size} runs are missing (first: run {}); merge the results of every shard",
                        missing.len(),
                        missing[0]
                    );
                    assert_eq!(got.map(|_| ()), Err(expected), "{size} {indices:?}");
                }
            }
        }
    }

    #[test]
    fn junit_names_the_regression() {
        let mut r = results(&[0], None);
        r.runs[0].status = Status::Regressed;
        r.runs[0].findings =
            vec![Finding { kind: FindingKind::Regression, message: "contacts robot_static: 0 -> 2".into() }];
        let x = junit(&r, false);
        assert!(x.contains("<testsuite name=\"nightly\" tests=\"1\" failures=\"1\" time=\"0.000\">"), "{x}");
        assert!(
            x.contains(
                "<failure message=\"contacts robot_static: 0 -&gt; 2\">contacts robot_static: 0 -&gt; 2</failure>"
            ),
            "{x}"
        );
    }
}
