//! Rerun recordings: what `coati sim` and `coati run` write, read back with rerun's own
//! decoder, and where they go.

use crate::common::{coati_in, code, stderr, stdout, tempdir, write};
use coati_model::Kind;
use coati_model::trace::Trace;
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

/// Everything a recording holds, by entity path: the recording store's chunks, and the
/// blueprint store's.
pub(crate) struct Recording {
    pub chunks: BTreeMap<String, Vec<Chunk>>,
    pub blueprint: BTreeMap<String, Vec<Chunk>>,
    pub blueprints: usize,
    pub activations: usize,
    /// The recording store's application id and recording id.
    pub store: Option<(String, String)>,
}

impl Recording {
    pub(crate) fn read(path: &Path) -> Recording {
        let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let decoder = re_log_encoding::DecoderApp::decode_eager(std::io::BufReader::new(file)).expect("an rrd stream");
        let (mut chunks, mut blueprint) =
            (BTreeMap::<String, Vec<Chunk>>::new(), BTreeMap::<String, Vec<Chunk>>::new());
        let (mut blueprints, mut activations, mut store) = (0, 0, None);
        for msg in decoder {
            match msg.expect("every message decodes") {
                LogMsg::SetStoreInfo(info) if info.info.store_id.kind() == StoreKind::Blueprint => blueprints += 1,
                LogMsg::SetStoreInfo(info) => {
                    let id = &info.info.store_id;
                    store = Some((id.application_id().to_string(), id.recording_id().to_string()));
                }
                LogMsg::BlueprintActivationCommand(_) => activations += 1,
                LogMsg::ArrowMsg(store, arrow) => {
                    let chunk = Chunk::from_arrow_msg(&arrow).expect("a chunk");
                    let into = if store.kind() == StoreKind::Recording { &mut chunks } else { &mut blueprint };
                    into.entry(chunk.entity_path().to_string()).or_default().push(chunk);
                }
            }
        }
        Recording { chunks, blueprint, blueprints, activations, store }
    }

    /// The recording's entity paths, the SDK's own `/__properties` left out.
    pub(crate) fn entities(&self) -> Vec<&str> {
        self.chunks.keys().map(String::as_str).filter(|p| !p.starts_with("/__")).collect()
    }

    /// Every row of a scalar entity: (step, one value per instance).
    pub(crate) fn scalars(&self, path: &str) -> Vec<(i64, Vec<f64>)> {
        let rows = self.temporal::<rerun::components::Scalar>(path, rerun::Scalars::descriptor_scalars().component);
        rows.into_iter().map(|(s, v)| (s, v.iter().map(|x| x.0.0).collect())).collect()
    }

    /// The names of a series entity's instances.
    pub(crate) fn series_names(&self, path: &str) -> Vec<String> {
        let names: Vec<rerun::components::Name> = self.all(path, rerun::SeriesLines::descriptor_names().component);
        names.iter().map(|n| n.as_str().to_string()).collect()
    }

    fn has(&self, path: &str) -> bool {
        self.chunks.contains_key(path)
    }

    fn chunks(&self, path: &str) -> &[Chunk] {
        self.chunks.get(path).map(Vec::as_slice).unwrap_or_else(|| panic!("no entity {path}"))
    }

    /// Every (step, values) of one component of an entity's temporal chunks.
    pub(crate) fn temporal<C: rerun::Component + Clone>(
        &self,
        path: &str,
        component: ComponentIdentifier,
    ) -> Vec<(i64, Vec<C>)> {
        let mut out = Vec::new();
        for chunk in self.chunks(path).iter().filter(|c| !c.is_static()) {
            let steps = chunk.iter_component_indices(TimelineName::from("step"), component).map(|(t, _)| t.as_i64());
            out.extend(steps.zip(chunk.iter_component::<C>(component).map(|v| v.to_vec())));
        }
        out.sort_by_key(|(s, _)| *s);
        out
    }

