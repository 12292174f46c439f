//! Reading format v1: one function per table of the file, then the checks of where starts
//! and goals are placed, once everything they depend on is known.
//!
//! [`Scenario::parse`] walks the TOML document itself (with the spans `toml` keeps) instead
//! of deriving `Deserialize`, so that every problem of a file, structural or semantic, is
//! collected in one pass and each one names its line, its entry and what to change.

use super::drive::{self, DriveKeys};
use super::placement::check_placement;
use super::raw::{Raw, RawRobot};
use super::reader::{Reader, Table, entry_name, finish};
use super::{Drive, DynamicObstacle, GridSource, Robot, RobotParams, Scenario, StaticObstacle};
use crate::geom::{Aabb, Shape, Vec2};
use crate::input::InputError;
use crate::lorr::meta::{DelayConfig, DurationModel, EventModel, GoalSource, LorrInfo};
use crate::mapf::GridMap;
use std::collections::BTreeMap;
use toml::de::DeTable;

/// A scenario read from a file, with what is allowed but suspicious.
#[derive(Clone, Debug)]
pub struct Parsed {
    pub scenario: Scenario,
    pub warnings: Vec<String>,
}

/// The keys of the top level, in the order the format lists them.
const TOP_KEYS: [&str; 10] = [
    "name",
    "description",
    "world",
    "grid",
    "robot",
    "safety",
    "robots",
    "static_obstacles",
    "dynamic_obstacles",
    "lorr",
];

/// Where a scenario's map files come from: given the path a `[grid]` table names, the
/// file's name for messages and its text, or why it cannot be read. The library reads no
/// file itself; the binary resolves the path against the scenario's directory.
pub type MapFiles<'a> = &'a dyn Fn(&str) -> Result<(String, String), String>;

impl RawRobot {
    fn complete(&self) -> bool {
        self.drive.is_some()
            && self.id.is_some()
            && self.start.is_some()
            && self.goal.is_some()
            && self.radius.is_some()
            && self.max_speed.is_some()
            && self.max_accel.is_some()
    }
}

/// The `[robot]` table: each default may instead be given by every robot.
#[derive(Clone, Copy, Default)]
struct Defaults {
    present: bool,
    radius: Option<f64>,
    max_speed: Option<f64>,
    max_accel: Option<f64>,
    /// The drive and its turning keys (`drive.rs`).
    drive: DriveKeys,
}

impl Scenario {
    /// Reads and checks a format v1 scenario without its files: a `[grid]` scenario is
    /// refused (read it with [`Scenario::parse_with`]). `source` names the file in messages.
    pub fn parse(text: &str, source: &str) -> Result<Parsed, InputError> {
        Scenario::parse_with(text, source, &|_| Err("the scenario was read without its files".into()))
    }

