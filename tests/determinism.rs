//! Determinism pinned: the plan digest and the trace digest of each bundled scenario's
//! default plans (`coati run` with its default planners, seed 1), as literal values. Two
//! runs in one process cannot see a change that moves both; these values can. A change
//! that moves one says so here, in the same commit, with the reason.

use crate::common::*;

/// (scenario, planner, plan digest, trace digest).
const PINNED: [(&str, &str, &str, &str); 10] = [
    (
        "seed12",
        "coa",
        "b53697b885c72554707c66cc59cbf15b79613c6377d1a7eb3afcc746be056f5a",
        "0e4bba9f107cb1f5cd56d4c927ce726384363ed92a7d49a1a4b9208abf3f9247",
    ),
    (
        "seed12",
        "astar",
        "e70652a12089899ea0a9b1ee130d2748300edac51fc77737d254c6d4d335c465",
        "e2ccc37bd55a12c32ee50f4cc745d68f718153360cf066bcff7c28f4d4662d4c",
    ),
    (
        "akay2023-s1",
        "coa",
        "9d6f5d877474a7b892b177537ab5c3a1e9f6a365bd8677676117483fda5a5cff",
        "bf74e8ad57f90d1ff00d91066d78a1ff0fc4eccd2b712c1fd45638daef487315",
    ),
    (
        "akay2023-s1",
        "astar",
        "bec00d54d3e2ddcf4c69309b27d74891639d1268bb571ef8c3bfd9d0e13fb1d9",
        "c8c708152be042a267a263646f8d53cf84dd49ca34f3cadd09f3bf1dac4af10d",
    ),
    (
        "akay2023-s2",
        "coa",
        "6e142b00c71535e1d9e97b4da8d46d9b9d88bb05825c5e8973ec03aef4810322",
        "ba7631c9d22bbdec6cc872472344e6b46aa0eb386c0b98209fb55c722167ab4c",
    ),
    (
        "akay2023-s2",
        "astar",
        "fabd853565924a0dd906b0cc3aed8660d54ebcae0e741c3613ece0e0bdf6d06c",
        "32b568736443bc1a852d289d6ad57c94e5093804e789d4b4e73e436160b1d189",
    ),
    (
        "circle8",
        "coa",
        "c864807db66305f53c3ec7c07569aeb143538aa571410fe266397ee143eb1ec0",
        "2718b185970ed0f0c48ccfa81f2bf10387ed8bcf62245209398f90c2802d4829",
    ),
    (
        "circle8",
        "astar",
        "3b9944ad1d1ba371533bc0445324f08746756297b50d07890d65156948613497",
        "2956585db243a2f1828bae9f7731fcc2f246911b910baaa895ebbab3e4cc7ca2",
    ),
    (
        "corridor-swap",
        "coa",
        "b2ef8be5bf0c16e09e58fd79ea933cc54b450760b350c170a74a37b1167871a1",
        "7e24a87714588405d18baa4399719083e4b467edba1254476d0d9235ae4d455c",
    ),
    (
        "corridor-swap",
        "astar",
        "0aa0690a55418b708f205d13fc3c3d5e98bf23888cd3ea31517a7e0716dce254",
        "9e7b8bf85a5f8cf03fe8900888f8a1ffdac6bc50505a1252e56bfb220f39b837",
    ),
];

#[test]
fn the_default_plans_of_every_bundled_scenario_have_their_pinned_digests() {
    let dir = tempdir();
    let mut moved = Vec::new();
    for scenario in ["seed12", "akay2023-s1", "akay2023-s2", "circle8", "corridor-swap"] {
        let out = dir.path().join(scenario);
        let o = coati(&["run", self::scenario(scenario).to_str().unwrap(), "--out", out.to_str().unwrap(), "--no-rrd"]);
        assert_eq!(code(&o), 0, "{scenario}: {}", stderr(&o));
        for (_, planner, plan, trace) in PINNED.iter().filter(|p| p.0 == scenario) {
            let report = json(&out.join(format!("{scenario}-{planner}-s1.report.json")));
            for (what, got, want) in [("plan", &report["plan_digest"], plan), ("trace", &report["trace_digest"], trace)]
            {
                if got.as_str() != Some(*want) {
                    moved.push(format!("{scenario} {planner}: {what} digest {got} (pinned {want})"));
                }
            }
        }
    }
    assert!(moved.is_empty(), "digests moved:\n{}", moved.join("\n"));
}

