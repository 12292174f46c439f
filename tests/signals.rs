//! SIGINT and SIGTERM sent to each long-running command while it works: the exit code, the
//! one line saying what was interrupted and what was kept, and the files left. Each test
//! waits for the line a command prints once it is at work, never for a fixed time.

use crate::common::*;
use std::path::Path;

/// Every file name in `dir`, sorted (temporary files start with a dot).
fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = match std::fs::read_dir(dir) {
        Ok(entries) => {
            entries.map(|e| e.expect("a directory entry").file_name().to_string_lossy().into_owned()).collect()
        }
        Err(_) => Vec::new(),
    };
    v.sort();
    v
}

fn seed12() -> String {
    scenario("seed12").display().to_string()
}

#[test]
fn sigint_stops_plan_in_the_middle_of_coa_and_writes_no_plan() {
    let dir = tempdir();
    let mut run =
        Running::start(dir.path(), &["plan", &seed12(), "--planner", "coa", "--iterations", "200000", "-o", "p.json"]);
    run.wait_for("plan: planning seed12 (12 robots) with coa");
    run.signal("INT");
    let (code, out, err) = run.finish();
    assert_eq!(code, 130, "{err}");
    assert!(err.contains("coati: interrupted by SIGINT while planning seed12 with coa; nothing was written"), "{err}");
    assert_eq!(out, "", "no table is printed for a plan that was not finished");
    assert_eq!(names(dir.path()), Vec::<String>::new());
}

#[test]
fn sigterm_stops_run_and_keeps_the_outputs_of_the_planners_that_finished() {
    let dir = tempdir();
    let mut run = Running::start(
        dir.path(),
        &["run", &seed12(), "--planner", "astar", "--planner", "coa", "--iterations", "200000", "--out", "o"],
    );
    run.wait_for("run: planning seed12 (12 robots) with coa");
    run.signal("TERM");
    let (code, _, err) = run.finish();
    assert_eq!(code, 143, "{err}");
    assert!(
        err.contains(
            "coati: interrupted by SIGTERM while planning seed12 with coa; written before the signal and kept: \
             o/seed12-astar-s1.plan.json, o/seed12-astar-s1.report.json, o/seed12-astar-s1.rrd; nothing else was written"
        ),
        "{err}"
    );
    assert_eq!(
        names(&dir.path().join("o")),
        ["seed12-astar-s1.plan.json", "seed12-astar-s1.report.json", "seed12-astar-s1.rrd"]
    );
}

#[test]
fn sigint_stops_compare_between_runs_and_prints_no_table() {
    let dir = tempdir();
    let mut run =
        Running::start(dir.path(), &["compare", &seed12(), "--planner", "coa", "--runs", "30", "--plot", "figs"]);
    run.wait_for("compare: running 30 runs");
    run.signal("INT");
    let (code, out, err) = run.finish();
    assert_eq!(code, 130, "{err}");
    assert!(err.contains("coati: interrupted by SIGINT while running the comparison ("), "{err}");
    assert!(err.contains("of 30 runs done, no table printed); nothing was written"), "{err}");
    assert!(!err.contains(" error\n"), "runs stopped by the signal are not errors: {err}");
    assert_eq!(out, "");
    assert_eq!(names(&dir.path().join("figs")), Vec::<String>::new());
}

#[test]
fn sigterm_stops_sim_between_steps_and_writes_no_report_or_recording() {
    let dir = tempdir();
    let map = root().join("scenarios/mapf/warehouse-20-40-10-2-2.map");
    let o = coati_in(dir.path(), &["gen", "--map", map.to_str().unwrap(), "--robots", "1000", "-o", "w.toml"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let o = coati_in(dir.path(), &["plan", "w.toml", "--planner", "pibt", "-o", "p.json"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let mut run =
        Running::start(dir.path(), &["sim", "w.toml", "--plan", "p.json", "--report", "r.json", "--rrd", "r.rrd"]);
    run.wait_for("sim: executing p.json (1000 robots)");
    run.signal("TERM");
    let (code, _, err) = run.finish();
    assert_eq!(code, 143, "{err}");
    assert!(err.contains("coati: interrupted by SIGTERM while executing p.json (after step "), "{err}");
    assert!(err.contains(" of the simulation); nothing was written"), "{err}");
    assert_eq!(names(dir.path()), ["p.json", "w.toml"], "no report, recording or temporary file is left");
}

#[test]
fn sigterm_during_regress_writes_no_results_and_no_baselines() {
    let dir = tempdir();
    let mut suite = String::new();
    for seed in 1..=4 {
        suite.push_str(&format!(
            "[[run]]\nscenario = \"{}\"\nplanner = \"coa\"\nname = \"slow{seed}\"\nseeds = [{seed}]\n\n",
            seed12()
        ));
    }
    let s = write(dir.path(), "suite.toml", &suite);
    let base = dir.path().join("baselines");
    std::fs::create_dir(&base).unwrap();
    let mut run = Running::start(
        dir.path(),
        &["regress", "--suite", &s, "--baseline", base.to_str().unwrap(), "--out", "out", "--bless"],
    );
    run.wait_for("regress: running 4 runs");
    run.signal("TERM");
    let (code, _, err) = run.finish();
    assert_eq!(code, 143, "{err}");
    assert!(
        err.contains("coati: interrupted by SIGTERM after ")
            && err.contains("of 4 runs; no results, JUnit file, summary or baseline was written"),
        "{err}"
    );
    assert_eq!(names(&base), Vec::<String>::new());
    assert!(names(&dir.path().join("out")).iter().all(|f| !f.starts_with('.')), "no temporary file is left");
}