    /// Reads and checks a format v1 scenario, its map (if it has a `[grid]`) from `maps`.
    /// All problems are returned together (a map with problems of its own gets those,
    /// naming the map file); suspicious but valid content becomes warnings.
    pub fn parse_with(text: &str, source: &str, maps: MapFiles) -> Result<Parsed, InputError> {
        let mut r = Reader::new(text);
        let doc = match DeTable::parse(text) {
            Ok(doc) => doc,
            Err(e) => {
                let at = e.span().map(|s| s.start);
                let mut message = format!("malformed TOML: {}", e.message().trim_end());
                if let Some(snippet) = e.span().and_then(|s| text.get(s)).filter(|s| !s.is_empty() && s.len() <= 40) {
                    message.push_str(&format!(" at `{snippet}`"));
                }
                r.problem(at, "", message);
                return Err(finish(source, r.problems));
            }
        };
        let top = doc.get_ref();
        r.only_keys(top, "", &TOP_KEYS);
        let name = read_name(&mut r, top);
        let description = Reader::get(top, "description").and_then(|v| r.string(v, "description")).unwrap_or_default();
        let mut map_warnings = Vec::new();
        let (world, grid) = match read_grid(&mut r, top) {
            None => (read_world(&mut r, top), None),
            Some((path, cell, at)) => {
                if let Some(v) = Reader::get(top, "world") {
                    let message = "a grid scenario's world is its map's extent; remove [world]";
                    r.problem(Some(v.span().start), "world", message);
                }
                match maps(&path) {
                    Err(e) => {
                        r.problem(Some(at), "grid.map", format!("cannot read {path}: {e}"));
                        (None, None)
                    }
                    Ok((name, text)) => {
                        let parsed = GridMap::parse(&text, &name)?;
                        map_warnings = parsed.warnings;
                        let map = parsed.map;
                        let extent = Vec2::new(map.width as f64 * cell, map.height as f64 * cell);
                        let mut source = GridSource { path, cell, map, rects: 0 };
                        let obstacles = source.obstacles();
                        source.rects = obstacles.len();
                        (Some(Aabb::new(Vec2::ZERO, extent)), Some((source, obstacles, at)))
                    }
                }
            }
        };
        let defaults = read_defaults(&mut r, top);
        let d_safe = read_safety(&mut r, top);
        let lorr = read_lorr(&mut r, top);
        let raw = Raw {
            robots: read_robots(&mut r, top, defaults),
            statics: read_statics(&mut r, top),
            dynamics: read_dynamics(&mut r, top),
            grid,
        };
        check_ids(&mut r, &raw);
        let all_known = raw.robots.iter().all(RawRobot::complete);
        if let (Some(world), Some(d_safe)) = (world, d_safe) {
            check_placement(&mut r, &raw, &world, d_safe);
        }

        if !r.problems.is_empty() || !all_known {
            if r.problems.is_empty() {
                r.problem(None, "", "incomplete scenario");
            }
            return Err(finish(source, r.problems));
        }
        let (Some(name), Some(world), Some(d_safe)) = (name, world, d_safe) else {
            return Err(finish(source, r.problems));
        };
        let mut scenario = assemble(name, description, world, d_safe, defaults, raw);
        scenario.lorr = lorr;
        let mut warnings = warnings(&scenario, source);
        warnings.extend(map_warnings);
        Ok(Parsed { scenario, warnings })
    }
}

fn read_name(r: &mut Reader, top: &Table) -> Option<String> {
    let name = r.required(top, 0, "", "name").and_then(|v| r.string(v, "name"));
    if let (Some(n), Some(v)) = (&name, Reader::get(top, "name"))
        && n.trim().is_empty()
    {
        r.problem(Some(v.span().start), "name", "must not be empty");
    }
    name
}

/// `[world]`: `min` below `max` on both axes.
fn read_world(r: &mut Reader, top: &Table) -> Option<Aabb> {
    let v = r.required(top, 0, "", "world")?;
    let t = r.table(v, "world")?;
    r.only_keys(t, "world", &["min", "max"]);
    let at = v.span().start;
    let min = r.required(t, at, "world", "min").and_then(|v| r.point(v, "world.min"));
    let max = r.required(t, at, "world", "max").and_then(|v| r.point(v, "world.max"));
    let (min, max) = (min?, max?);
    if min.x < max.x && min.y < max.y {
        Some(Aabb::new(min, max))
    } else {
        r.problem(
            Some(at),
            "world",
            format!("min [{}, {}] must be below max [{}, {}] on both axes", min.x, min.y, max.x, max.y),
        );
        None
    }
}

/// `[grid]`: the map file (relative to the scenario file) and the map units per cell.
fn read_grid(r: &mut Reader, top: &Table) -> Option<(String, f64, usize)> {
    let v = Reader::get(top, "grid")?;
    let t = r.table(v, "grid")?;
    r.only_keys(t, "grid", &["map", "cell"]);
    let at = v.span().start;
    let map = r.required(t, at, "grid", "map").and_then(|m| r.string(m, "grid.map"));
    let cell = match Reader::get(t, "cell") {
        Some(c) => r.positive(c, "grid.cell"),
        None => Some(1.0),
    };
    let at = Reader::get(t, "map").map_or(at, |m| m.span().start);
    Some((map?, cell?, at))
}

