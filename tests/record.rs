//! Rerun recordings: what `coati sim` and `coati run` write, read back with rerun's own
//! decoder, and where they go.

use crate::common::{coati_in, code, stderr, stdout, tempdir, write};
use coati_sim::Trace;
use coati_validate::Report;
use rerun::log::{Chunk, LogMsg};
use rerun::{ComponentIdentifier, StoreKind, TimelineName};
use std::collections::BTreeMap;
use std::path::Path;

/// Three robots in a 24×16 world with a circle, a rectangle and a dynamic obstacle. The
/// hand-written plan drives R1 straight through the circle: a planted contact.
const SCENARIO: &str = r#"
name = "rec"
description = "recording test"

[world]
min = [0.0, 0.0]
max = [24.0, 16.0]

[robot]
radius = 0.5
max_speed = 1.0
max_accel = 0.5

[safety]
d_safe = 0.5

[[robots]]
id = "R1"
start = [2.0, 8.0]
goal = [20.0, 8.0]

[[robots]]
id = "R2"
start = [2.0, 2.0]
goal = [20.0, 2.0]

[[robots]]
id = "R3"
start = [4.0, 14.0]
goal = [12.0, 14.0]

[[static_obstacles]]
shape = "circle"
center = [11.0, 8.0]
radius = 1.5

[[static_obstacles]]
shape = "rect"
min = [15.0, 11.0]
max = [19.0, 13.0]

[[dynamic_obstacles]]
id = "D1"
start = [22.0, 4.0]
goal = [22.0, 14.0]
radius = 0.8
speed = 0.3
"#;

const PLAN: &str = r#"{
  "format": "coati-plan/1",
  "scenario": "rec",
  "robots": [
    {"id": "R1", "waypoints": [[2.0, 8.0], [20.0, 8.0]]},
    {"id": "R2", "waypoints": [[2.0, 2.0], [20.0, 2.0]]},
    {"id": "R3", "waypoints": [[4.0, 14.0], [12.0, 14.0]]}
  ]
}"#;

/// Everything a recording holds, by entity path (recording store only).
struct Recording {
    chunks: BTreeMap<String, Vec<Chunk>>,
    blueprints: usize,
    activations: usize,
}

impl Recording {
    fn read(path: &Path) -> Recording {
        let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let decoder = re_log_encoding::DecoderApp::decode_eager(std::io::BufReader::new(file)).expect("an rrd stream");
        let (mut chunks, mut blueprints, mut activations) = (BTreeMap::<String, Vec<Chunk>>::new(), 0, 0);
        for msg in decoder {
            match msg.expect("every message decodes") {
                LogMsg::SetStoreInfo(info) if info.info.store_id.kind() == StoreKind::Blueprint => blueprints += 1,
                LogMsg::BlueprintActivationCommand(_) => activations += 1,
                LogMsg::ArrowMsg(store, arrow) if store.kind() == StoreKind::Recording => {
                    let chunk = Chunk::from_arrow_msg(&arrow).expect("a chunk");
                    chunks.entry(chunk.entity_path().to_string()).or_default().push(chunk);
                }
                _ => {}
            }
        }
        Recording { chunks, blueprints, activations }
    }

    fn has(&self, path: &str) -> bool {
        self.chunks.contains_key(path)
    }

    fn chunks(&self, path: &str) -> &[Chunk] {
        self.chunks.get(path).map(Vec::as_slice).unwrap_or_else(|| panic!("no entity {path}"))
    }

    /// Every (step, values) of one component of an entity's temporal chunks.
    fn temporal<C: rerun::Component + Clone>(&self, path: &str, component: ComponentIdentifier) -> Vec<(i64, Vec<C>)> {
        let mut out = Vec::new();
        for chunk in self.chunks(path).iter().filter(|c| !c.is_static()) {
            let steps = chunk.iter_component_indices(TimelineName::from("step"), component).map(|(t, _)| t.as_i64());
            out.extend(steps.zip(chunk.iter_component::<C>(component).map(|v| v.to_vec())));
        }
        out.sort_by_key(|(s, _)| *s);
        out
    }

