//! Scenario format v1: the world, the robots and the obstacles, read from TOML.
//!
//! [`Scenario::parse`] walks the TOML document itself (with the spans `toml` keeps) instead
//! of deriving `Deserialize`, so that every problem of a file, structural or semantic, is
//! collected in one pass and each one names its line, its entry and what to change.

use crate::geom::{Aabb, Shape, Vec2};
use std::collections::BTreeMap;
use std::fmt;
use toml::Spanned;
use toml::de::{DeTable, DeValue};

/// The format version this module reads and writes.
pub const SCENARIO_FORMAT: &str = "coati-scenario/1";

/// Motion limits of one robot. A step is one unit of time everywhere.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RobotParams {
    /// Disk radius, map units.
    pub radius: f64,
    /// Map units per step.
    pub max_speed: f64,
    /// Map units per step squared.
    pub max_accel: f64,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Robot {
    pub id: String,
    pub start: Vec2,
    pub goal: Vec2,
    pub params: RobotParams,
}

/// A scripted disk that moves in a straight line from `start` to `goal` at `speed`,
/// then stays at its goal. It ignores everything else (it passes through static obstacles).
#[derive(Clone, Debug, PartialEq)]
pub struct DynamicObstacle {
    pub id: String,
    pub start: Vec2,
    pub goal: Vec2,
    pub radius: f64,
    pub speed: f64,
}

impl DynamicObstacle {
    /// Centre at time `t` (steps). The one motion model of the project: the planners'
    /// predictions, the objective and the simulator's kinematic bodies all call this.
    pub fn position_at(&self, t: f64) -> Vec2 {
        let d = self.goal - self.start;
        let len = d.norm();
        if len == 0.0 || t <= 0.0 {
            return self.start;
        }
        let s = (self.speed * t).min(len);
        self.start + d * (s / len)
    }

    /// Step at which the obstacle reaches its goal and stops.
    pub fn arrival_time(&self) -> f64 {
        self.start.dist(self.goal) / self.speed
    }
}

/// A static obstacle: its exact shape, and the name used in reports (`S1`, `S2`, … in
/// file order).
#[derive(Clone, Debug, PartialEq)]
pub struct StaticObstacle {
    pub id: String,
    pub shape: Shape,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    pub name: String,
    pub description: String,
    pub world: Aabb,
    /// The `[robot]` defaults, as written (each robot carries its resolved values).
    pub robot_defaults: RobotParams,
    /// Clearance required beyond touching.
    pub d_safe: f64,
    pub robots: Vec<Robot>,
    pub static_obstacles: Vec<StaticObstacle>,
    pub dynamic_obstacles: Vec<DynamicObstacle>,
}

impl Scenario {
    /// Minimum centre distance between robots `i` and `j`: D_min = r_i + r_j + d_safe.
    pub fn d_min(&self, i: usize, j: usize) -> f64 {
        self.robots[i].params.radius + self.robots[j].params.radius + self.d_safe
    }

    /// Inflation of static obstacles for robot `i`: radius + d_safe.
    pub fn inflation(&self, i: usize) -> f64 {
        self.robots[i].params.radius + self.d_safe
    }

    pub fn robot_index(&self, id: &str) -> Option<usize> {
        self.robots.iter().position(|r| r.id == id)
    }

    /// Writes the scenario back as format v1 TOML, in a fixed layout (the same scenario
    /// always gives the same bytes). Per-robot values equal to the defaults are omitted.
    pub fn to_toml(&self) -> String {
        use std::fmt::Write;
        let mut s = String::new();
        let v = |p: Vec2| format!("[{}, {}]", num(p.x), num(p.y));
        let _ = writeln!(s, "name = {}", quote(&self.name));
        let _ = writeln!(s, "description = {}", quote(&self.description));
        let _ = writeln!(s, "\n[world]\nmin = {}\nmax = {}", v(self.world.min), v(self.world.max));
        let d = self.robot_defaults;
        let _ = writeln!(
            s,
            "\n[robot]\nradius = {}\nmax_speed = {}\nmax_accel = {}",
            num(d.radius),
            num(d.max_speed),
            num(d.max_accel)
        );
        let _ = writeln!(s, "\n[safety]\nd_safe = {}", num(self.d_safe));
        for r in &self.robots {
            let _ = writeln!(s, "\n[[robots]]\nid = {}\nstart = {}\ngoal = {}", quote(&r.id), v(r.start), v(r.goal));
            for (key, val, def) in [
                ("radius", r.params.radius, d.radius),
                ("max_speed", r.params.max_speed, d.max_speed),
                ("max_accel", r.params.max_accel, d.max_accel),
            ] {
                if val != def {
                    let _ = writeln!(s, "{key} = {}", num(val));
                }
            }
        }
        for o in &self.static_obstacles {
            match o.shape {
                Shape::Circle { center, radius } => {
                    let _ = writeln!(
                        s,
                        "\n[[static_obstacles]]\nshape = \"circle\"\ncenter = {}\nradius = {}",
                        v(center),
                        num(radius)
                    );
                }
                Shape::Rect { min, max } => {
                    let _ = writeln!(s, "\n[[static_obstacles]]\nshape = \"rect\"\nmin = {}\nmax = {}", v(min), v(max));
                }
            }
        }
        for o in &self.dynamic_obstacles {
            let _ = writeln!(
                s,
                "\n[[dynamic_obstacles]]\nid = {}\nstart = {}\ngoal = {}\nradius = {}\nspeed = {}",
                quote(&o.id),
                v(o.start),
                v(o.goal),
                num(o.radius),
                num(o.speed)
            );
        }
        s
    }
}