/// `[robot]`, the defaults of every robot.
fn read_defaults(r: &mut Reader, top: &Table) -> Defaults {
    let mut d = Defaults::default();
    if let Some(v) = Reader::get(top, "robot") {
        d.present = true;
        if let Some(t) = r.table(v, "robot") {
            let mut keys = vec!["radius", "max_speed", "max_accel"];
            keys.extend(drive::KEYS);
            r.only_keys(t, "robot", &keys);
            d.radius = Reader::get(t, "radius").and_then(|v| r.positive(v, "robot.radius"));
            d.max_speed = Reader::get(t, "max_speed").and_then(|v| r.positive(v, "robot.max_speed"));
            d.max_accel = Reader::get(t, "max_accel").and_then(|v| r.positive(v, "robot.max_accel"));
            d.drive = DriveKeys::read(r, t, "robot");
        }
    }
    d
}

/// `[safety]`: `d_safe`, not negative.
fn read_safety(r: &mut Reader, top: &Table) -> Option<f64> {
    let v = r.required(top, 0, "", "safety")?;
    let t = r.table(v, "safety")?;
    r.only_keys(t, "safety", &["d_safe"]);
    let v = r.required(t, v.span().start, "safety", "d_safe")?;
    let x = r.number(v, "safety.d_safe")?;
    if x < 0.0 {
        r.problem(Some(v.span().start), "safety.d_safe", format!("must not be negative, got {x}"));
        return None;
    }
    Some(x)
}

/// `[lorr]`: what a scenario imported from a League of Robot Runners problem keeps of it
/// (`agent_counter`, `agent_size`, `goals`, and the delay model as `[lorr.delay]`).
fn read_lorr(r: &mut Reader, top: &Table) -> Option<LorrInfo> {
    let v = Reader::get(top, "lorr")?;
    let t = r.table(v, "lorr")?;
    let at = v.span().start;
    r.only_keys(t, "lorr", &["agent_counter", "agent_size", "goals", "delay"]);
    let agent_counter =
        r.required(t, at, "lorr", "agent_counter").and_then(|v| r.count(v, "lorr.agent_counter", 1, u32::MAX as u64));
    let agent_size = r.required(t, at, "lorr", "agent_size").and_then(|v| r.positive(v, "lorr.agent_size"));
    let goals = r.required(t, at, "lorr", "goals").and_then(|v| {
        let name = r.string(v, "lorr.goals")?;
        let g = GoalSource::from_name(&name);
        if g.is_none() {
            let names: Vec<&str> = GoalSource::ALL.iter().map(|g| g.name()).collect();
            r.problem(
                Some(v.span().start),
                "lorr.goals",
                format!("unknown value {name:?}; use {}", names.join(" or ")),
            );
        }
        g
    });
    let delay = match Reader::get(t, "delay") {
        None => Some(None),
        Some(d) => read_lorr_delay(r, d).map(Some),
    };
    Some(LorrInfo { agent_counter: agent_counter? as u32, agent_size: agent_size?, goals: goals?, delay: delay? })
}

