//! `Report::parse` (reports and baselines share the format) and `regress::Results::parse`
//! on any text, then what `coati regress` and `coati merge` do with what they read:
//! compare a report with a baseline, merge results, write JUnit. None of it may panic,
//! and a report compared with itself has no finding.
#![no_main]

use coati_validate::Report;
use coati_validate::finding::{self, Status};
use coati_validate::regress::{self, Results, Strictness};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    match Report::parse(&text, "fuzz.report.json") {
        Ok(report) => {
            let written = report.to_json();
            let again = match Report::parse(&written, "again.report.json") {
                Ok(again) => again,
                Err(e) => panic!("to_json of a report does not parse: {e}\n{written}"),
            };
            let same = regress::compare(&report, &report, Strictness::default());
            assert!(same.is_empty(), "a report differs from itself: {same:?}");
            assert_eq!(finding::status(&same), Status::Pass);
            let _ = regress::compare(&report, &again, Strictness::default());
            let _ = report.without_timing();
        }
        Err(e) => assert!(!e.problems.is_empty(), "an error without a problem"),
    }
    match Results::parse(&text, "fuzz.results.json") {
        Ok(results) => {
            let _ = results.failed();
            let written = results.to_json();
            if let Err(e) = Results::parse(&written, "again.results.json") {
                panic!("to_json of results does not parse: {e}\n{written}");
            }
            let _ = regress::junit(&results, true);
            let parts = vec![("a.json".to_string(), results.clone()), ("b.json".to_string(), results)];
            if let Ok(merged) = regress::merge(&parts[..1]) {
                let _ = regress::junit(&merged, false);
            }
            let _ = regress::merge(&parts);
        }
        Err(e) => assert!(!e.problems.is_empty(), "an error without a problem"),
    }
});