    /// Every value of one component of an entity, static or temporal.
    pub(crate) fn all<C: rerun::Component + Clone>(&self, path: &str, component: ComponentIdentifier) -> Vec<C> {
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

    // Exactly these entities: the smallest clearance of each kind, one entity per kind for
    // the robots that touched (instances are those robots), one trail, one set of contact
    // markers, one event log, however many robots and steps.
    assert_eq!(
        rec.entities(),
        [
            "/events",
            "/metrics/arrived",
            "/metrics/clearance/d_safe",
            "/metrics/clearance/dynamic",
            "/metrics/clearance/robot",
            "/metrics/clearance/static",
            "/metrics/min_clearance",
            "/report",
            "/world",
            "/world/bounds",
            "/world/contacts",
            "/world/dynamic",
            "/world/goals",
            "/world/plans",
            "/world/robots",
            "/world/starts",
            "/world/static/circles",
            "/world/static/labels",
            "/world/static/rects",
            "/world/trails",
        ]
    );
    for path in rec.entities() {
        assert!(rec.chunks(path).len() <= 2, "{path}: at most a static chunk and one of the run's 61 steps");
    }
    let name: Vec<rerun::components::Name> =
        rec.all("/__properties", rerun::RecordingInfo::descriptor_name().component);
    assert_eq!(name.iter().map(|n| n.as_str()).collect::<Vec<_>>(), ["rec-external"], "named like the outputs");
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
    // The smallest clearance of each kind over the robots: a row per step, a value per kind.
    assert_eq!(
        rec.series_names("/metrics/min_clearance"),
        ["smallest to robots", "smallest to static", "smallest to dynamic"]
    );
    let minima = rec.scalars("/metrics/min_clearance");
    assert_eq!(minima.len(), trace.steps.len(), "one row per step");
    for (s, v) in &minima {
        for (got, kind) in v.iter().zip(Kind::MARGIN) {
            let want = trace.steps[*s as usize].robots.iter().map(|r| r.clearance[kind]).fold(f64::INFINITY, f64::min);
            assert!(
                (got - want).abs() <= 1e-12 * want.abs().max(1.0),
                "smallest {kind:?} at step {s}: {got} vs {want}"
            );
        }
    }
    // Each kind's clearances of the robots that touched or broke a margin (instance j the
    // j-th of them in scenario order): a row per step, named after the robot and the kind,
    // in the robot's colour on the map.
    let summary = trace.summary.as_ref().unwrap();
    let chosen = coati_record::robots_with_series(summary);
    let touched: Vec<usize> = (0..3)
        .filter(|&i| {
            let id = &summary.robots[i].id;
            summary.robots[i].contacts.total() > 0 || summary.margin_episodes.iter().any(|m| &m.robot == id)
        })
        .collect();
    assert_eq!(chosen, touched);
    assert!(chosen.contains(&0), "R1 touched the circle");
    let map_colors: Vec<rerun::components::Color> =
        rec.all("/world/robots", rerun::Points2D::descriptor_colors().component);
    assert_eq!(map_colors.len(), 3);
    assert!(map_colors[0] != map_colors[1] && map_colors[1] != map_colors[2], "every robot its own colour");
    for (path, kind, what) in [
        ("/metrics/clearance/robot", Kind::Robot, "robots"),
        ("/metrics/clearance/static", Kind::Static, "static"),
        ("/metrics/clearance/dynamic", Kind::Dynamic, "dynamic"),
    ] {
        let ids: Vec<String> = chosen.iter().map(|&i| format!("R{} to {what}", i + 1)).collect();
        assert_eq!(rec.series_names(path), ids, "{path}");
        let colors: Vec<rerun::components::Color> = rec.all(path, rerun::SeriesLines::descriptor_colors().component);
        assert_eq!(colors, chosen.iter().map(|&i| map_colors[i]).collect::<Vec<_>>(), "{path}: as on the map");
        let widths: Vec<rerun::components::StrokeWidth> =
            rec.all(path, rerun::SeriesLines::descriptor_widths().component);
        assert_eq!(widths.iter().map(|w| w.0.0).collect::<Vec<_>>(), [1.5], "{path}: one width for every line");
        let rows = rec.scalars(path);
        assert_eq!(rows.len(), trace.steps.len(), "{path}: one row per step");
        for (s, v) in &rows {
            assert_eq!(v.len(), chosen.len(), "{path} at step {s}: one value per robot that touched");
            for (got, &robot) in v.iter().zip(&chosen) {
                // Kept as f32 during the run.
                let want = trace.steps[*s as usize].robots[robot].clearance[kind] as f32 as f64;
                assert!(
                    (got - want).abs() <= 1e-6 * want.abs().max(1.0),
                    "R{}'s {what} clearance at step {s}: {got} vs {want}",
                    robot + 1
                );
            }
        }
    }
    // d_safe is a line from the first step to the last; the arrivals a stepped line with a
    // row where the count changes.
    assert_eq!(rec.series_names("/metrics/clearance/d_safe"), ["d_safe"]);
    let last = trace.steps.len() as i64 - 1;
    assert_eq!(rec.scalars("/metrics/clearance/d_safe"), [(0, vec![0.5]), (last, vec![0.5])]);
    let arrived = rec.scalars("/metrics/arrived");
    let mut want = vec![(0, vec![0.0])];
    for st in &trace.steps {
        let n = st.robots.iter().filter(|r| r.arrived).count() as f64;
        if want.last().unwrap().1[0] != n {
            want.push((st.step as i64, vec![n]));
        }
    }
    if want.last().unwrap().0 != last {
        want.push((last, want.last().unwrap().1.clone()));
    }
    assert_eq!(arrived, want);
    assert_eq!(arrived.last().unwrap().1[0], 2.0, "R2 and R3 arrive, R1 is stuck at the circle");

    // The trail: each row holds the piece each robot drove in its step, so the pieces of R1
    // join up from its start to where it is.
    let trail: Vec<(i64, Vec<rerun::components::LineStrip2D>)> =
        rec.temporal("/world/trails", rerun::LineStrips2D::descriptor_strips().component);
    assert!(trail.len() > 10 && trail.iter().all(|(_, r)| r.len() == 3), "a strip per robot in every row");
    let r1: Vec<&rerun::components::LineStrip2D> =
        trail.iter().map(|(_, r)| &r[0]).filter(|l| !l.0.is_empty()).collect();
    let start = trace.steps[0].robots[0].position;
    assert_eq!((r1[0].0[0].x(), r1[0].0[0].y()), (start.x as f32, start.y as f32), "R1's trail begins at its start");
    for pair in r1.windows(2) {
        assert_eq!(pair[0].0[1], pair[1].0[0], "each piece starts where the one before ended");
    }
    let (s, row) = trail.iter().rfind(|(_, r)| !r[0].0.is_empty()).unwrap();
    let at = trace.steps[*s as usize].robots[0].position;
    assert_eq!((row[0].0[1].x(), row[0].0[1].y()), (at.x as f32, at.y as f32), "a piece ends where R1 is");
    let colors: Vec<rerun::components::Color> =
        rec.all("/world/trails", rerun::LineStrips2D::descriptor_colors().component);
    assert_eq!(colors, map_colors, "trails in the robots' colours");

    // The map shows the trail and the markers over every step up to the cursor.
    for path in ["world/trails", "world/contacts"] {
        let (_, chunks) = rec
            .blueprint
            .iter()
            .find(|(p, _)| p.ends_with(&format!("/ViewContents/overrides/{path}/visualizers")))
            .unwrap_or_else(|| panic!("a visible time range for {path}"));
        let ranges: Vec<rerun::blueprint::components::VisibleTimeRange> = chunks
            .iter()
            .flat_map(|c| {
                c.iter_component::<rerun::blueprint::components::VisibleTimeRange>(
                    rerun::external::re_sdk_types::blueprint::archetypes::VisibleTimeRanges::descriptor_ranges()
                        .component,
                )
                .flat_map(|v| v.to_vec())
            })
            .collect();
        assert_eq!(ranges.len(), 1, "{path}");
        assert_eq!(ranges[0].timeline.as_str(), "step");
        assert_eq!(ranges[0].range.start, rerun::datatypes::TimeRangeBoundary::Infinite, "{path}: from the start");
        assert_eq!(ranges[0].range.end, rerun::datatypes::TimeRangeBoundary::AT_CURSOR, "{path}: to the cursor");
    }
    let dynamic: Vec<(i64, Vec<rerun::components::Position2D>)> =
        rec.temporal("/world/dynamic", rerun::Points2D::descriptor_positions().component);
    let d = trace.steps[30].dynamic[0];
    assert_eq!((dynamic[30].1[0].x(), dynamic[30].1[0].y()), (d.x as f32, d.y as f32));

    // One marker and one warning per contact episode, as many as the report counts.
    let contacts = report.contacts.total() as usize;
    assert!(contacts >= 1, "the plan drives R1 through the circle");
    // A row where episodes began holds their markers: as many as there are episodes.
    let markers: Vec<(i64, Vec<rerun::components::Position2D>)> =
        rec.temporal("/world/contacts", rerun::Points2D::descriptor_positions().component);
    assert_eq!(markers.iter().map(|(_, m)| m.len()).sum::<usize>(), contacts, "contact markers: {markers:?}");
    let entries = rec.log_entries();
    let warnings: Vec<&(String, String)> = entries.iter().filter(|(l, _)| l == "WARN").collect();
    assert_eq!(warnings.len(), contacts, "warning entries: {entries:?}");
    assert!(warnings.iter().any(|(_, t)| t.contains("R1 – S1 (robot-static)")), "{warnings:?}");
    let first = trace.summary.as_ref().unwrap().episodes.iter().map(|e| e.start_step as i64).min();
    let episode = &trace.summary.as_ref().unwrap().episodes[0];
    assert_eq!(markers.first().map(|(s, _)| *s), first, "the first marker appears when its episode starts");
    let m = &markers[0].1[0];
    assert_eq!((m.x(), m.y()), (episode.point.x as f32, episode.point.y as f32), "where it began");
    let marker_labels: Vec<rerun::components::Text> =
        rec.all("/world/contacts", rerun::Points2D::descriptor_labels().component);
    assert_eq!(marker_labels[0].as_str(), format!("R1–S1 @{}", episode.start_step));
    let arrivals = entries.iter().filter(|(_, t)| t.ends_with("arrived")).count();
    assert_eq!(arrivals, report.robots.iter().filter(|r| r.arrived).count());

    let doc: Vec<rerun::components::Text> = rec.all("/report", rerun::TextDocument::descriptor_text().component);
    assert!(doc[0].as_str().contains("VIOLATION") && doc[0].as_str().contains("robot-static 1"), "{}", doc[0].as_str());
}

#[test]
fn a_run_longer_than_a_block_continues_every_line() {
    let (dir, scenario, plan) = setup();
    // R1 stays stuck at the circle, so the run lasts to the limit: two blocks of steps.
    let steps = coati_record::FILE_FLUSH_STEPS as i64 + 44;
    let limit = steps.to_string();
    let o = coati_in(dir.path(), &["sim", &scenario, "--plan", &plan, "--max-steps", &limit, "--rrd", "r.rrd"]);
    assert_eq!(code(&o), 1, "{}", stderr(&o));
    let rec = Recording::read(&dir.path().join("r.rrd"));
    let block = coati_record::FILE_FLUSH_STEPS as i64;
    for path in ["/world/robots", "/metrics/min_clearance"] {
        let temporal = rec.chunks(path).iter().filter(|c| !c.is_static()).count();
        assert_eq!(temporal, 2, "{path}: a chunk per block");
    }
    let temporal = rec.chunks("/metrics/clearance/static").iter().filter(|c| !c.is_static()).count();
    assert_eq!(temporal, 1, "the robots' own clearances: one chunk at the end of the run");
    for path in ["/metrics/min_clearance", "/metrics/clearance/static"] {
        let got: Vec<i64> = rec.scalars(path).iter().map(|(s, _)| *s).collect();
        assert_eq!(got, (0..=steps).collect::<Vec<_>>(), "{path}: every step once");
    }
    let d_safe: Vec<i64> = rec.scalars("/metrics/clearance/d_safe").iter().map(|(s, _)| *s).collect();
    assert_eq!(d_safe, [0, block - 1, block, steps], "each block's ends");
    let arrived = rec.scalars("/metrics/arrived");
    assert_eq!(arrived.iter().map(|(_, v)| v[0]).collect::<Vec<_>>(), [0.0, 1.0, 2.0, 2.0, 2.0]);
    assert_eq!(arrived.iter().rev().take(2).map(|(s, _)| *s).collect::<Vec<_>>(), [steps, block - 1]);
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
    assert!(!rec.has("/world/dynamic") && !rec.has("/metrics/clearance/dynamic"), "no dynamic obstacles");
    for path in rec.chunks.keys().filter(|p| p.starts_with("/metrics/")) {
        let values: Vec<rerun::components::Scalar> = rec.all(path, rerun::Scalars::descriptor_scalars().component);
        assert!(values.iter().all(|v| v.0.0.is_finite()), "{path} holds only finite values");
    }
    let rows = rec.scalars("/metrics/min_clearance");
    assert_eq!(rows.len(), 21, "steps 0 to 20");
    assert!(rows.iter().all(|(_, v)| v.len() == 2), "a value per kind: robots and static");
    assert_eq!(rec.series_names("/metrics/min_clearance"), ["smallest to robots", "smallest to static"]);
}

#[test]
fn a_differential_run_draws_each_heading_from_the_centre_to_the_rim() {
    let dir = tempdir();
    let root = crate::common::root();
    let scenario = root.join("scenarios/differential.toml").display().to_string();
    let plan = root.join("scenarios/baselines/differential-prioritized-s1.plan.json").display().to_string();
    let out = coati_in(dir.path(), &["sim", &scenario, "--plan", &plan, "--rrd", "d.rrd", "--trace", "t.json"]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let trace: Trace = serde_json::from_str(&std::fs::read_to_string(dir.path().join("t.json")).unwrap()).unwrap();
    let rec = Recording::read(&dir.path().join("d.rrd"));
    assert!(rec.entities().contains(&"/world/headings"), "{:?}", rec.entities());
    let rows: Vec<(i64, Vec<rerun::components::LineStrip2D>)> =
        rec.temporal("/world/headings", rerun::LineStrips2D::descriptor_strips().component);
    assert_eq!(rows.len(), trace.steps.len(), "a row per step");
    for (step, strips) in &rows {
        let states = &trace.steps[*step as usize].robots;
        assert_eq!(strips.len(), 4, "a line per differential robot");
        for (line, s) in strips.iter().zip(states) {
            let h = s.heading.unwrap();
            let (centre, rim) = (line.0[0], line.0[1]);
            assert_eq!((centre.x(), centre.y()), (s.position.x as f32, s.position.y as f32));
            let (dx, dy) = ((rim.x() - centre.x()) as f64, (rim.y() - centre.y()) as f64);
            assert!(
                (dx - 0.5 * h.cos()).abs() < 1e-4 && (dy - 0.5 * h.sin()).abs() < 1e-4,
                "step {step}: {dx} {dy} {h}"
            );
        }
    }
}

/// A run of more robots than [`coati_record::DETAILED_UP_TO`] in a row, robot 0 driven into
/// robot 1 and back, robot 50 through a pillar and back, the others standing still.
fn many_robots(cols: usize, rows: usize) -> (String, String) {
    let mut sc = String::from(
        "name = \"many\"\n[world]\nmin = [0.0, 0.0]\n[robot]\nradius = 0.5\nmax_speed = 1.0\nmax_accel = 1.0\n[safety]\nd_safe = 0.5\n",
    );
    sc = sc.replace("min = [0.0, 0.0]\n", &format!("min = [0.0, 0.0]\nmax = [{}.0, {}.0]\n", 4 * cols, 4 * rows));
    let mut plan = Vec::new();
    for k in 0..cols * rows {
        let (x, y) = ((2 + 4 * (k % cols)) as f64, (2 + 4 * (k / cols)) as f64);
        sc.push_str(&format!("[[robots]]\nid = \"A{k}\"\nstart = [{x:.1}, {y:.1}]\ngoal = [{x:.1}, {y:.1}]\n"));
        let way = match k {
            0 => format!("[[{x:.1}, {y:.1}], [{:.1}, {y:.1}], [{x:.1}, {y:.1}]]", x + 4.0),
            50 => format!("[[{x:.1}, {y:.1}], [{:.1}, {y:.1}], [{x:.1}, {y:.1}]]", x + 2.0),
            _ => format!("[[{x:.1}, {y:.1}]]"),
        };
        plan.push(format!("{{\"id\": \"A{k}\", \"waypoints\": {way}}}"));
    }
    sc.push_str("[[static_obstacles]]\nshape = \"circle\"\ncenter = [204.0, 2.0]\nradius = 0.8\n");
    let plan = format!("{{\"format\": \"coati-plan/1\", \"scenario\": \"many\", \"robots\": [{}]}}", plan.join(",\n"));
    (sc, plan)
}

#[test]
fn a_large_run_holds_the_smallest_clearances_and_series_only_for_the_robots_that_touched() {
    let dir = tempdir();
    let (cols, rows) = (100, 12);
    let n = cols * rows;
    assert!(n > coati_record::DETAILED_UP_TO);
    let (text, plan) = many_robots(cols, rows);
    let scenario = write(dir.path(), "many.toml", &text);
    let plan = write(dir.path(), "plan.json", &plan);
    let o = coati_in(dir.path(), &["sim", &scenario, "--plan", &plan, "--rrd", "r.rrd", "--report", "r.json"]);
    assert_eq!(code(&o), 1, "two contacts: {}", stderr(&o));
    let report = Report::parse(&std::fs::read_to_string(dir.path().join("r.json")).unwrap(), "r").unwrap();
    // The robots the report says touched or broke a margin: robots 0 and 1, and 50.
    let flagged: Vec<String> = report
        .robots
        .iter()
        .filter(|r| r.contacts.total() > 0 || report.events.iter().any(|e| e.kind == "margin_started" && e.a == r.id))
        .map(|r| r.id.clone())
        .collect();
    assert_eq!(flagged, ["A0", "A1", "A50"]);

    let rec = Recording::read(&dir.path().join("r.rrd"));
    // Exactly k series per kind, named after those robots, plus the kinds' minima.
    for (path, what) in [("/metrics/clearance/robot", "robots"), ("/metrics/clearance/static", "static")] {
        let names: Vec<String> = flagged.iter().map(|id| format!("{id} to {what}")).collect();
        assert_eq!(rec.series_names(path), names, "{path}");
        let rows = rec.scalars(path);
        assert_eq!(rows.len() as u64, report.steps_simulated + 1, "{path}: a row per step");
        assert!(rows.iter().all(|(_, v)| v.len() == 3), "{path}: a value per robot that touched, not per robot");
    }
    assert!(!rec.has("/metrics/clearance/dynamic"), "no dynamic obstacles");
    assert_eq!(rec.series_names("/metrics/min_clearance"), ["smallest to robots", "smallest to static"]);
    let minima = rec.scalars("/metrics/min_clearance");
    let lowest = minima.iter().map(|(_, v)| v[0]).fold(f64::INFINITY, f64::min);
    assert!(lowest < 0.5, "the contact shows in the smallest clearance to robots: {lowest}");
    let series: usize = rec
        .entities()
        .iter()
        .filter(|p| p.starts_with("/metrics/clearance/") && !p.ends_with("d_safe"))
        .map(|p| rec.series_names(p).len())
        .sum();
    assert_eq!(series, 2 * 3, "k series per kind, for two kinds, among {n} robots");

    // The map of a large run: the robots as dots with their ids on hover, no trails, the
    // planned paths, starts and goals hidden in the default layout.
    assert!(!rec.has("/world/trails"));
    let shown: Vec<rerun::components::ShowLabels> =
        rec.all("/world/robots", rerun::Points2D::descriptor_show_labels().component);
    assert_eq!(shown.iter().map(|s| s.0.0).collect::<Vec<_>>(), [false]);
    let radii: Vec<rerun::components::Radius> = rec.all("/world/robots", rerun::Points2D::descriptor_radii().component);
    assert!(radii.len() == 1 && radii[0].0.0 < 0.0, "one radius in UI points: {radii:?}");
    let positions: Vec<(i64, Vec<rerun::components::Position2D>)> =
        rec.temporal("/world/robots", rerun::Points2D::descriptor_positions().component);
    assert!(positions.iter().all(|(_, p)| p.len() == n), "every robot every step");
    for path in ["world/plans", "world/starts", "world/goals"] {
        let key = format!("/ViewContents/overrides/{path}/visualizers");
        let hidden: Vec<rerun::components::Visible> = rec
            .blueprint
            .iter()
            .filter(|(p, _)| p.ends_with(&key))
            .flat_map(|(_, chunks)| chunks)
            .flat_map(|c| {
                c.iter_component::<rerun::components::Visible>(
                    rerun::external::re_sdk_types::blueprint::archetypes::EntityBehavior::descriptor_visible()
                        .component,
                )
                .flat_map(|v| v.to_vec())
            })
            .collect();
        assert_eq!(hidden.len(), 1, "{path} hidden on the map");
        assert!(!hidden[0].0.0, "{path}");
    }
}