/// `[lorr.delay]`: the problem's `delayConfig` under snake-case names.
fn read_lorr_delay(r: &mut Reader, v: &super::reader::Value) -> Option<DelayConfig> {
    let t = r.table(v, "lorr.delay")?;
    let at = v.span().start;
    let keys = [
        "seed",
        "min_delay",
        "max_delay",
        "event_model",
        "p_delay",
        "duration_model",
        "gauss_mean_ratio",
        "gauss_std_ratio",
    ];
    r.only_keys(t, "lorr.delay", &keys);
    let e = |k: &str| format!("lorr.delay.{k}");
    let seed = r.required(t, at, "lorr.delay", "seed").and_then(|v| r.count(v, &e("seed"), 0, u32::MAX as u64));
    let min_delay =
        r.required(t, at, "lorr.delay", "min_delay").and_then(|v| r.count(v, &e("min_delay"), 1, u32::MAX as u64));
    let max_delay =
        r.required(t, at, "lorr.delay", "max_delay").and_then(|v| r.count(v, &e("max_delay"), 1, u32::MAX as u64));
    let event_model = r.required(t, at, "lorr.delay", "event_model").and_then(|v| {
        let name = r.string(v, &e("event_model"))?;
        let m = EventModel::from_name(&name);
        if m.is_none() {
            r.problem(
                Some(v.span().start),
                e("event_model"),
                format!("unknown model {name:?}; use \"bernoulli\" or \"poisson\""),
            );
        }
        m
    });
    let p_delay = r.required(t, at, "lorr.delay", "p_delay").and_then(|v| {
        let p = r.number(v, &e("p_delay"))?;
        if !(0.0..=1.0).contains(&p) {
            r.problem(Some(v.span().start), e("p_delay"), format!("must be from 0 to 1, got {p}"));
            return None;
        }
        Some(p)
    });
    let duration_model = r.required(t, at, "lorr.delay", "duration_model").and_then(|v| {
        let name = r.string(v, &e("duration_model"))?;
        let m = DurationModel::from_name(&name);
        if m.is_none() {
            r.problem(
                Some(v.span().start),
                e("duration_model"),
                format!("unknown model {name:?}; use \"uniform\" or \"gaussian\""),
            );
        }
        m
    });
    let ratio = |key: &str, r: &mut Reader| {
        Reader::get(t, key).and_then(|v| {
            let x = r.number(v, &e(key))?;
            if x < 0.0 {
                r.problem(Some(v.span().start), e(key), format!("must not be negative, got {x}"));
                return None;
            }
            Some(x)
        })
    };
    let gauss_mean_ratio = ratio("gauss_mean_ratio", r);
    let gauss_std_ratio = ratio("gauss_std_ratio", r);
    let (min_delay, max_delay) = (min_delay?, max_delay?);
    if max_delay < min_delay {
        r.problem(
            Some(at),
            "lorr.delay",
            format!("max_delay {max_delay} is below min_delay {min_delay}; make max_delay at least min_delay"),
        );
        return None;
    }
    if duration_model == Some(DurationModel::Gaussian)
        && let Some(x) = gauss_mean_ratio
        && x > 1.0
    {
        r.problem(
            Some(at),
            "lorr.delay.gauss_mean_ratio",
            format!("is {x}; a gaussian mean must lie in the span: give 0 to 1"),
        );
        return None;
    }
    Some(DelayConfig {
        seed: seed?,
        min_delay: min_delay as u32,
        max_delay: max_delay as u32,
        event_model: event_model?,
        p_delay: p_delay?,
        duration_model: duration_model?,
        gauss_mean_ratio,
        gauss_std_ratio,
    })
}

/// `[[robots]]`: at least one; each value missing from an entry comes from `[robot]`.
fn read_robots(r: &mut Reader, top: &Table, defaults: Defaults) -> Vec<RawRobot> {
    let mut raw = Vec::new();
    let Some(v) = Reader::get(top, "robots") else {
        r.problem(Some(0), "robots", "no robots: add at least one [[robots]] entry");
        return raw;
    };
    let list = r.tables(v, "robots");
    if list.is_empty() && v.get_ref().as_array().is_some_and(|a| a.is_empty()) {
        r.problem(Some(v.span().start), "robots", "no robots: add at least one [[robots]] entry");
    }
    for (i, (at, t)) in list.into_iter().enumerate() {
        let id = Reader::get(t, "id").and_then(|v| r.string(v, &format!("robots[{i}].id")));
        let entry = entry_name("robots", i, id.as_deref());
        let mut keys = vec!["id", "start", "goal", "radius", "max_speed", "max_accel"];
        keys.extend(drive::KEYS);
        r.only_keys(t, &entry, &keys);
        if Reader::get(t, "id").is_none() {
            r.problem(Some(at), format!("{entry}.id"), "missing; this key is required");
        }
        let start_v = r.required(t, at, &entry, "start");
        let start = start_v.and_then(|v| r.point(v, &format!("{entry}.start")));
        let goal_v = r.required(t, at, &entry, "goal");
        let goal = goal_v.and_then(|v| r.point(v, &format!("{entry}.goal")));
        let param = |key: &str, def: Option<f64>, r: &mut Reader| match Reader::get(t, key) {
            Some(v) => r.positive(v, &format!("{entry}.{key}")),
            None => {
                // A bad default is reported once, at the default, not again for every robot.
                let reported = r.problems.iter().any(|(_, p)| p.entry == format!("robot.{key}"));
                if def.is_none() && (!defaults.present || !reported) {
                    r.problem(
                        Some(at),
                        format!("{entry}.{key}"),
                        format!("missing; set [robot].{key} or {key} in this entry"),
                    );
                }
                def
            }
        };
        let radius = param("radius", defaults.radius, r);
        let max_speed = param("max_speed", defaults.max_speed, r);
        let max_accel = param("max_accel", defaults.max_accel, r);
        let own = DriveKeys::read(r, t, &entry);
        let drive = drive::resolve(r, &entry, at, &own, &defaults.drive);
        raw.push(RawRobot {
            at,
            entry,
            id,
            start,
            goal,
            start_at: start_v.map_or(at, |v| v.span().start),
            goal_at: goal_v.map_or(at, |v| v.span().start),
            radius,
            max_speed,
            max_accel,
            drive,
        });
    }
    let differential = raw.iter().any(|rr| matches!(rr.drive, Some(Drive::Differential(_))));
    drive::check_defaults(r, &defaults.drive, differential);
    raw
}