/// A float as TOML: always with a decimal point, shortest round-trip digits.
fn num(x: f64) -> String {
    let s = format!("{x:?}");
    if s.contains('.') || s.contains('e') || s.contains("inf") || s.contains("NaN") { s } else { format!("{s}.0") }
}

fn quote(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\t' => out.push_str("\\t"),
            // TOML allows no control character in a basic string but the tab: C0 and DEL.
            c if (c as u32) < 0x20 || c == '\u{7f}' => out.push_str(&format!("\\u{:04X}", c as u32)),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// One thing wrong with an input file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Problem {
    /// 1-based line and column, where known.
    pub position: Option<(usize, usize)>,
    /// The entry concerned, e.g. `robots[2] (R3).start`.
    pub entry: String,
    /// What is wrong and what to change.
    pub message: String,
}

/// For each id that appeared earlier in `ids`: its index and the index of its first
/// appearance. One map lookup per id, so a hostile file with many ids stays linear.
pub fn repeated_ids<'a>(ids: impl IntoIterator<Item = &'a str>) -> BTreeMap<usize, usize> {
    let mut first = BTreeMap::new();
    let mut repeats = BTreeMap::new();
    for (k, id) in ids.into_iter().enumerate() {
        if let Some(&f) = first.get(id) {
            repeats.insert(k, f);
        } else {
            first.insert(id, k);
        }
    }
    repeats
}

/// Every problem found in one input file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct InputError {
    /// The file as the user named it.
    pub source: String,
    pub problems: Vec<Problem>,
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let n = self.problems.len();
        write!(f, "{}: {} problem{}", self.source, n, if n == 1 { "" } else { "s" })?;
        for p in &self.problems {
            write!(f, "\n  {}", self.source)?;
            if let Some((line, col)) = p.position {
                write!(f, ":{line}:{col}")?;
            }
            if p.entry.is_empty() {
                write!(f, ": {}", p.message)?;
            } else {
                write!(f, ": {}: {}", p.entry, p.message)?;
            }
        }
        Ok(())
    }
}

impl std::error::Error for InputError {}

/// A scenario read from a file, with what is allowed but suspicious.
#[derive(Clone, Debug)]
pub struct Parsed {
    pub scenario: Scenario,
    pub warnings: Vec<String>,
}

/// Collects problems while walking a TOML document.
struct Reader<'a> {
    text: &'a str,
    problems: Vec<(usize, Problem)>,
}

type Table<'i> = DeTable<'i>;
type Value<'i> = Spanned<DeValue<'i>>;

impl<'a> Reader<'a> {
    fn position(&self, offset: usize) -> (usize, usize) {
        let before = &self.text[..offset.min(self.text.len())];
        let line = before.matches('\n').count() + 1;
        let col = before.rfind('\n').map_or(before.len(), |i| before.len() - i - 1) + 1;
        (line, col)
    }

    fn problem(&mut self, offset: Option<usize>, entry: impl Into<String>, message: impl Into<String>) {
        let position = offset.map(|o| self.position(o));
        self.problems
            .push((offset.unwrap_or(usize::MAX), Problem { position, entry: entry.into(), message: message.into() }));
    }

    /// Reports keys of `table` that are not in `allowed`.
    fn only_keys(&mut self, table: &Table, entry: &str, allowed: &[&str]) {
        for (k, _) in table.iter() {
            if !allowed.contains(&k.get_ref().as_ref()) {
                let name = if entry.is_empty() { k.get_ref().to_string() } else { format!("{entry}.{}", k.get_ref()) };
                self.problem(
                    Some(k.span().start),
                    name,
                    format!("unknown key; the keys allowed here are {}", allowed.join(", ")),
                );
            }
        }
    }

    fn get<'t, 'i>(table: &'t Table<'i>, key: &str) -> Option<&'t Value<'i>> {
        table.iter().find(|(k, _)| k.get_ref().as_ref() == key).map(|(_, v)| v)
    }

