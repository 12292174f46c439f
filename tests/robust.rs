//! `coati robust`: a trial repeats alone with `coati sim --trial`, shards merge into the
//! bytes of one machine whatever the threads, the `adg` policy keeps collision-free plans
//! collision-free under delays, bad noise options name themselves and their fix, `--plot`
//! draws both policies, and a suite entry with trials regresses only beyond its interval.

use crate::common::*;
use std::path::Path;

/// Plans `scenario` with `planner` (seed 1) into `dir/NAME.plan.json`.
fn plan(dir: &Path, scenario: &str, planner: &str, name: &str) -> String {
    let out = dir.join(format!("{name}.plan.json")).display().to_string();
    let o = coati(&["plan", scenario, "--planner", planner, "-o", &out]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    out
}

fn robust(args: &[&str]) -> std::process::Output {
    coati(&[&["robust"], args].concat())
}

#[test]
fn trial_k_of_a_batch_is_repeated_by_sim_trial_k() {
    let dir = tempdir();
    let sc = scenario("akay2023-s1").display().to_string();
    let p = plan(dir.path(), &sc, "astar", "a");
    let report = dir.path().join("robust.json").display().to_string();
    let noise = ["--delay", "0.05:1-5", "--actuation-noise", "0.05", "--seed", "7"];
    let o = robust(
        &[&[sc.as_str(), "--plan", &p, "--trials", "12", "--max-risk", "1", "--report", &report], &noise[..]].concat(),
    );
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let r = json(Path::new(&report));
    assert_eq!(r["format"], "coati-robust/1");
    assert_eq!(r["trials"], 12);
    let worst = &r["worst_trial"];
    let k = worst["index"].as_u64().unwrap();
    let digest_of = |k: u64| {
        let out = dir.path().join(format!("t{k}.json")).display().to_string();
        let o = coati(
            &[&["sim", sc.as_str(), "--plan", &p, "--no-rrd", "--trial", &k.to_string(), "--report", &out], &noise[..]]
                .concat(),
        );
        assert!(code(&o) <= 1, "{}", stderr(&o));
        let t = json(Path::new(&out));
        assert_eq!(t["execution"]["trial"]["index"], k);
        assert_eq!(t["execution"]["trial"]["seed"], 7);
        t["trace_digest"].as_str().unwrap().to_string()
    };
    assert_eq!(digest_of(k), worst["digest"].as_str().unwrap());
    // The next trial is another run, and the ideal run is neither.
    let other = digest_of((k + 1) % 12);
    assert_ne!(other, worst["digest"].as_str().unwrap());
    assert_ne!(other, r["ideal"]["digest"].as_str().unwrap());
    // The worst trial has the lowest clearance of the batch: its 1% quantile.
    assert_eq!(worst["min_clearance"], r["min_clearance"]["min"]);
}

#[test]
fn shards_merge_into_the_bytes_of_one_machine_on_any_number_of_threads() {
    let dir = tempdir();
    let d = dir.path();
    let sc = scenario("akay2023-s1").display().to_string();
    let p = plan(d, &sc, "thetastar", "t");
    let base = [sc.as_str(), "--plan", &p, "--trials", "18", "--delay", "0.05:1-5", "--obstacle-jitter", "2:0.1"];
    let one = |threads: &str, name: &str| {
        let out = d.join(name).display().to_string();
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_coati"))
            .args([&["robust"], &base[..], &["--report", &out]].concat())
            .env("RAYON_NUM_THREADS", threads)
            .current_dir(root())
            .output()
            .unwrap();
        assert!(code(&o) <= 1, "{}", stderr(&o));
        std::fs::read(&out).unwrap()
    };
    let whole = one("2", "whole.json");
    assert_eq!(one("1", "single.json"), whole, "one thread and two differ");
    let mut shards = Vec::new();
    for k in 1..=3 {
        let out = d.join(format!("shard{k}.json")).display().to_string();
        let o = robust(&[&base[..], &["--shard", &format!("{k}/3"), "--results", &out]].concat());
        assert_eq!(code(&o), 0, "{}", stderr(&o));
        assert_eq!(json(Path::new(&out))["outcomes"].as_array().unwrap().len(), 6);
        shards.push(out);
    }
    let merged = d.join("merged.json").display().to_string();
    // In any order.
    let o = coati(&["merge", &shards[2], &shards[0], &shards[1], "--results", &merged]);
    assert!(code(&o) <= 1, "{}", stderr(&o));
    assert_eq!(std::fs::read(&merged).unwrap(), whole);
    // A missing shard is named, not merged.
    let o = coati(&["merge", &shards[0], &shards[1], "--results", &merged]);
    assert_eq!(code(&o), 2);
    assert!(stderr(&o).contains("6 of 18 trials are in no shard (trial 2, 5, 8, 11, 14, ...)"), "{}", stderr(&o));
}

#[test]
fn adg_keeps_collision_free_plans_collision_free_under_delays_and_never_deadlocks() {
    let dir = tempdir();
    let d = dir.path();
    let (mut plans, mut time_hit, mut trials) = (0, 0, 0);
    for seed in 1..=12 {
        let sc = d.join(format!("g{seed}.toml")).display().to_string();
        let o =
            coati(&["gen", "--robots", "10", "--static", "4", "--world", "45", "--seed", &seed.to_string(), "-o", &sc]);
        assert_eq!(code(&o), 0, "{}", stderr(&o));
        let p = d.join(format!("g{seed}.plan.json")).display().to_string();
        if code(&coati(&["plan", &sc, "--planner", "prioritized", "-o", &p])) != 0 {
            continue;
        }
        let ideal = d.join(format!("g{seed}.report.json")).display().to_string();
        let o = coati(&["sim", &sc, "--plan", &p, "--no-rrd", "--report", &ideal]);
        assert!(code(&o) <= 1, "{}", stderr(&o));
        if json(Path::new(&ideal))["contacts"]["robot_robot"] != 0 {
            continue;
        }
        plans += 1;
        let run = |policy: &str| {
            let out = d.join(format!("g{seed}-{policy}.json")).display().to_string();
            let o = robust(&[
                &sc,
                "--plan",
                &p,
                "--policy",
                policy,
                "--trials",
                "10",
                "--delay",
                "0.05:1-5",
                "--max-risk",
                "1",
                "--report",
                &out,
            ]);
            assert_eq!(code(&o), 0, "{}", stderr(&o));
            json(Path::new(&out))
        };
        let adg = run("adg");
        assert_eq!(adg["contact_by_kind"]["robot_robot"]["count"], 0, "world {seed}: {adg}");
        assert_eq!(adg["all_arrived"]["count"], 10, "world {seed}: a robot waited for good");
        time_hit += run("time")["contact_by_kind"]["robot_robot"]["count"].as_u64().unwrap();
        trials += 10;
    }
    assert!(plans >= 10, "only {plans} of 12 generated plans were collision-free once");
    // The same delays on the plan's clock make robots touch: the guarantee is adg's.
    assert!(time_hit * 4 > trials, "time policy: robot contacts in {time_hit} of {trials} trials");
}

#[test]
fn the_exit_code_follows_max_risk() {
    let dir = tempdir();
    let sc = scenario("akay2023-s1").display().to_string();
    let p = plan(dir.path(), &sc, "astar", "a");
    let base = [sc.as_str(), "--plan", &p, "--trials", "4", "--delay", "0.05:1-5"];
    // The A* plan touches in its ideal run, so in every trial.
    let o = robust(&base);
    assert_eq!(code(&o), 1, "{}", stderr(&o));
    assert!(stdout(&o).contains("any contact            100.00%"), "{}", stdout(&o));
    assert!(stdout(&o).contains("verdict: FAIL"), "{}", stdout(&o));
    let o = robust(&[&base[..], &["--max-risk", "1"]].concat());
    assert_eq!(code(&o), 0, "{}", stderr(&o));
}

#[test]
fn bad_noise_options_are_named_with_their_fix() {
    let sc = scenario("akay2023-s1").display().to_string();
    // No plan is read before the options are: a missing plan file would be another error.
    let cases: [(&[&str], &str); 5] = [
        (&["--delay", "1.5:1-5"], "--delay <P:MIN-MAX>': the probability must be between 0 and 1, got 1.5"),
        (&["--delay", "0.1"], "write it P:MIN-MAX, e.g. 0.02:1-5"),
        (&["--delay", "0.1:5-2"], "the stop must last 1 to 1000000 steps with MIN <= MAX, got 5-2"),
        (&["--obstacle-jitter", "2:1.5"], "the speed factor F must be at least 0 and below 1, got 1.5"),
        (&["--max-risk", "2"], "--max-risk: must be a share of trials between 0 and 1, got 2"),
    ];
    for (args, message) in cases {
        let o = robust(&[&[sc.as_str(), "--plan", "missing.plan.json"], args].concat());
        assert_eq!(code(&o), 2, "{args:?}");
        assert!(stderr(&o).contains(message), "{args:?}: {}", stderr(&o));
    }
    let dir = tempdir();
    let p = plan(dir.path(), &sc, "astar", "a");
    let o = robust(&[&sc, "--plan", &p, "--actuation-noise=-0.1"]);
    assert_eq!(code(&o), 2);
    assert!(
        stderr(&o).contains("--actuation-noise: must be a non-negative number (a fraction of max_speed), got -0.1"),
        "{}",
        stderr(&o)
    );
    let o = coati(&["compare", &sc, "--planner", "astar:delay=0.1:1-5", "--runs", "1"]);
    assert_eq!(code(&o), 2);
    assert!(
        stderr(&o).contains("compare executes the ideal run; noise options belong to coati robust"),
        "{}",
        stderr(&o)
    );
    let o = coati(&["sim", &sc, "--plan", &p, "--no-rrd", "--start-noise=-1", "--trial", "3"]);
    assert_eq!(code(&o), 2);
    assert!(stderr(&o).contains("--start-noise: must be a non-negative number of map units, got -1"), "{}", stderr(&o));
}

#[test]
fn plot_draws_the_share_with_a_contact_against_the_delay_for_both_policies() {
    let dir = tempdir();
    let sc = scenario("akay2023-s1").display().to_string();
    let p = plan(dir.path(), &sc, "astar", "a");
    let figures = dir.path().join("fig").display().to_string();
    let o = robust(&[&sc, "--plan", &p, "--trials", "3", "--max-risk", "1", "--plot", &figures]);
    assert_eq!(code(&o), 2);
    assert!(stderr(&o).contains("--delay <P:MIN-MAX>"), "{}", stderr(&o));
    let o = robust(&[&sc, "--plan", &p, "--trials", "3", "--delay", "0.04:1-5", "--max-risk", "1", "--plot", &figures]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let svg = std::fs::read_to_string(Path::new(&figures).join("akay2023-s1-astar-risk-vs-delay.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains(">\ntime\n<") && svg.contains(">\nadg\n<"), "{svg}");
    assert!(svg.contains("contact in 3 trials, stops of 1-5 steps"), "{svg}");
}

#[test]
fn a_suite_entry_with_trials_regresses_only_beyond_its_interval() {
    let dir = tempdir();
    let d = dir.path();
    let text = format!(
        "[[run]]\nscenario = \"{}\"\nplanner = \"thetastar\"\ntrials = 20\noptions = {{ delay = \"0.05:1-5\", policy = \"adg\" }}\n",
        scenario("akay2023-s1").display()
    );
    let suite = write(d, "suite.toml", &text);
    let baselines = d.join("baselines").display().to_string();
    let out = d.join("out").display().to_string();
    let regress = |extra: &[&str]| {
        coati(
            &[&["regress", "--suite", &suite, "--baseline", &baselines, "--out", &out, "--no-timings"], extra].concat(),
        )
    };
    // No robust baseline yet: exit 2 naming the file and the fix.
    let o = regress(&[]);
    assert_eq!(code(&o), 2);
    assert!(stderr(&o).contains("create the baselines with coati regress --bless"), "{}", stderr(&o));
    let o = regress(&["--bless"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let path = Path::new(&baselines).join("akay2023-s1-thetastar-s1.robust.json");
    let blessed = json(&path);
    assert_eq!(blessed["format"], "coati-robust/1");
    assert_eq!(blessed["trials"], 20);
    assert_eq!(blessed["options"]["policy"], "adg");
    let (count, high) = (blessed["contact"]["count"].as_u64().unwrap(), blessed["contact"]["high"].as_f64().unwrap());
    assert!(count > 0, "the theta* plan under delays should touch: {blessed}");
    // The same run compares equal; a run's robust report is in the results.
    let o = regress(&[]);
    assert_eq!(code(&o), 0, "{}", stdout(&o));
    let results = json(&Path::new(&out).join("results.json"));
    assert_eq!(results["runs"][0]["robust"]["contact"]["count"], count);
    // A baseline whose share and interval lie below the new one's: a regression, named.
    let mut lower = blessed.clone();
    lower["contact"] = serde_json::json!({ "count": 0, "share": 0.0, "low": 0.0, "high": 0.0 });
    std::fs::write(&path, serde_json::to_string_pretty(&lower).unwrap()).unwrap();
    let o = regress(&[]);
    assert_eq!(code(&o), 1, "{}", stdout(&o));
    assert!(stdout(&o).contains("worse: robust: trials with a contact: 0.00% [0.00%, 0.00%] -> "), "{}", stdout(&o));
    // One whose interval overlaps the new one's: noise, not a regression.
    let mut overlapping = blessed.clone();
    overlapping["contact"]["low"] = serde_json::json!(high * 0.99);
    overlapping["contact"]["high"] = serde_json::json!(1.0);
    std::fs::write(&path, serde_json::to_string_pretty(&overlapping).unwrap()).unwrap();
    let o = regress(&[]);
    assert_eq!(code(&o), 0, "{}", stdout(&o));
}

#[test]
fn a_signal_stops_the_trials_and_writes_nothing() {
    let dir = tempdir();
    let sc = scenario("seed12").display().to_string();
    let p = plan(dir.path(), &sc, "prioritized", "p");
    let report = dir.path().join("robust.json").display().to_string();
    let args = ["robust", &sc, "--plan", &p, "--trials", "100000", "--delay", "0.05:1-5", "--report", &report];
    let mut running = Running::start(&root(), &args);
    running.wait_for("100000 trials of");
    running.signal("INT");
    let (code, _, err) = running.finish();
    assert_eq!(code, 130, "{err}");
    assert!(err.contains("interrupted by SIGINT while executing"), "{err}");
    assert!(err.contains("nothing was written"), "{err}");
    assert!(!Path::new(&report).exists());
}