/// The committed baselines' runs executed by `coati sim` on 1, 2 and 4 threads (`--threads`,
/// and `RAYON_NUM_THREADS` without it) give the baseline's trace digest on every count.
/// Both have fewer robots than `PARALLEL_FROM_ROBOTS`, so they step on one thread whatever
/// the count; the next test runs the parallel step.
#[test]
fn the_trace_digests_of_bundled_runs_are_the_same_on_1_2_and_4_threads() {
    let baselines = root().join("scenarios/baselines");
    let dir = tempdir();
    for (scenario, run) in [("gen200", "gen200-prioritized-s1"), ("random-32-32-10-a20", "random-32-32-10-a20-pibt-s1")]
    {
        let pinned = json(&baselines.join(format!("{run}.report.json")))["trace_digest"].as_str().map(str::to_string);
        assert_eq!(pinned.as_ref().map(String::len), Some(64), "{run}: the baseline has a trace digest");
        let plan = baselines.join(format!("{run}.plan.json"));
        let (scenario, plan) = (self::scenario(scenario), plan.display().to_string());
        for (threads, by_option) in [(1, true), (2, true), (4, true), (4, false)] {
            let report = dir.path().join(format!("{run}-{threads}-{by_option}.report.json"));
            let n = threads.to_string();
            let mut args = vec!["sim", scenario.to_str().unwrap(), "--plan", &plan, "--no-rrd"];
            args.extend(["--report", report.to_str().unwrap()]);
            if by_option {
                args.extend(["--threads", &n]);
            }
            let out = std::process::Command::new(env!("CARGO_BIN_EXE_coati"))
                .args(&args)
                .current_dir(root())
                .env("RAYON_NUM_THREADS", if by_option { "3" } else { &n })
                .output()
                .expect("the coati binary runs");
            assert!(code(&out) == 0 || code(&out) == 1, "{run} on {threads}: {}", stderr(&out));
            let digest = json(&report)["trace_digest"].as_str().map(str::to_string);
            assert_eq!(digest, pinned, "{run} on {threads} threads (by option: {by_option})");
        }
    }
}

/// A run large enough to step on the thread pool (600 robots on the warehouse map, PIBT's
/// plan at two steps per cell): rapier's parallel step and the simulator's per-robot work
/// give the same trace digest on 1, 2 and 4 threads, by option and by `RAYON_NUM_THREADS`.
#[test]
fn a_run_on_the_thread_pool_has_the_same_trace_digest_on_1_2_and_4_threads() {
    let robots = 600;
    assert!(robots >= coati_sim::PARALLEL_FROM_ROBOTS, "the run must be large enough for the pool");
    let dir = tempdir();
    let map = root().join("scenarios/mapf/warehouse-20-40-10-2-2.map");
    let (scenario, plan) = (dir.path().join("w.toml"), dir.path().join("w.json"));
    let (scenario, plan) = (scenario.to_str().unwrap(), plan.to_str().unwrap());
    let n = robots.to_string();
    let o = coati(&["gen", "--map", map.to_str().unwrap(), "--robots", &n, "--seed", "4", "-o", scenario]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let o = coati(&["plan", scenario, "--planner", "pibt", "--step-time", "2", "-o", plan]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let mut digests = Vec::new();
    for (threads, by_option) in [(1, true), (2, true), (4, true), (2, false)] {
        let report = dir.path().join(format!("{threads}-{by_option}.report.json"));
        let n = threads.to_string();
        let mut args = vec!["sim", scenario, "--plan", plan, "--no-rrd", "--report", report.to_str().unwrap()];
        if by_option {
            args.extend(["--threads", &n]);
        }
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_coati"))
            .args(&args)
            .env("RAYON_NUM_THREADS", if by_option { "3" } else { &n })
            .output()
            .expect("the coati binary runs");
        assert!(code(&out) == 0 || code(&out) == 1, "{threads} threads: {}", stderr(&out));
        let digest = json(&report)["trace_digest"].as_str().map(str::to_string);
        assert_eq!(digest.as_ref().map(String::len), Some(64), "{threads} threads: a trace digest");
        digests.push((threads, by_option, digest));
    }
    for (threads, by_option, digest) in &digests[1..] {
        assert_eq!(digest, &digests[0].2, "{threads} threads (by option: {by_option}) against 1");
    }
}
