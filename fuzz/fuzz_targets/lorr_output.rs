//! A League of Robot Runners output file on any text: read and replayed on the bundled maze
//! (32 x 32), its problems or its replay, never a panic. A path string that parses reads to
//! runs whose ticks add up to what the replay covers, every replayed state is on the map, and
//! each robot moves at most one cell per tick.
#![no_main]

use coati_model::lorr::{self, LorrPaths, paths};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    // Any string as a path string alone.
    if let Ok(p) = paths::parse_path(&text) {
        assert_eq!(p.ticks(), p.runs.iter().map(|r| r.ticks as u64).sum::<u64>());
    }
    for which in [LorrPaths::Actual, LorrPaths::Planner] {
        match lorr::read_output(&text, "fuzz.json", which, 32, 32) {
            Ok(r) => {
                assert_eq!(r.replay.robots.len(), r.output.paths.len());
                for states in &r.replay.robots {
                    assert_eq!(states.len(), r.replay.ticks + 1);
                    for w in states.windows(2) {
                        let (a, b) = (w[0].cell, w[1].cell);
                        assert!(a.0 < 32 && a.1 < 32 && b.0 < 32 && b.1 < 32);
                        assert!(a.0.abs_diff(b.0) + a.1.abs_diff(b.1) <= 1, "a jump from {a:?} to {b:?}");
                        assert!(w[1].orientation < 4);
                    }
                }
                assert!(r.replay.notes.len() <= 8);
            }
            Err(e) => {
                assert!(!e.problems.is_empty(), "an error without a problem");
                assert!(e.problems.len() <= coati_model::mapf::MAX_PROBLEMS + 1);
                let _ = e.to_string();
            }
        }
    }
});