/// `[[static_obstacles]]`: circles and axis-aligned rectangles, named `S1`, `S2`, … in file
/// order.
fn read_statics(r: &mut Reader, top: &Table) -> Vec<(usize, String, Shape)> {
    let mut statics = Vec::new();
    let Some(v) = Reader::get(top, "static_obstacles") else { return statics };
    for (i, (at, t)) in r.tables(v, "static_obstacles").into_iter().enumerate() {
        let entry = format!("static_obstacles[{i}] (S{})", i + 1);
        let shape = r.required(t, at, &entry, "shape").and_then(|v| r.string(v, &format!("{entry}.shape")));
        match shape.as_deref() {
            Some("circle") => {
                r.only_keys(t, &entry, &["shape", "center", "radius"]);
                let c = r.required(t, at, &entry, "center").and_then(|v| r.point(v, &format!("{entry}.center")));
                let rad = r.required(t, at, &entry, "radius").and_then(|v| r.positive(v, &format!("{entry}.radius")));
                if let (Some(center), Some(radius)) = (c, rad) {
                    statics.push((at, entry, Shape::Circle { center, radius }));
                }
            }
            Some("rect") => {
                r.only_keys(t, &entry, &["shape", "min", "max"]);
                let min = r.required(t, at, &entry, "min").and_then(|v| r.point(v, &format!("{entry}.min")));
                let max = r.required(t, at, &entry, "max").and_then(|v| r.point(v, &format!("{entry}.max")));
                if let (Some(min), Some(max)) = (min, max) {
                    if min.x < max.x && min.y < max.y {
                        statics.push((at, entry, Shape::Rect { min, max }));
                    } else {
                        let message =
                            format!("min [{}, {}] must be below max [{}, {}] on both axes", min.x, min.y, max.x, max.y);
                        r.problem(Some(at), entry, message);
                    }
                }
            }
            Some(other) => {
                let at = Reader::get(t, "shape").map(|v| v.span().start);
                r.problem(at, format!("{entry}.shape"), format!("unknown shape {other:?}; use \"circle\" or \"rect\""));
            }
            None => {}
        }
    }
    statics
}

/// `[[dynamic_obstacles]]`: scripted disks on straight lines.
fn read_dynamics(r: &mut Reader, top: &Table) -> Vec<(usize, String, DynamicObstacle)> {
    let mut dynamics = Vec::new();
    let Some(v) = Reader::get(top, "dynamic_obstacles") else { return dynamics };
    for (i, (at, t)) in r.tables(v, "dynamic_obstacles").into_iter().enumerate() {
        let id = Reader::get(t, "id").and_then(|v| r.string(v, &format!("dynamic_obstacles[{i}].id")));
        let entry = entry_name("dynamic_obstacles", i, id.as_deref());
        r.only_keys(t, &entry, &["id", "start", "goal", "radius", "speed"]);
        if Reader::get(t, "id").is_none() {
            r.problem(Some(at), format!("{entry}.id"), "missing; this key is required");
        }
        let start = r.required(t, at, &entry, "start").and_then(|v| r.point(v, &format!("{entry}.start")));
        let goal = r.required(t, at, &entry, "goal").and_then(|v| r.point(v, &format!("{entry}.goal")));
        let radius = r.required(t, at, &entry, "radius").and_then(|v| r.positive(v, &format!("{entry}.radius")));
        let speed = r.required(t, at, &entry, "speed").and_then(|v| r.positive(v, &format!("{entry}.speed")));
        if let (Some(id), Some(start), Some(goal), Some(radius), Some(speed)) = (id, start, goal, radius, speed) {
            dynamics.push((at, entry, DynamicObstacle { id, start, goal, radius, speed }));
        }
    }
    dynamics
}

