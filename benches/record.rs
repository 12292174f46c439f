//! What a recording costs: seed12 with an A* plan (97 steps) and with a COA plan (148
//! steps), simulated and validated without and with the Rerun recorder writing an `.rrd`
//! file (created, streamed, footer written, synced and renamed on every iteration).
//!
//! `cargo bench --bench record`. The recorder lives in the binary; its source is included
//! here as it is, so rerun stays out of the library crates.

#[allow(dead_code)]
#[path = "../src/files.rs"]
mod files;
#[allow(dead_code)]
#[path = "../src/record.rs"]
mod record;

use coati_planner::{Plan, PlanRequest, PlannerKind, Scenario};
use coati_sim::{Observer, SimOptions, simulate};
use coati_validate::Report;
use coati_validate::report::TimingMs;
use criterion::{Criterion, criterion_group, criterion_main};
use record::{Destination, Recorder};
use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

fn seed12() -> Scenario {
    let file = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/seed12.toml");
    let text = std::fs::read_to_string(file).expect("scenarios/seed12.toml");
    Scenario::parse(&text, file).unwrap_or_else(|e| panic!("{e}")).scenario
}

/// Simulates and builds the report, as `coati sim` does, with or without a recording.
fn run(sc: &Scenario, plan: &Plan, bytes: &[u8], opts: &SimOptions, rrd: Option<&Path>) -> Report {
    let mut recorder = rrd.map(|p| Recorder::new(Destination::File(p.to_path_buf()), sc, plan).expect("recorder"));
    let mut observers: Vec<&mut dyn Observer> = Vec::new();
    if let Some(r) = recorder.as_mut() {
        observers.push(r);
    }
    let summary = simulate(sc, plan, opts, &mut observers).expect("the plan fits");
    let report = Report::build(sc, plan, bytes, &summary, TimingMs::default());
    if let Some(r) = recorder {
        r.close(&report).expect("the recording is written");
    }
    report
}

fn bench_plan(c: &mut Criterion, sc: &Scenario, kind: PlannerKind) {
    let plan = coati_planner::plan(sc, &PlanRequest::new(kind, 1)).expect("seed12 plans");
    let bytes = plan.to_json().into_bytes();
    let opts = SimOptions::default();
    let dir = tempfile::tempdir().expect("a temporary directory");
    let rrd = dir.path().join(format!("seed12-{}-s1.rrd", kind.name()));

    let expected = run(sc, &plan, &bytes, &opts, None);
    let recorded = run(sc, &plan, &bytes, &opts, Some(&rrd));
    assert_eq!(recorded.trace_digest, expected.trace_digest, "recording does not change the run");
    let size = std::fs::metadata(&rrd).expect("the recording exists").len();
    eprintln!(
        "seed12 {}: {} steps, recording {} bytes ({:.2} MB)",
        kind.name(),
        expected.steps_simulated,
        size,
        size as f64 / 1e6
    );
    assert!(size < 2_000_000, "the seed12 recording stays under 2 MB");

    let mut group = c.benchmark_group(format!("record_seed12_{}", kind.name()));
    group.sample_size(30).warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(4));
    group.bench_function("without_recording", |b| {
        b.iter(|| {
            let r = run(black_box(sc), &plan, &bytes, &opts, None);
            assert_eq!(r.trace_digest, expected.trace_digest);
            r.steps_simulated
        })
    });
    group.bench_function("with_recording", |b| {
        b.iter(|| {
            let r = run(black_box(sc), &plan, &bytes, &opts, Some(&rrd));
            assert_eq!(r.trace_digest, expected.trace_digest);
            r.steps_simulated
        })
    });
    group.finish();
}

fn bench_record(c: &mut Criterion) {
    let sc = seed12();
    bench_plan(c, &sc, PlannerKind::Astar);
    bench_plan(c, &sc, PlannerKind::Coa);
}

criterion_group!(benches, bench_record);
criterion_main!(benches);
