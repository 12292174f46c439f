//! The nightly regression: baselines, diffs, blessing, sharding and merging, bad input.

use crate::common::*;
use std::path::Path;

/// A suite of fast deterministic runs on bundled scenarios, in `dir`.
fn suite(dir: &Path) -> String {
    let root = root();
    let text = format!(
        "[[run]]\nscenario = \"{0}/scenarios/circle8.toml\"\nplanner = \"astar\"\n\n[[run]]\nscenario = \"{0}/scenarios/akay2023-s1.toml\"\nplanner = \"thetastar\"\n\n[[run]]\nscenario = \"{0}/scenarios/akay2023-s1.toml\"\nplanner = \"prioritized\"\n\n[[run]]\nscenario = \"{0}/scenarios/corridor-swap.toml\"\nplanner = \"astar\"\n\n[[run]]\nscenario = \"{0}/scenarios/circle8.toml\"\nplanner = \"prioritized\"\n",
        root.display()
    );
    write(dir, "suite.toml", &text)
}

fn regress(dir: &Path, suite: &str, extra: &[&str]) -> std::process::Output {
    let baseline = dir.join("baselines");
    let out = dir.join("out");
    let mut args = vec![
        "regress",
        "--suite",
        suite,
        "--baseline",
        baseline.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--no-timings",
    ];
    args.extend(extra);
    coati_in(dir, &args)
}

