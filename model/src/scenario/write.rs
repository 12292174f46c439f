//! Writing a scenario back as format v1 TOML (`coati gen`, and the round trip the fuzz
//! target checks).

use super::{DiffDrive, Drive, Robot, Scenario};
use crate::geom::{Shape, Vec2};

impl Scenario {
    /// Writes the scenario back as format v1 TOML, in a fixed layout (the same scenario
    /// always gives the same bytes). Per-robot values equal to the defaults are omitted.
    /// The drive goes in `[robot]` when every robot is differential with the same limits,
    /// in each differential robot's entry otherwise (omni, the default, is never written),
    /// and a heading in its robot's entry unless it is 0.
    pub fn to_toml(&self) -> String {
        use std::fmt::Write;
        let mut s = String::new();
        let v = |p: Vec2| format!("[{}, {}]", num(p.x), num(p.y));
        let _ = writeln!(s, "name = {}", quote(&self.name));
        let _ = writeln!(s, "description = {}", quote(&self.description));
        match &self.grid {
            Some(g) => {
                let _ = writeln!(s, "\n[grid]\nmap = {}\ncell = {}", quote(&g.path), num(g.cell));
            }
            None => {
                let _ = writeln!(s, "\n[world]\nmin = {}\nmax = {}", v(self.world.min), v(self.world.max));
            }
        }
        let d = self.robot_defaults;
        let _ = writeln!(
            s,
            "\n[robot]\nradius = {}\nmax_speed = {}\nmax_accel = {}",
            num(d.radius),
            num(d.max_speed),
            num(d.max_accel)
        );
        let common = common_limits(&self.robots);
        if let Some(c) = common {
            let _ = write!(s, "{}", limits(&c));
        }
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
            if let Drive::Differential(dd) = &r.drive {
                if common.is_none() {
                    let _ = write!(s, "{}", limits(dd));
                }
                if dd.heading != 0.0 {
                    let _ = writeln!(s, "heading = {}", num(dd.heading));
                }
            }
        }
        for o in self.file_obstacles() {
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
        if let Some(l) = &self.lorr {
            let _ = writeln!(
                s,
                "\n[lorr]\nagent_counter = {}\nagent_size = {}\ngoals = {}",
                l.agent_counter,
                num(l.agent_size),
                quote(l.goals.name())
            );
            if let Some(d) = &l.delay {
                let _ = writeln!(
                    s,
                    "\n[lorr.delay]\nseed = {}\nmin_delay = {}\nmax_delay = {}\nevent_model = {}\np_delay = {}\nduration_model = {}",
                    d.seed,
                    d.min_delay,
                    d.max_delay,
                    quote(d.event_model.name()),
                    num(d.p_delay),
                    quote(d.duration_model.name())
                );
                for (key, value) in [("gauss_mean_ratio", d.gauss_mean_ratio), ("gauss_std_ratio", d.gauss_std_ratio)] {
                    if let Some(x) = value {
                        let _ = writeln!(s, "{key} = {}", num(x));
                    }
                }
            }
        }
        s
    }
}

/// The turning limits every robot shares, when all are differential with the same ones.
fn common_limits(robots: &[Robot]) -> Option<DiffDrive> {
    let first = *robots.first()?.drive.differential()?;
    let same = |r: &Robot| {
        r.drive
            .differential()
            .is_some_and(|d| d.max_turn_rate == first.max_turn_rate && d.max_turn_accel == first.max_turn_accel)
    };
    robots.iter().all(same).then_some(first)
}

/// The lines of a differential drive and its limits (its heading is per robot).
fn limits(d: &DiffDrive) -> String {
    format!(
        "drive = \"differential\"\nmax_turn_rate = {}\nmax_turn_accel = {}\n",
        num(d.max_turn_rate),
        num(d.max_turn_accel)
    )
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