    fn required<'t, 'i>(&mut self, table: &'t Table<'i>, at: usize, entry: &str, key: &str) -> Option<&'t Value<'i>> {
        let v = Self::get(table, key);
        if v.is_none() {
            self.problem(Some(at), join(entry, key), "missing; this key is required");
        }
        v
    }

    fn number(&mut self, v: &Value, entry: &str) -> Option<f64> {
        let x = match v.get_ref() {
            DeValue::Float(f) => parse_float(f.as_str()),
            DeValue::Integer(i) => i64::from_str_radix(i.as_str(), i.radix()).ok().map(|i| i as f64),
            other => {
                self.problem(Some(v.span().start), entry, format!("expected a number, found {}", other.type_str()));
                return None;
            }
        };
        match x {
            Some(x) if x.is_finite() => Some(x),
            _ => {
                self.problem(Some(v.span().start), entry, "must be a finite number (NaN and infinity are not allowed)");
                None
            }
        }
    }

    fn positive(&mut self, v: &Value, entry: &str) -> Option<f64> {
        let x = self.number(v, entry)?;
        if x <= 0.0 {
            self.problem(Some(v.span().start), entry, format!("must be positive, got {x}"));
            return None;
        }
        Some(x)
    }

    fn point(&mut self, v: &Value, entry: &str) -> Option<Vec2> {
        let Some(items) = v.get_ref().as_array() else {
            self.problem(
                Some(v.span().start),
                entry,
                format!("expected a point [x, y], found {}", v.get_ref().type_str()),
            );
            return None;
        };
        if items.len() != 2 {
            self.problem(
                Some(v.span().start),
                entry,
                format!("expected a point [x, y], found {} numbers", items.len()),
            );
            return None;
        }
        let x = self.number(&items[0], entry);
        let y = self.number(&items[1], entry);
        Some(Vec2::new(x?, y?))
    }

    fn string(&mut self, v: &Value, entry: &str) -> Option<String> {
        match v.get_ref().as_str() {
            Some(s) => Some(s.to_string()),
            None => {
                self.problem(
                    Some(v.span().start),
                    entry,
                    format!("expected a string, found {}", v.get_ref().type_str()),
                );
                None
            }
        }
    }

    fn table<'t, 'i>(&mut self, v: &'t Value<'i>, entry: &str) -> Option<&'t Table<'i>> {
        let t = v.get_ref().as_table();
        if t.is_none() {
            self.problem(Some(v.span().start), entry, format!("expected a table, found {}", v.get_ref().type_str()));
        }
        t
    }

    /// The tables of an array of tables such as `[[robots]]`.
    fn tables<'t, 'i>(&mut self, v: &'t Value<'i>, entry: &str) -> Vec<(usize, &'t Table<'i>)> {
        let Some(items) = v.get_ref().as_array() else {
            self.problem(
                Some(v.span().start),
                entry,
                format!("expected an array of tables ([[{entry}]]), found {}", v.get_ref().type_str()),
            );
            return Vec::new();
        };
        let mut out = Vec::new();
        for (i, item) in items.iter().enumerate() {
            if let Some(t) = self.table(item, &format!("{entry}[{i}]")) {
                out.push((item.span().start, t));
            }
        }
        out
    }
}

fn join(entry: &str, key: &str) -> String {
    if entry.is_empty() { key.to_string() } else { format!("{entry}.{key}") }
}

fn parse_float(s: &str) -> Option<f64> {
    let t = s.trim_start_matches('+');
    match t {
        "nan" | "-nan" => Some(f64::NAN),
        "inf" => Some(f64::INFINITY),
        "-inf" => Some(f64::NEG_INFINITY),
        _ => t.replace('_', "").parse().ok(),
    }
}

/// An entry's name in messages: `robots[2] (R3)` when the id is known.
fn entry_name(kind: &str, i: usize, id: Option<&str>) -> String {
    match id {
        Some(id) => format!("{kind}[{i}] ({id})"),
        None => format!("{kind}[{i}]"),
    }
}

struct RawRobot {
    at: usize,
    entry: String,
    id: Option<String>,
    start: Option<Vec2>,
    goal: Option<Vec2>,
    start_at: usize,
    goal_at: usize,
    radius: Option<f64>,
    max_speed: Option<f64>,
    max_accel: Option<f64>,
}

