//! Reading a League of Robot Runners output at the kit's largest scale: 10,000 robots for
//! 1,000 ticks in the 2026 segmented form (segments of 100 ticks; 14 MB with both kinds of
//! paths), parsed and replayed, and
//! the same made into a timed plan. The goal is under 1 s for the read and replay.
//!
//! `cargo bench --bench lorr`. Each benchmark checks its answer on every iteration.

use coati_model::lorr::{self, LorrPaths};
use coati_model::mapf::{Cell, GridMap};
use coati_model::{GridSource, RobotParams, Scenario};
use criterion::{Criterion, SamplingMode, criterion_group, criterion_main};
use std::fmt::Write;
use std::hint::black_box;
use std::time::Duration;

const SIDE: u32 = 200;
const ROBOTS: usize = 10_000;
const SEGMENTS: usize = 10;

/// Robot i on row 2 (i / 100), column 2 (i % 100), facing east: in every segment of 100
/// ticks it drives around a square of one cell four times (forward, clockwise, three ticks
/// each) and waits 4 ticks, so it is home at every segment's start.
fn synthetic() -> String {
    let mut s =
        String::from(r#"{"actionModel":"MAPF_T","version":"2026 LoRR","agentMaxCounter":3,"makespan":1000,"start":["#);
    for i in 0..ROBOTS {
        let _ = write!(s, "{}[{},{},\"E\"]", if i == 0 { "" } else { "," }, 2 * (i / 100), 2 * (i % 100));
    }
    // Both kinds of paths, as the kit writes them: the reader skips the kind not asked for.
    for key in ["actualPaths", "plannerPaths"] {
        let _ = write!(s, r#"],"{key}":["#);
        for i in 0..ROBOTS {
            s.push_str(if i == 0 { "\"" } else { ",\"" });
            let (row, col) = (2 * (i / 100), 2 * (i % 100));
            for k in 0..SEGMENTS {
                let _ = write!(s, "[({},{row},{col},0,0):(", k * 100);
                for _ in 0..16 {
                    s.push_str("F 3,R 3,");
                }
                s.push_str("W 4)]");
            }
            s.push('"');
        }
    }
    s.push_str(r#"],"errors":[],"numPlannerErrors":0}"#);
    s
}

fn bench(c: &mut Criterion) {
    let text = synthetic();
    let map = GridMap { width: SIDE, height: SIDE, blocked: vec![false; (SIDE * SIDE) as usize] };
    let mut g = c.benchmark_group("lorr");
    g.sampling_mode(SamplingMode::Flat).sample_size(10).measurement_time(Duration::from_secs(20));
    g.bench_function("parse_10000_robots_1000_ticks", |b| {
        b.iter(|| {
            let o = lorr::LorrOutput::parse(black_box(&text), "synthetic.json", LorrPaths::Actual).unwrap();
            assert_eq!(o.paths.len(), ROBOTS);
            o
        })
    });
    g.bench_function("read_and_replay_10000_robots_1000_ticks", |b| {
        b.iter(|| {
            let r = lorr::read_output(black_box(&text), "synthetic.json", LorrPaths::Actual, SIDE, SIDE).unwrap();
            assert_eq!((r.replay.robots.len(), r.replay.ticks), (ROBOTS, 1000));
            assert_eq!(r.replay.robots[123][1000].cell, (2 * 23, 2));
            r
        })
    });
    let pairs: Vec<(Cell, Cell)> =
        (0..ROBOTS).map(|i| ((2 * (i % 100)) as u32, (2 * (i / 100)) as u32)).map(|c| (c, c)).collect();
    let grid = GridSource { path: "open.map".into(), cell: 1.0, map, rects: 0 };
    let params = RobotParams { radius: 0.3, max_speed: 1.5, max_accel: 2.0 };
    let sc = Scenario::on_grid("open-a10000".into(), String::new(), grid, params, 0.1, &pairs);
    g.bench_function("timed_plan_10000_robots_1000_ticks", |b| {
        b.iter(|| {
            let plan = lorr::read_plan(black_box(&text), "synthetic.json", &sc, LorrPaths::Actual, 1.0).unwrap();
            assert_eq!(plan.robots.len(), ROBOTS);
            plan
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