/// Ids are unique among robots and dynamic obstacles together (they share the report's
/// namespace), and not empty.
fn check_ids(r: &mut Reader, raw: &Raw) {
    let mut seen: BTreeMap<&str, &str> = BTreeMap::new();
    let robots = raw.robots.iter().filter_map(|rr| rr.id.as_deref().map(|id| (rr.at, rr.entry.as_str(), id)));
    let dynamics = raw.dynamics.iter().map(|(at, e, d)| (*at, e.as_str(), d.id.as_str()));
    for (at, entry, id) in robots.chain(dynamics) {
        if id.trim().is_empty() {
            r.problem(Some(at), format!("{entry}.id"), "must not be empty");
        } else if let Some(first) = seen.get(id) {
            let message = format!(
                "duplicate id {id:?}, already used by {first}; give each robot and dynamic obstacle its own id"
            );
            r.problem(Some(at), format!("{entry}.id"), message);
        } else {
            seen.insert(id, entry);
        }
    }
}

/// The scenario from tables that were all read without a problem.
fn assemble(name: String, description: String, world: Aabb, d_safe: f64, defaults: Defaults, raw: Raw) -> Scenario {
    let robots: Vec<Robot> = raw
        .robots
        .into_iter()
        .filter_map(|rr| {
            let params = RobotParams { radius: rr.radius?, max_speed: rr.max_speed?, max_accel: rr.max_accel? };
            Some(Robot { id: rr.id?, start: rr.start?, goal: rr.goal?, params, drive: rr.drive? })
        })
        .collect();
    let first = &robots[0].params;
    let robot_defaults = RobotParams {
        radius: defaults.radius.unwrap_or(first.radius),
        max_speed: defaults.max_speed.unwrap_or(first.max_speed),
        max_accel: defaults.max_accel.unwrap_or(first.max_accel),
    };
    let mut static_obstacles: Vec<StaticObstacle> = raw
        .statics
        .into_iter()
        .enumerate()
        .map(|(i, (_, _, shape))| StaticObstacle { id: format!("S{}", i + 1), shape })
        .collect();
    let grid = raw.grid.map(|(g, obstacles, _)| {
        static_obstacles.extend(obstacles);
        g
    });
    let dynamic_obstacles = raw.dynamics.into_iter().map(|(_, _, d)| d).collect();
    Scenario {
        name,
        description,
        world,
        robot_defaults,
        d_safe,
        robots,
        static_obstacles,
        dynamic_obstacles,
        grid,
        lorr: None,
    }
}

/// What is allowed but suspicious: scripted bodies pass through static obstacles, and an
/// obstacle outside the world is probably a typing mistake.
fn warnings(s: &Scenario, source: &str) -> Vec<String> {
    let mut warnings = Vec::new();
    for d in &s.dynamic_obstacles {
        let crosses = |o: &&StaticObstacle| o.shape.segment_sdf(d.start, d.goal) - d.radius < 0.0;
        for o in s.file_obstacles().iter().filter(crosses) {
            warnings.push(format!(
                "{source}: dynamic obstacle {} passes through static obstacle {} (scripted bodies ignore static ones)",
                d.id, o.id
            ));
        }
        if let Some(g) = &s.grid {
            let n = s.static_obstacles[s.static_obstacles.len() - g.rects..].iter().filter(crosses).count();
            if n > 0 {
                warnings.push(format!(
                    "{source}: dynamic obstacle {} passes through {n} blocks of blocked cells of {} (scripted bodies ignore static ones)",
                    d.id, g.path
                ));
            }
        }
    }
    for o in s.file_obstacles() {
        let (c, rad) = o.shape.bounding();
        if s.world.sdf(c) > rad {
            warnings.push(format!("{source}: static obstacle {} lies outside the world", o.id));
        }
    }
    warnings
}