    /// Every value of one component of an entity, static or temporal.
    fn all<C: rerun::Component + Clone>(&self, path: &str, component: ComponentIdentifier) -> Vec<C> {
        self.chunks(path).iter().flat_map(|c| c.iter_component::<C>(component).flat_map(|v| v.to_vec())).collect()
    }

    /// (level, text) of every text-log entry.
    fn log_entries(&self) -> Vec<(String, String)> {
        let mut out = Vec::new();
        for (path, chunks) in &self.chunks {
            if !path.starts_with("/events") {
                continue;
            }
            for c in chunks {
                let levels =
                    c.iter_component::<rerun::components::TextLogLevel>(rerun::TextLog::descriptor_level().component);
                let texts = c.iter_component::<rerun::components::Text>(rerun::TextLog::descriptor_text().component);
                for (l, t) in levels.zip(texts) {
                    out.push((l[0].as_str().to_string(), t[0].as_str().to_string()));
                }
            }
        }
        out
    }
}

fn setup() -> (tempfile::TempDir, String, String) {
    let dir = tempdir();
    let scenario = write(dir.path(), "rec.toml", SCENARIO);
    let plan = write(dir.path(), "plan.json", PLAN);
    (dir, scenario, plan)
}

#[test]
fn a_recording_holds_the_map_the_run_and_the_verdict() {
    let (dir, scenario, plan) = setup();
    std::fs::create_dir(dir.path().join("out")).unwrap();
    let out = coati_in(
        dir.path(),
        &[
            "sim",
            &scenario,
            "--plan",
            &plan,
            "--max-steps",
            "60",
            "--report",
            "out/r.report.json",
            "--trace",
            "out/trace.json",
        ],
    );
    assert_eq!(code(&out), 1, "the planted contact is a violation: {}", stderr(&out));
    assert!(stdout(&out).contains("recording written to out/r.rrd"), "{}", stdout(&out));
    let names: Vec<String> = std::fs::read_dir(dir.path().join("out"))
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    assert!(names.iter().all(|n| !n.starts_with('.')), "no temporary file is left: {names:?}");

    let report = Report::parse(&std::fs::read_to_string(dir.path().join("out/r.report.json")).unwrap(), "r").unwrap();
    let trace: Trace =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("out/trace.json")).unwrap()).unwrap();
    let rec = Recording::read(&dir.path().join("out/r.rrd"));

    for path in [
        "/world",
        "/world/bounds",
        "/world/static/circles",
        "/world/static/rects",
        "/world/starts",
        "/world/goals",
        "/world/plans",
        "/world/robots",
        "/world/dynamic",
        "/world/trails/0",
        "/world/contacts/0",
        "/events/contacts",
        "/metrics/clearance/R1/robot",
        "/metrics/clearance/R1/static",
        "/metrics/clearance/R1/dynamic",
        "/metrics/clearance/d_safe",
        "/metrics/arrived",
        "/report",
    ] {
        assert!(rec.has(path), "{path} is recorded; have {:?}", rec.chunks.keys().collect::<Vec<_>>());
    }
    assert!(rec.blueprints >= 1 && rec.activations >= 1, "a default blueprint comes with the recording");

    // The map is static, and exact.
    for path in [
        "/world",
        "/world/bounds",
        "/world/static/circles",
        "/world/static/rects",
        "/world/starts",
        "/world/goals",
        "/world/plans",
    ] {
        assert!(rec.chunks(path).iter().all(|c| c.is_static()), "{path} is static");
    }
    let centers: Vec<rerun::components::Position2D> =
        rec.all("/world/static/circles", rerun::Ellipses2D::descriptor_centers().component);
    let half: Vec<rerun::components::HalfSize2D> =
        rec.all("/world/static/circles", rerun::Ellipses2D::descriptor_half_sizes().component);
    assert_eq!((centers[0].x(), centers[0].y()), (11.0, 8.0));
    assert_eq!((half[0].x(), half[0].y()), (1.5, 1.5));
    let labels: Vec<rerun::components::Text> = rec.all("/world/goals", rerun::Points2D::descriptor_labels().component);
    assert_eq!(labels.iter().map(|t| t.as_str()).collect::<Vec<_>>(), ["R1", "R2", "R3"]);
    let radii: Vec<rerun::components::Radius> = rec.all("/world/robots", rerun::Points2D::descriptor_radii().component);
    assert_eq!(radii.iter().map(|r| r.0.0).collect::<Vec<_>>(), [0.5, 0.5, 0.5], "disks of the robots' true radius");

    // Positions and clearances are the trace's, step by step.
    let positions: Vec<(i64, Vec<rerun::components::Position2D>)> =
        rec.temporal("/world/robots", rerun::Points2D::descriptor_positions().component);
    assert_eq!(positions.len(), trace.steps.len(), "one row per step, step 0 included");
    for &(step, robot) in &[(0usize, 0usize), (17, 1), (trace.steps.len() - 1, 2)] {
        let (s, row) = &positions[step];
        assert_eq!(*s, step as i64);
        let want = trace.steps[step].robots[robot].position;
        assert_eq!((row[robot].x(), row[robot].y()), (want.x as f32, want.y as f32), "R{} at step {step}", robot + 1);
    }
    let clearance: Vec<(i64, Vec<rerun::components::Scalar>)> =
        rec.temporal("/metrics/clearance/R1/static", rerun::Scalars::descriptor_scalars().component);
    assert_eq!(clearance.len(), trace.steps.len());
    for (s, v) in &clearance {
        // The trace went through JSON, which may cost the last bit.
        let want = trace.steps[*s as usize].robots[0].clearance[coati_sim::Kind::Static];
        assert!(
            (v[0].0.0 - want).abs() <= 1e-12 * want.abs().max(1.0),
            "R1's static clearance at step {s}: {} vs {want}",
            v[0].0.0
        );
    }
    let dynamic: Vec<(i64, Vec<rerun::components::Position2D>)> =
        rec.temporal("/world/dynamic", rerun::Points2D::descriptor_positions().component);
    let d = trace.steps[30].dynamic[0];
    assert_eq!((dynamic[30].1[0].x(), dynamic[30].1[0].y()), (d.x as f32, d.y as f32));

    // One marker and one warning per contact episode, as many as the report counts.
    let contacts = report.contacts.total() as usize;
    assert!(contacts >= 1, "the plan drives R1 through the circle");
    // Each window's last row holds every marker of the episodes that started in it.
    let windows: Vec<&String> = rec.chunks.keys().filter(|p| p.starts_with("/world/contacts/")).collect();
    let last_rows: Vec<Vec<rerun::components::Position2D>> = windows
        .iter()
        .map(|w| rec.temporal(w, rerun::Points2D::descriptor_positions().component).pop().expect("a row").1)
        .collect();
    assert_eq!(last_rows.iter().map(Vec::len).sum::<usize>(), contacts, "contact markers in {windows:?}");
    let entries = rec.log_entries();
    let warnings: Vec<&(String, String)> = entries.iter().filter(|(l, _)| l == "WARN").collect();
    assert_eq!(warnings.len(), contacts, "warning entries: {entries:?}");
    assert!(warnings.iter().any(|(_, t)| t.contains("R1 – S1 (robot-static)")), "{warnings:?}");
    let first = trace.summary.as_ref().unwrap().episodes.iter().map(|e| e.start_step as i64).min();
    let marker_steps: Vec<i64> = windows
        .iter()
        .flat_map(|w| {
            rec.temporal::<rerun::components::Position2D>(w, rerun::Points2D::descriptor_positions().component)
        })
        .map(|(s, _)| s)
        .collect();
    assert_eq!(marker_steps.iter().min().copied(), first, "the first marker appears when its episode starts");
    let arrivals = entries.iter().filter(|(_, t)| t.ends_with("arrived")).count();
    assert_eq!(arrivals, report.robots.iter().filter(|r| r.arrived).count());

    let doc: Vec<rerun::components::Text> = rec.all("/report", rerun::TextDocument::descriptor_text().component);
    assert!(doc[0].as_str().contains("VIOLATION") && doc[0].as_str().contains("robot-static 1"), "{}", doc[0].as_str());
}