impl Scenario {
    /// Reads and checks a format v1 scenario. `source` names the file in messages.
    /// All problems are returned together; suspicious but valid content becomes warnings.
    pub fn parse(text: &str, source: &str) -> Result<Parsed, InputError> {
        let doc = match DeTable::parse(text) {
            Ok(doc) => doc,
            Err(e) => {
                let mut r = Reader { text, problems: Vec::new() };
                let at = e.span().map(|s| s.start);
                let mut message = format!("malformed TOML: {}", e.message().trim_end());
                if let Some(snippet) = e.span().and_then(|s| text.get(s)).filter(|s| !s.is_empty() && s.len() <= 40) {
                    message.push_str(&format!(" at `{snippet}`"));
                }
                r.problem(at, "", message);
                return Err(finish(source, r.problems));
            }
        };
        let mut r = Reader { text, problems: Vec::new() };
        let top = doc.get_ref();
        r.only_keys(
            top,
            "",
            &["name", "description", "world", "robot", "safety", "robots", "static_obstacles", "dynamic_obstacles"],
        );

        let name = r.required(top, 0, "", "name").and_then(|v| r.string(v, "name"));
        if let (Some(n), Some(v)) = (&name, Reader::get(top, "name"))
            && n.trim().is_empty()
        {
            r.problem(Some(v.span().start), "name", "must not be empty");
        }
        let description = Reader::get(top, "description").and_then(|v| r.string(v, "description")).unwrap_or_default();

        // [world]
        let mut world = None;
        if let Some(v) = r.required(top, 0, "", "world")
            && let Some(t) = r.table(v, "world")
        {
            r.only_keys(t, "world", &["min", "max"]);
            let at = v.span().start;
            let min = r.required(t, at, "world", "min").and_then(|v| r.point(v, "world.min"));
            let max = r.required(t, at, "world", "max").and_then(|v| r.point(v, "world.max"));
            if let (Some(min), Some(max)) = (min, max) {
                if min.x < max.x && min.y < max.y {
                    world = Some(Aabb::new(min, max));
                } else {
                    r.problem(
                        Some(at),
                        "world",
                        format!("min [{}, {}] must be below max [{}, {}] on both axes", min.x, min.y, max.x, max.y),
                    );
                }
            }
        }

        // [robot] defaults: each key may instead be given by every robot.
        let mut defaults = (None, None, None);
        let robot_table = Reader::get(top, "robot");
        if let Some(v) = robot_table
            && let Some(t) = r.table(v, "robot")
        {
            r.only_keys(t, "robot", &["radius", "max_speed", "max_accel"]);
            defaults.0 = Reader::get(t, "radius").and_then(|v| r.positive(v, "robot.radius"));
            defaults.1 = Reader::get(t, "max_speed").and_then(|v| r.positive(v, "robot.max_speed"));
            defaults.2 = Reader::get(t, "max_accel").and_then(|v| r.positive(v, "robot.max_accel"));
        }

        // [safety]
        let mut d_safe = None;
        if let Some(v) = r.required(top, 0, "", "safety")
            && let Some(t) = r.table(v, "safety")
        {
            r.only_keys(t, "safety", &["d_safe"]);
            if let Some(v) = r.required(t, v.span().start, "safety", "d_safe")
                && let Some(x) = r.number(v, "safety.d_safe")
            {
                if x < 0.0 {
                    r.problem(Some(v.span().start), "safety.d_safe", format!("must not be negative, got {x}"));
                } else {
                    d_safe = Some(x);
                }
            }
        }

        // [[robots]]
        let mut raw = Vec::new();
        match Reader::get(top, "robots") {
            None => r.problem(Some(0), "robots", "no robots: add at least one [[robots]] entry"),
            Some(v) => {
                let list = r.tables(v, "robots");
                if list.is_empty() && v.get_ref().as_array().is_some_and(|a| a.is_empty()) {
                    r.problem(Some(v.span().start), "robots", "no robots: add at least one [[robots]] entry");
                }
                for (i, (at, t)) in list.into_iter().enumerate() {
                    let id = Reader::get(t, "id").and_then(|v| r.string(v, &format!("robots[{i}].id")));
                    let entry = entry_name("robots", i, id.as_deref());
                    r.only_keys(t, &entry, &["id", "start", "goal", "radius", "max_speed", "max_accel"]);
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
                            if def.is_none() && (robot_table.is_none() || !defaults_error_reported(r, key)) {
                                r.problem(
                                    Some(at),
                                    format!("{entry}.{key}"),
                                    format!("missing; set [robot].{key} or {key} in this entry"),
                                );
                            }
                            def
                        }
                    };
                    let radius = param("radius", defaults.0, &mut r);
                    let max_speed = param("max_speed", defaults.1, &mut r);
                    let max_accel = param("max_accel", defaults.2, &mut r);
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
                    });
                }
            }
        }

        // [[static_obstacles]]
        let mut statics: Vec<(usize, String, Shape)> = Vec::new();
        if let Some(v) = Reader::get(top, "static_obstacles") {
            for (i, (at, t)) in r.tables(v, "static_obstacles").into_iter().enumerate() {
                let entry = format!("static_obstacles[{i}] (S{})", i + 1);
                let shape = r.required(t, at, &entry, "shape").and_then(|v| r.string(v, &format!("{entry}.shape")));
                match shape.as_deref() {
                    Some("circle") => {
                        r.only_keys(t, &entry, &["shape", "center", "radius"]);
                        let c =
                            r.required(t, at, &entry, "center").and_then(|v| r.point(v, &format!("{entry}.center")));
                        let rad =
                            r.required(t, at, &entry, "radius").and_then(|v| r.positive(v, &format!("{entry}.radius")));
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
                                r.problem(
                                    Some(at),
                                    entry,
                                    format!(
                                        "min [{}, {}] must be below max [{}, {}] on both axes",
                                        min.x, min.y, max.x, max.y
                                    ),
                                );
                            }
                        }
                    }
                    Some(other) => {
                        let at = Reader::get(t, "shape").map(|v| v.span().start);
                        r.problem(
                            at,
                            format!("{entry}.shape"),
                            format!("unknown shape {other:?}; use \"circle\" or \"rect\""),
                        );
                    }
                    None => {}
                }
            }
        }

        // [[dynamic_obstacles]]
        let mut dynamics: Vec<(usize, String, DynamicObstacle)> = Vec::new();
        if let Some(v) = Reader::get(top, "dynamic_obstacles") {
            for (i, (at, t)) in r.tables(v, "dynamic_obstacles").into_iter().enumerate() {
                let id = Reader::get(t, "id").and_then(|v| r.string(v, &format!("dynamic_obstacles[{i}].id")));
                let entry = entry_name("dynamic_obstacles", i, id.as_deref());
                r.only_keys(t, &entry, &["id", "start", "goal", "radius", "speed"]);
                if Reader::get(t, "id").is_none() {
                    r.problem(Some(at), format!("{entry}.id"), "missing; this key is required");
                }
                let start = r.required(t, at, &entry, "start").and_then(|v| r.point(v, &format!("{entry}.start")));
                let goal = r.required(t, at, &entry, "goal").and_then(|v| r.point(v, &format!("{entry}.goal")));
                let radius =
                    r.required(t, at, &entry, "radius").and_then(|v| r.positive(v, &format!("{entry}.radius")));
                let speed = r.required(t, at, &entry, "speed").and_then(|v| r.positive(v, &format!("{entry}.speed")));
                if let (Some(id), Some(start), Some(goal), Some(radius), Some(speed)) = (id, start, goal, radius, speed)
                {
                    dynamics.push((at, entry, DynamicObstacle { id, start, goal, radius, speed }));
                }
            }
        }

        // Ids: unique among robots and dynamic obstacles (they share the report's namespace).
        let mut seen: BTreeMap<String, String> = BTreeMap::new();
        let ids = raw
            .iter()
            .filter_map(|rr| rr.id.clone().map(|id| (rr.at, rr.entry.clone(), id)))
            .chain(dynamics.iter().map(|(at, e, d)| (*at, e.clone(), d.id.clone())))
            .collect::<Vec<_>>();
        for (at, entry, id) in ids {
            if id.trim().is_empty() {
                r.problem(Some(at), format!("{entry}.id"), "must not be empty");
            } else if let Some(first) = seen.get(&id) {
                r.problem(
                    Some(at),
                    format!("{entry}.id"),
                    format!(
                        "duplicate id {id:?}, already used by {first}; give each robot and dynamic obstacle its own id"
                    ),
                );
            } else {
                seen.insert(id, entry);
            }
        }

        // Geometry of starts and goals, once everything they depend on is known.
        let all_known = raw.iter().all(|rr| {
            rr.id.is_some()
                && rr.start.is_some()
                && rr.goal.is_some()
                && rr.radius.is_some()
                && rr.max_speed.is_some()
                && rr.max_accel.is_some()
        });
        if let (Some(world), Some(d_safe)) = (world, d_safe) {
            for rr in &raw {
                let (Some(start), Some(goal), Some(radius)) = (rr.start, rr.goal, rr.radius) else { continue };
                for (what, p, at) in [("start", start, rr.start_at), ("goal", goal, rr.goal_at)] {
                    let inner = world.inner_margin(p);
                    if inner < radius {
                        r.problem(Some(at), format!("{}.{what}", rr.entry), format!("[{}, {}] puts the robot's disk (radius {radius}) outside the world {:?}..{:?}; move it at least {radius} inside", p.x, p.y, [world.min.x, world.min.y], [world.max.x, world.max.y]));
                    }
                    for (_, oentry, shape) in &statics {
                        let d = shape.sdf(p);
                        if d < radius + d_safe {
                            r.problem(Some(at), format!("{}.{what}", rr.entry), format!("[{}, {}] is {} from {oentry}, closer than radius + d_safe = {}; move it away from the obstacle", p.x, p.y, round4(d), radius + d_safe));
                        }
                    }
                }
            }
            for (what, pick) in [("start", 0usize), ("goal", 1usize)] {
                for i in 0..raw.len() {
                    for j in (i + 1)..raw.len() {
                        let (a, b) = (&raw[i], &raw[j]);
                        let pa = if pick == 0 { a.start } else { a.goal };
                        let pb = if pick == 0 { b.start } else { b.goal };
                        let (Some(pa), Some(pb), Some(ra), Some(rb)) = (pa, pb, a.radius, b.radius) else { continue };
                        let dmin = ra + rb + d_safe;
                        let d = pa.dist(pb);
                        if d < dmin {
                            let at = if pick == 0 { b.start_at } else { b.goal_at };
                            r.problem(Some(at), format!("{}.{what}", b.entry), format!("is {} from the {what} of {}, closer than D_min = {dmin}; place the two {what}s at least {dmin} apart", round4(d), a.entry));
                        }
                    }
                }
            }
            for (at, entry, d) in &dynamics {
                for (what, p) in [("start", d.start), ("goal", d.goal)] {
                    if !world.contains(p) {
                        r.problem(
                            Some(*at),
                            format!("{entry}.{what}"),
                            format!("[{}, {}] is outside the world; move it inside", p.x, p.y),
                        );
                    }
                }
            }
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
        let robots: Vec<Robot> = raw
            .into_iter()
            .filter_map(|rr| {
                let params = RobotParams { radius: rr.radius?, max_speed: rr.max_speed?, max_accel: rr.max_accel? };
                Some(Robot { id: rr.id?, start: rr.start?, goal: rr.goal?, params })
            })
            .collect();
        let first = &robots[0].params;
        let robot_defaults = RobotParams {
            radius: defaults.0.unwrap_or(first.radius),
            max_speed: defaults.1.unwrap_or(first.max_speed),
            max_accel: defaults.2.unwrap_or(first.max_accel),
        };
        let static_obstacles: Vec<StaticObstacle> = statics
            .into_iter()
            .enumerate()
            .map(|(i, (_, _, shape))| StaticObstacle { id: format!("S{}", i + 1), shape })
            .collect();
        let dynamic_obstacles: Vec<DynamicObstacle> = dynamics.into_iter().map(|(_, _, d)| d).collect();

        let mut warnings = Vec::new();
        for d in &dynamic_obstacles {
            for s in &static_obstacles {
                let gap = s.shape.segment_sdf(d.start, d.goal) - d.radius;
                if gap < 0.0 {
                    warnings.push(format!("{source}: dynamic obstacle {} passes through static obstacle {} (scripted bodies ignore static ones)", d.id, s.id));
                }
            }
        }
        for s in &static_obstacles {
            let (c, rad) = s.shape.bounding();
            if world.sdf(c) > rad {
                warnings.push(format!("{source}: static obstacle {} lies outside the world", s.id));
            }
        }
        Ok(Parsed {
            scenario: Scenario {
                name,
                description,
                world,
                robot_defaults,
                d_safe,
                robots,
                static_obstacles,
                dynamic_obstacles,
            },
            warnings,
        })
    }
}