#[test]
fn more_contacts_than_the_baseline_fail_with_a_diff_and_bless_restores() {
    let dir = tempdir();
    let s = suite(dir.path());
    let o = regress(dir.path(), &s, &["--bless"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert!(stdout(&o).contains("blessed 5 baselines"), "{}", stdout(&o));
    let o = regress(dir.path(), &s, &[]);
    assert_eq!(code(&o), 0, "{}{}", stdout(&o), stderr(&o));

    // Pretend the baseline had fewer robot-robot contacts than astar really makes.
    let file = dir.path().join("baselines/circle8-astar-s1.report.json");
    let mut base: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
    let real = base["contacts"]["robot_robot"].as_u64().unwrap();
    assert!(real >= 2, "astar on circle8 should collide, got {real}");
    base["contacts"]["robot_robot"] = serde_json::json!(1);
    std::fs::write(&file, serde_json::to_string_pretty(&base).unwrap()).unwrap();
    let before = std::fs::read(&file).unwrap();

    let junit = dir.path().join("junit.xml");
    let o = regress(dir.path(), &s, &["--junit", junit.to_str().unwrap()]);
    assert_eq!(code(&o), 1, "{}", stdout(&o));
    let text = stdout(&o);
    assert!(text.contains("REGRESSED  circle8-astar-s1"), "{text}");
    assert!(text.contains(&format!("worse: contacts robot_robot: 1 -> {real}")), "{text}");
    assert!(text.contains("5 runs: 4 pass, 0 improved, 1 regressed"), "{text}");
    let xml = std::fs::read_to_string(&junit).unwrap();
    assert!(xml.contains(&format!("<failure message=\"contacts robot_robot: 1 -&gt; {real}\">")), "{xml}");
    assert_eq!(std::fs::read(&file).unwrap(), before, "a failing regress never touches the baselines");

    let o = regress(dir.path(), &s, &["--bless"]);
    assert_eq!(code(&o), 0);
    let o = regress(dir.path(), &s, &[]);
    assert_eq!(code(&o), 0, "{}", stdout(&o));
}

#[test]
fn shards_merged_equal_the_whole_suite_byte_for_byte() {
    let dir = tempdir();
    let s = suite(dir.path());
    assert_eq!(code(&regress(dir.path(), &s, &["--bless"])), 0);
    let whole = dir.path().join("whole.json");
    let whole_xml = dir.path().join("whole.xml");
    let o = regress(dir.path(), &s, &["--results", whole.to_str().unwrap(), "--junit", whole_xml.to_str().unwrap()]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let mut parts = Vec::new();
    for k in 1..=3 {
        let p = dir.path().join(format!("shard{k}.json"));
        let o = regress(dir.path(), &s, &["--shard", &format!("{k}/3"), "--results", p.to_str().unwrap()]);
        assert_eq!(code(&o), 0, "{}", stderr(&o));
        parts.push(p.to_str().unwrap().to_string());
    }
    let merged = dir.path().join("merged.json");
    let merged_xml = dir.path().join("merged.xml");
    let mut args = vec!["merge"];
    args.extend(parts.iter().map(String::as_str));
    args.extend(["--results", merged.to_str().unwrap(), "--junit", merged_xml.to_str().unwrap(), "--no-timings"]);
    let o = coati_in(dir.path(), &args);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert_eq!(std::fs::read(&merged).unwrap(), std::fs::read(&whole).unwrap());
    assert_eq!(std::fs::read(&merged_xml).unwrap(), std::fs::read(&whole_xml).unwrap());
    // Two shards are not the whole suite.
    let o = coati_in(dir.path(), &["merge", &parts[0], &parts[1], "--results", merged.to_str().unwrap()]);
    assert_eq!(code(&o), 2);
    assert!(stderr(&o).contains("of 5 runs are missing"), "{}", stderr(&o));
}

#[test]
fn bad_baselines_and_suites_exit_2_and_touch_nothing() {
    let dir = tempdir();
    let s = suite(dir.path());
    assert_eq!(code(&regress(dir.path(), &s, &["--bless"])), 0);
    let file = dir.path().join("baselines/akay2023-s1-thetastar-s1.report.json");
    let good = std::fs::read_to_string(&file).unwrap();

    std::fs::write(&file, &good[..good.len() / 2]).unwrap();
    let o = regress(dir.path(), &s, &[]);
    assert_eq!(code(&o), 2);
    assert!(stderr(&o).contains("akay2023-s1-thetastar-s1.report.json: 1 problem"), "{}", stderr(&o));
    assert!(stderr(&o).contains("truncated JSON (the file ends too early)"), "{}", stderr(&o));

    std::fs::write(&file, good.replace("coati-report/1", "coati-plan/1")).unwrap();
    let o = regress(dir.path(), &s, &[]);
    assert_eq!(code(&o), 2);
    assert!(stderr(&o).contains("format: is \"coati-plan/1\"; expected \"coati-report/1\""), "{}", stderr(&o));
    std::fs::write(&file, &good).unwrap();

    std::fs::remove_file(dir.path().join("baselines/circle8-prioritized-s1.report.json")).unwrap();
    let o = regress(dir.path(), &s, &[]);
    assert_eq!(code(&o), 2);
    assert!(
        stderr(&o).contains(
            "no baseline for run 4 (circle8-prioritized-s1); create the baselines with coati regress --bless"
        ),
        "{}",
        stderr(&o)
    );

    let bad = write(
        dir.path(),
        "bad.toml",
        "[[run]]\nscenario = \"nowhere.toml\"\nplanner = \"astar\"\n\n[[run]]\nscenario = \"x.toml\"\nplanner = \"rrt\"\n",
    );
    let o = regress(dir.path(), &bad, &[]);
    assert_eq!(code(&o), 2);
    assert!(stderr(&o).contains("run[1].planner: unknown planner \"rrt\""), "{}", stderr(&o));
    let bad = write(dir.path(), "bad2.toml", "[[run]]\nscenario = \"nowhere.toml\"\nplanner = \"astar\"\n");
    let o = regress(dir.path(), &bad, &[]);
    assert_eq!(code(&o), 2);
    assert!(
        stderr(&o).contains("run 0 (nowhere-astar-s1)") && stderr(&o).contains("nowhere.toml: cannot read"),
        "{}",
        stderr(&o)
    );
    assert_eq!(std::fs::read_to_string(&file).unwrap(), good, "baselines untouched");
}

/// A run whose plan and trace differ from the baseline's while every count is the same is
/// reported (in the summary and the JUnit file) and passes; with `--exact` it fails.
#[test]
fn a_changed_digest_is_reported_and_fails_only_with_exact() {
    let dir = tempdir();
    let s = suite(dir.path());
    assert_eq!(code(&regress(dir.path(), &s, &["--bless"])), 0);
    let file = dir.path().join("baselines/akay2023-s1-thetastar-s1.report.json");
    let mut base = json(&file);
    let real = base["trace_digest"].as_str().unwrap().to_string();
    base["trace_digest"] = serde_json::json!("0".repeat(64));
    std::fs::write(&file, serde_json::to_string_pretty(&base).unwrap()).unwrap();
    let junit = dir.path().join("junit.xml");
    let o = regress(dir.path(), &s, &["--junit", junit.to_str().unwrap()]);
    assert_eq!(code(&o), 0, "{}", stdout(&o));
    let line = format!("changed: trace digest 000000000000 -> {}", &real[..12]);
    assert!(stdout(&o).contains(&line), "{}", stdout(&o));
    assert!(stdout(&o).contains("5 runs: 5 pass, 0 improved, 0 regressed"), "{}", stdout(&o));
    let xml = std::fs::read_to_string(&junit).unwrap();
    assert!(xml.contains(&format!("<system-out>{}</system-out>", line.replace('>', "&gt;"))), "{xml}");
    let o = regress(dir.path(), &s, &["--exact"]);
    assert_eq!(code(&o), 1, "{}", stdout(&o));
    assert!(stdout(&o).contains(&format!("worse: trace digest 000000000000 -> {}", &real[..12])), "{}", stdout(&o));
}

/// The names of the files in `dir`, sorted.
fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
    v.sort();
    v
}

fn recordings_in(dir: &Path) -> Vec<String> {
    names(dir).into_iter().filter(|n| n.ends_with(".rrd")).collect()
}

/// Blesses the suite, then makes `circle8-astar-s1` regress: its baseline is edited to one
/// robot-robot contact fewer than astar really makes. Returns the real count.
fn bless_and_make_circle8_regress(dir: &Path, s: &str) -> u64 {
    let o = regress(dir, s, &["--bless"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let file = dir.join("baselines/circle8-astar-s1.report.json");
    let mut base = json(&file);
    let real = base["contacts"]["robot_robot"].as_u64().unwrap();
    base["contacts"]["robot_robot"] = serde_json::json!(1);
    std::fs::write(&file, serde_json::to_string_pretty(&base).unwrap()).unwrap();
    real
}

#[test]
fn bless_keeps_each_baselines_plan_beside_its_report() {
    let dir = tempdir();
    let s = suite(dir.path());
    let o = regress(dir.path(), &s, &["--bless"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert!(stdout(&o).contains("blessed 5 baselines and their plans in"), "{}", stdout(&o));
    let base = dir.path().join("baselines");
    assert_eq!(names(&base).len(), 10, "{:?}", names(&base));
    for id in ["circle8-astar-s1", "akay2023-s1-thetastar-s1", "circle8-prioritized-s1"] {
        let plan = std::fs::read(base.join(format!("{id}.plan.json"))).unwrap();
        assert_eq!(
            plan,
            std::fs::read(dir.path().join(format!("out/{id}.plan.json"))).unwrap(),
            "{id}: the run's plan"
        );
        let report = json(&base.join(format!("{id}.report.json")));
        let digest = report["plan_digest"].as_str().unwrap().to_string();
        assert_eq!(digest, coati_validate::report::digest(&plan), "{id}: the plan its report was made from");
    }
    assert!(recordings_in(&dir.path().join("out")).is_empty(), "nothing regressed, nothing recorded");

    // An output whose directory is missing fails before the first run.
    let missing = dir.path().join("nowhere/summary.md");
    let o = regress(dir.path(), &s, &["--summary", missing.to_str().unwrap()]);
    assert_eq!(code(&o), 2, "{}", stdout(&o));
    let want = format!(
        "--summary {}: the directory {} does not exist",
        missing.display(),
        missing.parent().unwrap().display()
    );
    assert!(stderr(&o).contains(&want) && !stderr(&o).contains("regress: running"), "{}", stderr(&o));

    // A baseline's plan that is not a plan is bad input, named.
    let bad = base.join("akay2023-s1-thetastar-s1.plan.json");
    std::fs::write(&bad, "{\"format\": \"coati-plan/1\", \"scenario\": \"akay2023-s1\", \"robots\": []}").unwrap();
    let o = regress(dir.path(), &s, &[]);
    assert_eq!(code(&o), 2, "{}", stdout(&o));
    assert!(stderr(&o).contains("akay2023-s1-thetastar-s1.plan.json: "), "{}", stderr(&o));
}

#[test]
fn a_regressed_run_is_recorded_beside_its_baseline_and_the_summary_names_both() {
    let dir = tempdir();
    let s = suite(dir.path());
    let real = bless_and_make_circle8_regress(dir.path(), &s);
    let summary = dir.path().join("summary.md");
    let o = regress(dir.path(), &s, &["--summary", summary.to_str().unwrap()]);
    assert_eq!(code(&o), 1, "{}", stdout(&o));
    let out = dir.path().join("out");
    assert_eq!(
        recordings_in(&out),
        ["circle8-astar-s1.baseline.rrd", "circle8-astar-s1.rrd"],
        "only the regressed run"
    );
    let text = stdout(&o);
    let (cur, base) = (out.join("circle8-astar-s1.rrd"), out.join("circle8-astar-s1.baseline.rrd"));
    assert!(
        text.contains(&format!(
            "    recordings: {} (this run) and {} (the baseline's); open both together: rerun {} {}\n",
            cur.display(),
            base.display(),
            cur.display(),
            base.display()
        )),
        "{text}"
    );
    assert!(!text.contains("note:"), "the baseline's run is reproduced exactly: {text}");

    let md = std::fs::read_to_string(&summary).unwrap();
    assert!(md.starts_with("## coati regress: 1 run regressed\n\n"), "{md}");
    assert!(md.contains("| runs | pass | improved | regressed |\n|---:|---:|---:|---:|\n| 5 | 4 | 0 | 1 |\n"), "{md}");
    assert!(
        md.contains(&format!(
            "| `circle8-astar-s1` | contacts robot_robot: 1 -> {real} | – | `circle8-astar-s1.rrd` (this run)<br>`circle8-astar-s1.baseline.rrd` (the baseline's) |\n"
        )),
        "{md}"
    );
    let baselines = dir.path().join("baselines");
    assert!(
        md.contains(&format!(
            "cargo run --release -- regress --suite {s} --baseline {} --only circle8-astar-s1\nrerun recordings/regress/circle8-astar-s1.rrd recordings/regress/circle8-astar-s1.baseline.rrd\n",
            baselines.display()
        )),
        "{md}"
    );
    let scenario = root().join("scenarios/circle8.toml");
    assert!(
        md.contains(&format!(
            "cargo run --release -- plan {0} --planner astar --seed 1 -o circle8-astar-s1.plan.json && cargo run --release -- sim {0} --plan circle8-astar-s1.plan.json --report circle8-astar-s1.report.json\n",
            scenario.display()
        )),
        "{md}"
    );
    assert!(md.contains("| `akay2023-s1-prioritized-s1` | pass | 0/0/0/0 |"), "every run, folded: {md}");

    // The pair: one recording for the viewer (same application and recording id), each side
    // under its root, the comparison on the current side.
    let (c, b) = (crate::record::Recording::read(&cur), crate::record::Recording::read(&base));
    let (c_store, b_store) = (c.store.clone().unwrap(), b.store.clone().unwrap());
    assert_eq!(c_store, b_store, "the two files are one recording in the viewer");
    assert_eq!(c_store.0, "coati-regress");
    assert!(c_store.1.starts_with("circle8-astar-s1-"), "{c_store:?}");
    assert!(c.entities().iter().all(|e| e.starts_with("/current/") || *e == "/comparison"), "{:?}", c.entities());
    assert!(b.entities().iter().all(|e| e.starts_with("/baseline/")), "{:?}", b.entities());
    for (rec, root) in [(&c, "/current"), (&b, "/baseline")] {
        for entity in ["world/robots", "world/contacts", "metrics/clearance/robot", "metrics/min_clearance", "report"] {
            assert!(rec.chunks.contains_key(&format!("{root}/{entity}")), "{root}/{entity}");
        }
        assert!(rec.blueprints >= 1 && rec.activations >= 1, "{root}: the comparison layout comes with each file");
        // Its two maps: each shows its side's trails and contact markers up to the cursor.
        for side in ["baseline", "current"] {
            for path in ["world/trails", "world/contacts"] {
                let key = format!("/ViewContents/overrides/{side}/{path}/visualizers");
                assert!(rec.blueprint.keys().any(|p| p.ends_with(&key)), "{root}: the map of {side} draws {path}");
            }
        }
        // As many contact markers as the run's episodes: the baseline's plan is the same as
        // this run's here, and so is its run.
        let markers: Vec<(i64, Vec<rerun::components::Position2D>)> =
            rec.temporal(&format!("{root}/world/contacts"), rerun::Points2D::descriptor_positions().component);
        assert_eq!(markers.iter().map(|(_, m)| m.len() as u64).sum::<u64>(), real, "{root}");
        assert_eq!(
            rec.series_names(&format!("{root}/metrics/min_clearance")),
            [format!("{}: smallest to robots", &root[1..])]
        );
    }
    let report = json(&out.join("circle8-astar-s1.report.json"));
    let rows = c.scalars("/current/metrics/min_clearance");
    assert_eq!(rows.len() as u64, report["steps_simulated"].as_u64().unwrap() + 1, "a row per step");
    let lowest = rows.iter().map(|(_, v)| v[0]).fold(f64::INFINITY, f64::min);
    let reported = report["min_clearance"]["robot_robot"].as_f64().unwrap();
    assert!((lowest - reported).abs() < 1e-6, "the smallest of the rows is the report's minimum: {lowest} {reported}");
    let doc: Vec<rerun::components::Text> = c.all("/comparison", rerun::TextDocument::descriptor_text().component);
    let doc = doc[0].as_str();
    assert!(doc.starts_with("# circle8-astar-s1: REGRESSED\n"), "{doc}");
    assert!(doc.contains(&format!("- **worse:** contacts robot_robot: 1 -> {real}\n")), "{doc}");
    assert!(doc.contains("the left side is the run the baseline was blessed from"), "{doc}");
    assert!(doc.contains(&format!("| contacts r/s/d/w | 1/0/0/0 | {real}/0/0/0 |")), "{doc}");
    let names: Vec<rerun::components::Name> = c.all("/__properties", rerun::RecordingInfo::descriptor_name().component);
    assert_eq!(names[0].as_str(), "circle8-astar-s1: baseline and this run");

    // Once it passes again, its recordings go: the directory holds this run's only. The
    // bless itself says nothing of plans missing: it writes them.
    let o = regress(dir.path(), &s, &["--bless"]);
    assert_eq!(code(&o), 0);
    assert!(!stdout(&o).contains("note:"), "{}", stdout(&o));
    let o = regress(dir.path(), &s, &[]);
    assert_eq!(code(&o), 0, "{}", stdout(&o));
    assert!(recordings_in(&out).is_empty(), "{:?}", recordings_in(&out));
}

#[test]
fn rrd_none_records_nothing_and_all_records_every_run() {
    let dir = tempdir();
    let s = suite(dir.path());
    bless_and_make_circle8_regress(dir.path(), &s);
    let out = dir.path().join("out");
    let o = regress(dir.path(), &s, &["--rrd", "none"]);
    assert_eq!(code(&o), 1, "{}", stdout(&o));
    assert!(recordings_in(&out).is_empty(), "{:?}", recordings_in(&out));
    assert!(!stdout(&o).contains("recordings:"), "{}", stdout(&o));
    let o = regress(dir.path(), &s, &["--rrd", "all"]);
    assert_eq!(code(&o), 1, "{}", stdout(&o));
    assert_eq!(
        recordings_in(&out),
        [
            "akay2023-s1-prioritized-s1.rrd",
            "akay2023-s1-thetastar-s1.rrd",
            "circle8-astar-s1.baseline.rrd",
            "circle8-astar-s1.rrd",
            "circle8-prioritized-s1.rrd",
            "corridor-swap-astar-s1.rrd",
        ]
    );
    // A run that passed is recorded on its own, as `coati sim` records it.
    let r = crate::record::Recording::read(&out.join("corridor-swap-astar-s1.rrd"));
    assert_eq!(r.store.as_ref().unwrap().0, "coati");
    assert!(r.entities().contains(&"/world/robots"), "{:?}", r.entities());
    assert!(names(&out).iter().all(|n| !n.starts_with('.')), "no temporary file: {:?}", names(&out));
}

#[test]
fn a_baseline_without_its_plan_still_compares_and_says_its_recording_needs_a_new_bless() {
    let dir = tempdir();
    let s = suite(dir.path());
    let real = bless_and_make_circle8_regress(dir.path(), &s);
    let plan = dir.path().join("baselines/circle8-astar-s1.plan.json");
    std::fs::remove_file(&plan).unwrap();
    let summary = dir.path().join("summary.md");
    let o = regress(dir.path(), &s, &["--summary", summary.to_str().unwrap()]);
    assert_eq!(code(&o), 1, "{}{}", stdout(&o), stderr(&o));
    let note = format!(
        "{}: the baseline has no plan beside it (it was blessed before baselines kept their plans), so the recording of the baseline's run cannot be made until it is blessed again (coati regress --bless)",
        plan.display()
    );
    let text = stdout(&o);
    assert!(text.contains(&format!("worse: contacts robot_robot: 1 -> {real}")), "{text}");
    assert!(text.contains(&format!("    note: {note}\n")), "{text}");
    let out = dir.path().join("out");
    assert_eq!(recordings_in(&out), ["circle8-astar-s1.rrd"], "this run's recording, on its own");
    let md = std::fs::read_to_string(&summary).unwrap();
    assert!(md.contains(&format!("- {note}\n")), "{md}");
    assert!(md.contains("| `circle8-astar-s1.rrd` (this run) |"), "{md}");
}

#[test]
fn merge_appends_the_night_to_the_history_and_draws_each_run() {
    let dir = tempdir();
    let s = suite(dir.path());
    bless_and_make_circle8_regress(dir.path(), &s);
    let mut parts = Vec::new();
    for k in 1..=2 {
        let p = dir.path().join(format!("shard{k}.json"));
        let o = regress(dir.path(), &s, &["--shard", &format!("{k}/2"), "--results", p.to_str().unwrap()]);
        assert!(code(&o) <= 1, "{}", stderr(&o));
        parts.push(p.to_str().unwrap().to_string());
    }
    let history = dir.path().join("history.jsonl");
    let plots = dir.path().join("trend");
    let merge = |date: &str, commit: &str, extra: &[&str]| {
        let merged = dir.path().join("merged.json");
        let mut args = vec!["merge", &parts[0], &parts[1], "--results", merged.to_str().unwrap()];
        args.extend(["--history", history.to_str().unwrap(), "--date", date, "--commit", commit]);
        args.extend(extra);
        coati_in(dir.path(), &args)
    };
    let summary = dir.path().join("summary.md");
    let o = merge("2026-12-16", "aaa111", &["--summary", summary.to_str().unwrap()]);
    assert_eq!(code(&o), 1, "a regression is still a regression: {}", stderr(&o));
    assert!(stdout(&o).contains("history: night 2026-12-16 (5 runs) appended to"), "{}", stdout(&o));
    let md = std::fs::read_to_string(&summary).unwrap();
    assert!(md.starts_with("## coati merge: 1 run regressed\n\n"), "{md}");
    assert!(md.contains("| 5 | 4 | 0 | 1 |"), "{md}");
    assert!(
        md.contains("`circle8-astar-s1.rrd` (this run) and `circle8-astar-s1.baseline.rrd` (the baseline's) in the output of shard 1/2"),
        "{md}"
    );
    // Where the baselines are here to tell (merge runs from the repository's root), one
    // without its plan gets the note, and only this run's recording is named.
    let empty_baselines = dir.path().join("empty-baselines");
    std::fs::create_dir_all(&empty_baselines).unwrap();
    let o = coati_in(
        dir.path(),
        &[
            "merge",
            &parts[0],
            &parts[1],
            "--results",
            dir.path().join("m3.json").to_str().unwrap(),
            "--baseline",
            empty_baselines.to_str().unwrap(),
            "--summary",
            dir.path().join("s3.md").to_str().unwrap(),
        ],
    );
    assert_eq!(code(&o), 1, "{}", stderr(&o));
    let md = std::fs::read_to_string(dir.path().join("s3.md")).unwrap();
    assert!(md.contains("| `circle8-astar-s1.rrd` (this run) in the output of shard 1/2 |\n"), "{md}");
    assert!(
        md.contains(&format!(
            "- {}: the baseline has no plan beside it",
            empty_baselines.join("circle8-astar-s1.plan.json").display()
        )),
        "{md}"
    );
    assert!(!md.contains("circle8-astar-s1.baseline.rrd"), "{md}");
    let o = merge("2026-12-17", "bbb222", &["--plot", plots.to_str().unwrap()]);
    assert_eq!(code(&o), 1, "{}", stderr(&o));
    let text = std::fs::read_to_string(&history).unwrap();
    let lines: Vec<serde_json::Value> = text.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(lines.len(), 10, "one line per night and run");
    let first = &lines[0];
    assert_eq!(first["format"], "coati-history/1");
    assert_eq!((first["date"].as_str(), first["commit"].as_str()), (Some("2026-12-16"), Some("aaa111")));
    assert_eq!(first["run"], "circle8-astar-s1");
    assert_eq!(first["status"], "regressed");
    assert_eq!(
        first["contacts"]["robot_robot"],
        json(&dir.path().join("out/circle8-astar-s1.report.json"))["contacts"]["robot_robot"]
    );
    assert_eq!(lines[5]["date"], "2026-12-17");
    // The same night again replaces its lines.
    let o = merge("2026-12-17", "ccc333", &[]);
    assert!(stdout(&o).contains("replacing the 5 of its earlier run"), "{}", stdout(&o));
    let text = std::fs::read_to_string(&history).unwrap();
    assert_eq!(text.lines().count(), 10);
    assert_eq!(text.lines().filter(|l| l.contains("\"ccc333\"")).count(), 5);
    // One figure per run, each with both nights.
    let svgs = names(&plots);
    assert_eq!(svgs.len(), 5, "{svgs:?}");
    assert!(svgs.contains(&"circle8-astar-s1.svg".to_string()), "{svgs:?}");
    let svg = std::fs::read_to_string(plots.join("circle8-astar-s1.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("2026-12-16") && svg.contains("2026-12-17"), "dated nights");
    assert!(svg.contains("contact episodes per kind") && svg.contains("minimum clearance per kind"), "both panels");
    let (t2, baselines) = (dir.path().join("t2"), dir.path().join("baselines"));
    let o = coati_in(
        dir.path(),
        &[
            "trend",
            history.to_str().unwrap(),
            "--plot",
            t2.to_str().unwrap(),
            "--baseline",
            baselines.to_str().unwrap(),
        ],
    );
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert!(
        stdout(&o).contains(&format!(
            "trend: 5 runs over 2 nights drawn in {}, 5 with the gate of their baseline in {}",
            t2.display(),
            baselines.display()
        )),
        "{}",
        stdout(&o)
    );
    // With its baseline, a figure draws the gate: dashes, and the title says so.
    let gated = std::fs::read_to_string(t2.join("circle8-astar-s1.svg")).unwrap();
    assert!(gated.contains("dashed: the gate of the committed baseline") && !svg.contains("dashed"), "{gated}");
    let paths = |s: &str| s.matches("<polyline").count();
    assert!(paths(&gated) > paths(&svg) + 10, "{} dashes and lines, {} without the gate", paths(&gated), paths(&svg));

    // The same inputs give the same bytes: the summary, the history (the last night merged
    // again with its commit), the figures.
    let md_before = std::fs::read(&summary).unwrap();
    let history_before = std::fs::read(&history).unwrap();
    let o = merge("2026-12-17", "ccc333", &[]);
    assert_eq!(code(&o), 1, "{}", stderr(&o));
    assert_eq!(std::fs::read(&history).unwrap(), history_before);
    let again = coati_in(
        dir.path(),
        &[
            "merge",
            &parts[0],
            &parts[1],
            "--results",
            dir.path().join("m2.json").to_str().unwrap(),
            "--summary",
            dir.path().join("s2.md").to_str().unwrap(),
        ],
    );
    assert_eq!(code(&again), 1);
    assert_eq!(std::fs::read(dir.path().join("s2.md")).unwrap(), md_before, "the summary");
    let t3 = dir.path().join("t3");
    let o = coati_in(
        dir.path(),
        &[
            "trend",
            history.to_str().unwrap(),
            "--plot",
            t3.to_str().unwrap(),
            "--baseline",
            baselines.to_str().unwrap(),
        ],
    );
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    for svg in names(&t3) {
        assert_eq!(std::fs::read(t3.join(&svg)).unwrap(), std::fs::read(t2.join(&svg)).unwrap(), "{svg}");
    }

    // An empty history has nothing to draw: an error, no figure.
    let empty = dir.path().join("empty.jsonl");
    std::fs::write(&empty, "").unwrap();
    let o =
        coati_in(dir.path(), &["trend", empty.to_str().unwrap(), "--plot", dir.path().join("t4").to_str().unwrap()]);
    assert_eq!(code(&o), 2);
    assert!(
        stderr(&o).contains("empty.jsonl: the history has no night to draw; append nights with coati merge --history"),
        "{}",
        stderr(&o)
    );
    assert!(!dir.path().join("t4").exists());

    // A foreign or broken history is bad input, with its line and column, and is left as it is.
    let results = dir.path().join("merged.json");
    std::fs::copy(&results, &history).unwrap();
    let o = merge("2026-12-18", "ddd", &[]);
    assert_eq!(code(&o), 2);
    assert!(
        stderr(&o).contains("history.jsonl:1:1: format is \"coati-regress/2\"; expected \"coati-history/1\""),
        "{}",
        stderr(&o)
    );
    let mut broken = text.clone();
    broken.push_str("{\"format\": \"coati-history/1\", \"date\": \"2026-12-18\"\n");
    std::fs::write(&history, &broken).unwrap();
    let o = merge("2026-12-18", "ddd", &[]);
    assert_eq!(code(&o), 2);
    assert!(stderr(&o).contains("history.jsonl:11:"), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&history).unwrap(), broken, "untouched");
    let o = merge("18.12.2026", "ddd", &[]);
    assert_eq!(code(&o), 2);
    assert!(stderr(&o).contains("--date \"18.12.2026\": expected a date YYYY-MM-DD"), "{}", stderr(&o));
}