#[test]
fn recordings_go_where_the_options_say() {
    let (dir, scenario, plan) = setup();
    let d = dir.path();
    let sim = |extra: &[&str]| {
        let mut args = vec!["sim", scenario.as_str(), "--plan", plan.as_str(), "--max-steps", "20"];
        args.extend_from_slice(extra);
        coati_in(d, &args)
    };
    // No --report: recordings/<scenario>-<planner>-s<seed>, "external" and no seed here.
    let o = sim(&[]);
    assert_eq!(code(&o), 1, "{}", stderr(&o));
    assert!(d.join("recordings/rec-external.rrd").is_file());

    let o = sim(&["--rrd", "mine.rrd"]);
    assert_eq!(code(&o), 1, "{}", stderr(&o));
    assert!(d.join("mine.rrd").is_file());
    let o = sim(&["--rrd", "into/"]);
    assert_eq!(code(&o), 1, "{}", stderr(&o));
    assert!(d.join("into/rec-external.rrd").is_file(), "a directory takes the default name");

    std::fs::remove_dir_all(d.join("recordings")).unwrap();
    let o = sim(&["--no-rrd", "--report", "r.json"]);
    assert_eq!(code(&o), 1, "{}", stderr(&o));
    assert!(!d.join("r.rrd").exists() && !d.join("recordings").exists(), "--no-rrd writes none");

    let o = sim(&["--no-rrd", "--rrd", "x.rrd"]);
    assert_eq!(code(&o), 2, "contradictory options are a usage error");

    // An unwritable file: a clear message naming it, exit 2, nothing left behind.
    write(d, "plain", "not a directory");
    let o = sim(&["--rrd", "plain/x.rrd"]);
    assert_eq!(code(&o), 2);
    assert!(stderr(&o).contains("plain/x.rrd: cannot create the recording"), "{}", stderr(&o));

    // A viewer that is not there: an error before the run, not a hang after it.
    let port = std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
    let o = sim(&[&format!("--connect=127.0.0.1:{port}")]);
    assert_eq!(code(&o), 2);
    assert!(stderr(&o).contains("cannot reach the viewer at rerun+http://127.0.0.1:"), "{}", stderr(&o));

    // run: beside the report in --out; --rrd FILE is refused for several planners.
    let o = coati_in(d, &["run", &scenario, "--planner", "astar", "--out", "runs", "--max-steps", "40"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert!(d.join("runs/rec-astar-s1.rrd").is_file() && d.join("runs/rec-astar-s1.report.json").is_file());
    let rec = Recording::read(&d.join("runs/rec-astar-s1.rrd"));
    assert!(rec.has("/world/robots") && rec.has("/report"));
    let o = coati_in(d, &["run", &scenario, "--rrd", "one.rrd", "--out", "runs"]);
    assert_eq!(code(&o), 2);
    assert!(stderr(&o).contains("names one file, but 2 planners are run"), "{}", stderr(&o));
}

#[test]
fn nothing_of_a_kind_logs_no_clearance_of_that_kind() {
    let dir = tempdir();
    let text = SCENARIO.split("[[dynamic_obstacles]]").next().unwrap();
    let scenario = write(dir.path(), "rec.toml", text);
    let plan = write(dir.path(), "plan.json", PLAN);
    let o = coati_in(dir.path(), &["sim", &scenario, "--plan", &plan, "--max-steps", "20", "--rrd", "r.rrd"]);
    assert_eq!(code(&o), 1, "{}", stderr(&o));
    let rec = Recording::read(&dir.path().join("r.rrd"));
    assert!(!rec.has("/world/dynamic") && !rec.has("/metrics/clearance/R1/dynamic"), "no dynamic obstacles");
    for path in rec.chunks.keys().filter(|p| p.starts_with("/metrics/")) {
        let values: Vec<rerun::components::Scalar> = rec.all(path, rerun::Scalars::descriptor_scalars().component);
        assert!(values.iter().all(|v| v.0.0.is_finite()), "{path} holds only finite values");
    }
    assert!(
        !rec.temporal::<rerun::components::Scalar>(
            "/metrics/clearance/R2/static",
            rerun::Scalars::descriptor_scalars().component
        )
        .is_empty()
    );
}