/// Whether the `[robot]` table already carries an error for `key` (a bad default is
/// reported once, at the default, not again for every robot).
fn defaults_error_reported(r: &Reader, key: &str) -> bool {
    let entry = format!("robot.{key}");
    r.problems.iter().any(|(_, p)| p.entry == entry)
}

fn finish(source: &str, mut problems: Vec<(usize, Problem)>) -> InputError {
    problems.sort_by_key(|(at, _)| *at);
    InputError { source: source.to_string(), problems: problems.into_iter().map(|(_, p)| p).collect() }
}

/// Rounds for messages, so that a distance reads `2.8284` rather than 17 digits.
pub(crate) fn round4(x: f64) -> f64 {
    (x * 1e4).round() / 1e4
}

#[cfg(test)]
mod tests {
    use super::*;

    const BASE: &str = r#"name = "t"
description = "test"
[world]
min = [0.0, 0.0]
max = [100.0, 100.0]
[robot]
radius = 1.0
max_speed = 1.0
max_accel = 0.5
[safety]
d_safe = 1.0
[[robots]]
id = "R1"
start = [5.0, 95.0]
goal = [40.0, 13.0]
[[robots]]
id = "R2"
start = [20.0, 95.0]
goal = [60.0, 13.0]
[[static_obstacles]]
shape = "circle"
center = [10.0, 80.0]
radius = 4.0
[[static_obstacles]]
shape = "rect"
min = [40.0, 40.0]
max = [50.0, 60.0]
[[dynamic_obstacles]]
id = "D1"
start = [15.0, 40.0]
goal = [35.0, 85.0]
radius = 1.5
speed = 0.5
"#;

