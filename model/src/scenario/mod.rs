//! Scenario format v1: the world, the robots and the obstacles.
//!
//! The types live here; `read` parses a TOML file into them (every problem of a file in
//! one pass, each naming its line, its entry and what to change) and `write` writes them
//! back in a fixed layout.
//!
//! A grid scenario takes its static obstacles from a MovingAI map (`[grid]`): the world is
//! the map's extent, cell `(x, y)` (column x, row y from the top) has its centre at
//! `((x + 0.5)·cell, (y + 0.5)·cell)`, so y grows downwards as the map's rows do, and the
//! blocked cells become a few rectangles ([`GridMap::rectangles`]) after the file's own
//! obstacles.

mod drive;
mod placement;
mod raw;
mod read;
mod reader;
mod write;

pub use read::{MapFiles, Parsed};

use crate::geom::{Aabb, Shape, Vec2};
use crate::lorr::meta::LorrInfo;
use crate::mapf::{Cell, GridMap};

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
    /// How the robot moves: [`Drive::Omni`] unless the scenario says otherwise.
    pub drive: Drive,
}

/// How a robot moves. The planners plan the same paths for both; only the simulator's
/// body and controller differ.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Drive {
    /// A disk that pushes in any direction (it does not turn): the default.
    #[default]
    Omni,
    /// A disk that faces a direction, turns within limits and pushes only along its
    /// heading, so a robot that must move sideways turns first.
    Differential(DiffDrive),
}

/// The turning limits and the initial heading of a differential robot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiffDrive {
    /// Radians per step.
    pub max_turn_rate: f64,
    /// Radians per step squared.
    pub max_turn_accel: f64,
    /// The heading at the start, radians counter-clockwise from +x (0 faces +x, π/2 faces
    /// +y; on a grid map, whose y grows downwards, π/2 faces down the rows, LoRR's
    /// orientation 1, so LoRR's orientation k is the heading k·π/2).
    pub heading: f64,
}

impl Drive {
    /// The turning limits and initial heading of a differential robot.
    pub fn differential(&self) -> Option<&DiffDrive> {
        match self {
            Drive::Omni => None,
            Drive::Differential(d) => Some(d),
        }
    }

    /// The name the scenario file gives it (`drive = "..."`).
    pub fn name(&self) -> &'static str {
        match self {
            Drive::Omni => "omni",
            Drive::Differential(_) => "differential",
        }
    }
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
    /// The file's own obstacles (`S1`, `S2`, …), then those of the grid, if any.
    pub static_obstacles: Vec<StaticObstacle>,
    pub dynamic_obstacles: Vec<DynamicObstacle>,
    /// The map of a grid scenario.
    pub grid: Option<GridSource>,
    /// What a scenario imported from a League of Robot Runners problem keeps of it.
    pub lorr: Option<LorrInfo>,
}

/// The MovingAI map behind a grid scenario's static obstacles.
#[derive(Clone, Debug, PartialEq)]
pub struct GridSource {
    /// The map file as the scenario names it (relative to the scenario file).
    pub path: String,
    /// Map units per cell.
    pub cell: f64,
    pub map: GridMap,
    /// How many static obstacles, at the end of the list, are the map's blocked cells.
    pub rects: usize,
}

impl GridSource {
    /// The centre of cell `(x, y)`, in map units.
    pub fn center(&self, (x, y): Cell) -> Vec2 {
        Vec2::new((x as f64 + 0.5) * self.cell, (y as f64 + 0.5) * self.cell)
    }

    /// The cell whose centre `p` is (within a thousandth of a cell), if any.
    pub fn cell_at(&self, p: Vec2) -> Option<Cell> {
        let (fx, fy) = (p.x / self.cell - 0.5, p.y / self.cell - 0.5);
        let (x, y) = (fx.round(), fy.round());
        let on_centre = (fx - x).abs() <= 1e-3 && (fy - y).abs() <= 1e-3;
        let on_map = x >= 0.0 && y >= 0.0 && x < self.map.width as f64 && y < self.map.height as f64;
        (on_centre && on_map).then_some((x as u32, y as u32))
    }

    /// The static obstacles of the blocked cells: the map's rectangles in map units, named
    /// by the cells they cover (`cells x3-5 y7`).
    pub fn obstacles(&self) -> Vec<StaticObstacle> {
        let c = self.cell;
        let span = |a: u32, b: u32| if a == b { a.to_string() } else { format!("{a}-{b}") };
        self.map
            .rectangles()
            .into_iter()
            .map(|((x0, y0), (x1, y1))| StaticObstacle {
                id: format!("cells x{} y{}", span(x0, x1), span(y0, y1)),
                shape: Shape::Rect {
                    min: Vec2::new(x0 as f64 * c, y0 as f64 * c),
                    max: Vec2::new((x1 + 1) as f64 * c, (y1 + 1) as f64 * c),
                },
            })
            .collect()
    }
}

impl Scenario {
    /// The grid scenario of `grid` (its obstacles are computed here) with a robot `A0`,
    /// `A1`, … of `params` from the centre of each pair's first cell to that of its second.
    pub fn on_grid(
        name: String,
        description: String,
        mut grid: GridSource,
        params: RobotParams,
        d_safe: f64,
        pairs: &[(Cell, Cell)],
    ) -> Scenario {
        let extent = Vec2::new(grid.map.width as f64 * grid.cell, grid.map.height as f64 * grid.cell);
        let static_obstacles = grid.obstacles();
        grid.rects = static_obstacles.len();
        let robots = pairs
            .iter()
            .enumerate()
            .map(|(i, &(s, t))| Robot {
                id: format!("A{i}"),
                start: grid.center(s),
                goal: grid.center(t),
                params,
                drive: Drive::Omni,
            })
            .collect();
        Scenario {
            name,
            description,
            world: Aabb::new(Vec2::ZERO, extent),
            robot_defaults: params,
            d_safe,
            robots,
            static_obstacles,
            dynamic_obstacles: Vec::new(),
            grid: Some(grid),
            lorr: None,
        }
    }

    /// The static obstacles the scenario file lists (a grid's come after them).
    pub fn file_obstacles(&self) -> &[StaticObstacle] {
        let rects = self.grid.as_ref().map_or(0, |g| g.rects);
        &self.static_obstacles[..self.static_obstacles.len() - rects]
    }

    /// Minimum centre distance between robots `i` and `j`: D_min = r_i + r_j + d_safe.
    pub fn d_min(&self, i: usize, j: usize) -> f64 {
        self.robots[i].params.radius + self.robots[j].params.radius + self.d_safe
    }

    /// Inflation of static obstacles for robot `i`: radius + d_safe.
    pub fn inflation(&self, i: usize) -> f64 {
        self.robots[i].params.radius + self.d_safe
    }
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
