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
        "38d3fae43bda428d861d44aebdfca5078184dce6953334a26af6db53225715ed",
    ),
    (
        "seed12",
        "astar",
        "e70652a12089899ea0a9b1ee130d2748300edac51fc77737d254c6d4d335c465",
        "af1029719c40fb02a8308e1d4ff9f148d55f0237906baa0d4aee0607b901b696",
    ),
    (
        "akay2023-s1",
        "coa",
        "9d6f5d877474a7b892b177537ab5c3a1e9f6a365bd8677676117483fda5a5cff",
        "d709c045919eef5fd0c70e2ddd0360916c42291e34c1ebbd73e26f97dd4b9d0f",
    ),
    (
        "akay2023-s1",
        "astar",
        "bec00d54d3e2ddcf4c69309b27d74891639d1268bb571ef8c3bfd9d0e13fb1d9",
        "72024cf54cf1e73845355561d7b224813c7fa857a35b96cb7f8d77c7783d7649",
    ),
    (
        "akay2023-s2",
        "coa",
        "6e142b00c71535e1d9e97b4da8d46d9b9d88bb05825c5e8973ec03aef4810322",
        "be7ed24367fc281cbcc191df02eabde3e8a1dbb4b0bb2a13eed44983c126d96f",
    ),
    (
        "akay2023-s2",
        "astar",
        "fabd853565924a0dd906b0cc3aed8660d54ebcae0e741c3613ece0e0bdf6d06c",
        "652ef608981d01243881fa4f4dc7bfec7ae819471e9ce006aafd6e2ff315cb15",
    ),
    (
        "circle8",
        "coa",
        "c864807db66305f53c3ec7c07569aeb143538aa571410fe266397ee143eb1ec0",
        "de196f7132381df988ea676bd7e3aab2fb8c4f52b678608105894577cd3f5a3b",
    ),
    (
        "circle8",
        "astar",
        "3b9944ad1d1ba371533bc0445324f08746756297b50d07890d65156948613497",
        "b65fb3897faab4dcc9f86ddf4a01d55b120727f01d5ea3449000e1633b481fbd",
    ),
    (
        "corridor-swap",
        "coa",
        "b2ef8be5bf0c16e09e58fd79ea933cc54b450760b350c170a74a37b1167871a1",
        "96d8a1ae3f3a3b965b1d591ff73a91eaa8b6043167787136b20ff8fb6cbc4557",
    ),
    (
        "corridor-swap",
        "astar",
        "0aa0690a55418b708f205d13fc3c3d5e98bf23888cd3ea31517a7e0716dce254",
        "352f9223f1762d019e26564b427a137f6316848534266a70efda92b831f2a42a",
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
