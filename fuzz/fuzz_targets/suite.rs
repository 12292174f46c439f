//! `suite::parse` on any text, and `Shard::parse` on short lines: no panic, and a suite
//! that parses expands into numbered runs with distinct ids that every sharding splits
//! into disjoint slices covering the suite.
#![no_main]

use coati_validate::suite::{self, Shard};
use libfuzzer_sys::fuzz_target;
use std::collections::BTreeSet;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    match suite::parse(&text, "fuzz-suite.toml") {
        Ok(runs) => {
            assert!(!runs.is_empty());
            let ids: BTreeSet<&str> = runs.iter().map(|r| r.id.as_str()).collect();
            assert_eq!(ids.len(), runs.len(), "two runs share an id");
            for (i, r) in runs.iter().enumerate() {
                assert_eq!(r.index, i);
            }
            for n in 1..=3 {
                let shards: Vec<Shard> = (1..=n).map(|k| Shard { k, n }).collect();
                for r in &runs {
                    assert_eq!(shards.iter().filter(|s| s.contains(r.index)).count(), 1);
                }
            }
        }
        Err(e) => {
            assert!(!e.problems.is_empty(), "an error without a problem");
            let _ = e.to_string();
        }
    }
    if text.len() <= 64 {
        if let Ok(s) = Shard::parse(&text) {
            assert!(1 <= s.k && s.k <= s.n, "{s}");
            assert_eq!(Shard::parse(&s.to_string()), Ok(s));
            let _ = s.contains(usize::MAX);
        }
    }
});