    fn errors(text: &str) -> Vec<String> {
        match Scenario::parse(text, "s.toml") {
            Ok(_) => panic!("expected errors for:\n{text}"),
            Err(e) => e.to_string().lines().skip(1).map(|l| l.trim().to_string()).collect(),
        }
    }

    #[test]
    fn base_scenario_parses_exactly() {
        let p = Scenario::parse(BASE, "s.toml").unwrap();
        let s = p.scenario;
        assert_eq!(s.robots.len(), 2);
        assert_eq!(s.robots[1].goal, Vec2::new(60.0, 13.0));
        assert_eq!(s.robots[0].params, RobotParams { radius: 1.0, max_speed: 1.0, max_accel: 0.5 });
        assert_eq!(s.static_obstacles[1].id, "S2");
        assert_eq!(s.static_obstacles[1].shape, Shape::Rect { min: Vec2::new(40.0, 40.0), max: Vec2::new(50.0, 60.0) });
        assert_eq!(s.d_min(0, 1), 3.0);
        assert!(p.warnings.is_empty(), "{:?}", p.warnings);
    }

    #[test]
    fn to_toml_round_trips() {
        let s = Scenario::parse(BASE, "s.toml").unwrap().scenario;
        let again = Scenario::parse(&s.to_toml(), "again.toml").unwrap().scenario;
        assert_eq!(s, again);
    }

