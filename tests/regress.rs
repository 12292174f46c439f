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