    // Found with the `scenario` fuzz target's round-trip check: `quote` escaped the C0 controls but
    // wrote DEL (U+007F) as it is, and TOML forbids it raw in a basic string, so `to_toml`
    // of a scenario whose name or id held `\u007F` gave a file that does not parse.
    #[test]
    fn scenario_with_a_delete_character_in_a_name_round_trips() {
        let text =
            BASE.replacen("name = \"t\"", "name = \"t\\u007Fx\"", 1).replacen("id = \"R2\"", "id = \"R\\u007F2\"", 1);
        let s = Scenario::parse(&text, "s.toml").unwrap().scenario;
        assert_eq!(s.name, "t\u{7f}x");
        let written = s.to_toml();
        assert!(written.contains("name = \"t\\u007Fx\""), "{written}");
        let again = Scenario::parse(&written, "again.toml").unwrap_or_else(|e| panic!("{e}\n{written}")).scenario;
        assert_eq!(again, s);
    }

    #[test]
    fn robot_entries_override_defaults() {
        let text = BASE.replacen("goal = [60.0, 13.0]", "goal = [60.0, 13.0]\nradius = 2.0\nmax_speed = 0.5", 1);
        let s = Scenario::parse(&text, "s.toml").unwrap().scenario;
        assert_eq!(s.robots[1].params, RobotParams { radius: 2.0, max_speed: 0.5, max_accel: 0.5 });
        assert_eq!(s.d_min(0, 1), 4.0);
        assert!(s.to_toml().contains("radius = 2.0\nmax_speed = 0.5"));
    }

    /// Each bad input, the line it is reported at and the words of its message.
    #[test]
    fn bad_inputs_name_file_line_entry_and_fix() {
        let cases: &[(&str, &str, &str)] = &[
            ("d_safe = 1.0", "d_safe = 1.0\nd_safe = 2.0", "s.toml:12:1: malformed TOML: duplicate key at `d_safe`"),
            (
                "radius = 4.0",
                "radius = 4.0\ncolour = \"red\"",
                "s.toml:24:1: static_obstacles[0] (S1).colour: unknown key; the keys allowed here are shape, center, radius",
            ),
            ("id = \"R2\"\n", "", "robots[1].id: missing; this key is required"),
            (
                "max_accel = 0.5\n",
                "",
                "robots[0] (R1).max_accel: missing; set [robot].max_accel or max_accel in this entry",
            ),
            (
                "radius = 1.5",
                "radius = nan",
                "s.toml:32:10: dynamic_obstacles[0] (D1).radius: must be a finite number (NaN and infinity are not allowed)",
            ),
            ("speed = 0.5", "speed = inf", "dynamic_obstacles[0] (D1).speed: must be a finite number"),
            (
                "radius = 4.0",
                "radius = -4.0",
                "s.toml:23:10: static_obstacles[0] (S1).radius: must be positive, got -4",
            ),
            ("speed = 0.5", "speed = 0.0", "dynamic_obstacles[0] (D1).speed: must be positive, got 0"),
            ("max_speed = 1.0", "max_speed = -1.0", "robot.max_speed: must be positive, got -1"),
            (
                "max = [50.0, 60.0]",
                "max = [50.0, 30.0]",
                "static_obstacles[1] (S2): min [40, 40] must be below max [50, 30] on both axes",
            ),
            ("max = [100.0, 100.0]", "max = [100.0, 0.0]", "world: min [0, 0] must be below max [100, 0] on both axes"),
            ("id = \"R2\"", "id = \"R1\"", "robots[1] (R1).id: duplicate id \"R1\", already used by robots[0] (R1)"),
            ("id = \"D1\"", "id = \"R2\"", "dynamic_obstacles[0] (R2).id: duplicate id \"R2\""),
            (
                "start = [5.0, 95.0]",
                "start = [5.0, 99.5]",
                "s.toml:14:9: robots[0] (R1).start: [5, 99.5] puts the robot's disk (radius 1) outside the world",
            ),
            ("goal = [40.0, 13.0]", "goal = [140.0, 13.0]", "robots[0] (R1).goal: [140, 13] puts the robot's disk"),
            (
                "start = [5.0, 95.0]",
                "start = [10.0, 85.5]",
                "robots[0] (R1).start: [10, 85.5] is 1.5 from static_obstacles[0] (S1), closer than radius + d_safe = 2",
            ),
            (
                "start = [20.0, 95.0]",
                "start = [7.0, 95.0]",
                "robots[1] (R2).start: is 2 from the start of robots[0] (R1), closer than D_min = 3",
            ),
            (
                "goal = [60.0, 13.0]",
                "goal = [41.0, 14.0]",
                "robots[1] (R2).goal: is 1.4142 from the goal of robots[0] (R1), closer than D_min = 3",
            ),
            (
                "shape = \"rect\"",
                "shape = \"square\"",
                "static_obstacles[1] (S2).shape: unknown shape \"square\"; use \"circle\" or \"rect\"",
            ),
            ("start = [5.0, 95.0]", "start = [5.0]", "robots[0] (R1).start: expected a point [x, y], found 1 numbers"),
            ("name = \"t\"", "name = 3", "s.toml:1:8: name: expected a string, found integer"),
            ("[safety]\nd_safe = 1.0", "[safety]\nd_safe = -0.5", "safety.d_safe: must not be negative, got -0.5"),
        ];
        for (from, to, expected) in cases {
            assert!(BASE.contains(from), "case {expected}: base lacks {from:?}");
            let text = BASE.replacen(from, to, 1);
            let errs = errors(&text);
            assert!(
                errs.iter().any(|e| e.starts_with(expected) || e.contains(expected)),
                "expected {expected:?} in {errs:#?}"
            );
        }
    }

    #[test]
    fn no_robots_and_missing_tables() {
        let text = BASE.split("[[robots]]").next().unwrap().replace("[safety]\nd_safe = 1.0\n", "");
        let errs = errors(&text);
        assert!(errs.iter().any(|e| e.contains("safety: missing; this key is required")), "{errs:?}");
        assert!(errs.iter().any(|e| e.contains("robots: no robots: add at least one [[robots]] entry")), "{errs:?}");
    }

    #[test]
    fn all_problems_come_in_one_report_in_file_order() {
        let text = BASE
            .replacen("radius = 4.0", "radius = -4.0", 1)
            .replacen("speed = 0.5", "speed = nan", 1)
            .replacen("id = \"R2\"", "id = \"R1\"", 1);
        let e = Scenario::parse(&text, "s.toml").unwrap_err();
        assert_eq!(e.problems.len(), 3, "{e}");
        assert!(e.to_string().starts_with("s.toml: 3 problems"));
        let lines: Vec<usize> = e.problems.iter().map(|p| p.position.unwrap().0).collect();
        assert!(lines.windows(2).all(|w| w[0] <= w[1]), "{lines:?}");
    }

    #[test]
    fn dynamic_obstacle_through_a_static_one_is_a_warning() {
        let text = BASE.replacen("goal = [35.0, 85.0]", "goal = [45.0, 50.0]", 1);
        let p = Scenario::parse(&text, "s.toml").unwrap();
        assert_eq!(
            p.warnings,
            vec!["s.toml: dynamic obstacle D1 passes through static obstacle S2 (scripted bodies ignore static ones)"]
        );
    }

    #[test]
    fn dynamic_motion_stops_at_the_goal() {
        let d = DynamicObstacle {
            id: "D".into(),
            start: Vec2::new(0.0, 0.0),
            goal: Vec2::new(3.0, 4.0),
            radius: 1.0,
            speed: 0.5,
        };
        assert_eq!(d.position_at(-1.0), d.start);
        assert!(d.position_at(2.0).dist(Vec2::new(0.6, 0.8)) < 1e-12);
        assert_eq!(d.arrival_time(), 10.0);
        assert_eq!(d.position_at(25.0), d.goal);
        let still = DynamicObstacle { goal: d.start, ..d.clone() };
        assert_eq!(still.position_at(5.0), d.start);
    }
}
