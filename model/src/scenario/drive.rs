//! Reading a robot's drive: `drive = "omni"` (the default) or `"differential"` with its
//! turning limits `max_turn_rate` and `max_turn_accel` and its initial `heading`, each in
//! `[robot]` (every robot's default) or in a robot's own entry, which wins.

use super::reader::{Reader, Table};
use super::{DiffDrive, Drive};

/// The drive keys, allowed in `[robot]` and in every `[[robots]]` entry.
pub(super) const KEYS: [&str; 4] = ["drive", "max_turn_rate", "max_turn_accel", "heading"];

/// A heading beyond a whole turn either way is almost certainly degrees.
const MAX_HEADING: f64 = 2.0 * std::f64::consts::PI;

/// One key as read: whether the table has it, its value if that could be read (a bad one
/// is already reported), and where it is.
#[derive(Clone, Copy, Debug, Default)]
struct Key<T> {
    given: bool,
    value: Option<T>,
    at: usize,
}

impl<T: Copy> Key<T> {
    /// This key, or the default's when this table does not give it.
    fn or(self, default: Key<T>) -> Key<T> {
        if self.given { self } else { default }
    }
}

/// The drive keys of one table (`[robot]` or a robot entry).
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct DriveKeys {
    /// `true` for `"differential"`.
    differential: Key<bool>,
    max_turn_rate: Key<f64>,
    max_turn_accel: Key<f64>,
    heading: Key<f64>,
}

impl DriveKeys {
    /// Reads the drive keys of table `t`, whose entry is `entry` in messages.
    pub(super) fn read(r: &mut Reader, t: &Table, entry: &str) -> DriveKeys {
        let mut keys = DriveKeys::default();
        if let Some(v) = Reader::get(t, "drive") {
            let name = format!("{entry}.drive");
            let value = r.string(v, &name).and_then(|s| match s.as_str() {
                "omni" => Some(false),
                "differential" => Some(true),
                other => {
                    let message = format!("unknown drive {other:?}; use \"omni\" or \"differential\"");
                    r.problem(Some(v.span().start), name, message);
                    None
                }
            });
            keys.differential = Key { given: true, value, at: v.span().start };
        }
        for (key, slot) in [("max_turn_rate", &mut keys.max_turn_rate), ("max_turn_accel", &mut keys.max_turn_accel)] {
            if let Some(v) = Reader::get(t, key) {
                *slot = Key { given: true, value: r.positive(v, &format!("{entry}.{key}")), at: v.span().start };
            }
        }
        if let Some(v) = Reader::get(t, "heading") {
            let name = format!("{entry}.heading");
            let value = r.number(v, &name).filter(|h| {
                let ok = h.abs() <= MAX_HEADING;
                if !ok {
                    let message = format!(
                        "{h} is more than a whole turn; a heading is in radians (0 faces +x, 1.5708 faces +y), between -6.2832 and 6.2832"
                    );
                    r.problem(Some(v.span().start), name.clone(), message);
                }
                ok
            });
            keys.heading = Key { given: true, value, at: v.span().start };
        }
        keys
    }

    /// The turning keys this table gives, with where each is.
    fn turning(&self) -> [(&'static str, bool, usize); 3] {
        [
            ("max_turn_rate", self.max_turn_rate.given, self.max_turn_rate.at),
            ("max_turn_accel", self.max_turn_accel.given, self.max_turn_accel.at),
            ("heading", self.heading.given, self.heading.at),
        ]
    }
}

/// The drive of the robot `entry` (at byte `at`) from its own keys and the defaults, or
/// `None` when one of them has a problem (reported, here or where it was read). Turning
/// keys of an omni robot's own entry are a problem: they would do nothing.
pub(super) fn resolve(r: &mut Reader, entry: &str, at: usize, own: &DriveKeys, defaults: &DriveKeys) -> Option<Drive> {
    let kind = own.differential.or(defaults.differential);
    let differential = if kind.given { kind.value? } else { false };
    if !differential {
        for (key, given, key_at) in own.turning() {
            if given {
                let message = "applies to differential robots only; set drive = \"differential\" in this entry or in [robot], or remove it";
                r.problem(Some(key_at), format!("{entry}.{key}"), message);
            }
        }
        return Some(Drive::Omni);
    }
    let mut limit = |key: &str, own: Key<f64>, default: Key<f64>| {
        let k = own.or(default);
        if !k.given {
            let message = format!("missing; a differential robot needs it: set [robot].{key} or {key} in this entry");
            r.problem(Some(at), format!("{entry}.{key}"), message);
        }
        k.value
    };
    let max_turn_rate = limit("max_turn_rate", own.max_turn_rate, defaults.max_turn_rate);
    let max_turn_accel = limit("max_turn_accel", own.max_turn_accel, defaults.max_turn_accel);
    let heading = own.heading.or(defaults.heading);
    let heading = if heading.given { heading.value } else { Some(0.0) };
    Some(Drive::Differential(DiffDrive {
        max_turn_rate: max_turn_rate?,
        max_turn_accel: max_turn_accel?,
        heading: heading?,
    }))
}

/// Turning keys in `[robot]` that no robot uses are a problem (a robot entry cannot be
/// differential without `drive`, so they would do nothing).
pub(super) fn check_defaults(r: &mut Reader, defaults: &DriveKeys, any_differential: bool) {
    let default_differential = defaults.differential.value == Some(true);
    if any_differential || default_differential || defaults.differential.given && defaults.differential.value.is_none()
    {
        return;
    }
    for (key, given, at) in defaults.turning() {
        if given {
            let message = "applies to differential robots only and no robot is one; set drive = \"differential\" in [robot] or in a robot's entry, or remove it";
            r.problem(Some(at), format!("robot.{key}"), message);
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::scenario::{DiffDrive, Drive, Scenario};

    /// Two robots, R2 with `r2` in its entry, `robot` in `[robot]`.
    fn text(robot: &str, r2: &str) -> String {
        format!(
            "name = \"d\"\n[world]\nmin = [0.0, 0.0]\nmax = [20.0, 20.0]\n[robot]\nradius = 0.5\nmax_speed = 1.0\nmax_accel = 0.5\n{robot}[safety]\nd_safe = 0.2\n[[robots]]\nid = \"R1\"\nstart = [2.0, 2.0]\ngoal = [2.0, 10.0]\n[[robots]]\nid = \"R2\"\nstart = [10.0, 2.0]\ngoal = [10.0, 10.0]\n{r2}"
        )
    }

    fn errors(text: &str) -> String {
        match Scenario::parse(text, "d.toml") {
            Ok(_) => panic!("expected errors for:\n{text}"),
            Err(e) => e.to_string(),
        }
    }

    const LIMITS: &str = "drive = \"differential\"\nmax_turn_rate = 0.3\nmax_turn_accel = 0.1\n";

    #[test]
    fn omni_is_the_default_and_differential_takes_defaults_and_entries() {
        let s = Scenario::parse(&text("", ""), "d.toml").unwrap().scenario;
        assert!(s.robots.iter().all(|r| r.drive == Drive::Omni));
        assert!(!s.to_toml().contains("drive"), "omni is never written");
        // Every robot differential from [robot]; R2 faces +y.
        let s = Scenario::parse(&text(LIMITS, "heading = 1.5707963267948966\n"), "d.toml").unwrap().scenario;
        let d = |heading| Drive::Differential(DiffDrive { max_turn_rate: 0.3, max_turn_accel: 0.1, heading });
        assert_eq!([s.robots[0].drive, s.robots[1].drive], [d(0.0), d(std::f64::consts::FRAC_PI_2)]);
        let again = Scenario::parse(&s.to_toml(), "again.toml").unwrap().scenario;
        assert_eq!(again, s);
        // Only R2 differential, its own limits; R1 stays omni.
        let s = Scenario::parse(&text("", LIMITS), "d.toml").unwrap().scenario;
        assert_eq!([s.robots[0].drive, s.robots[1].drive], [Drive::Omni, d(0.0)]);
        let again = Scenario::parse(&s.to_toml(), "again.toml").unwrap().scenario;
        assert_eq!(again, s);
        // An entry may turn a differential default back to omni.
        let s = Scenario::parse(&text(LIMITS, "drive = \"omni\"\n"), "d.toml").unwrap().scenario;
        assert_eq!([s.robots[0].drive, s.robots[1].drive], [d(0.0), Drive::Omni]);
        assert_eq!(Scenario::parse(&s.to_toml(), "again.toml").unwrap().scenario, s);
    }

    #[test]
    fn bad_drive_keys_name_the_line_the_key_and_the_fix() {
        let cases: &[(&str, &str, &str)] = &[
            (
                "drive = \"tank\"\n",
                "",
                "d.toml:9:9: robot.drive: unknown drive \"tank\"; use \"omni\" or \"differential\"",
            ),
            ("", "drive = 3\n", "robots[1] (R2).drive: expected a string, found integer"),
            (
                "drive = \"differential\"\nmax_turn_rate = 0.3\n",
                "",
                "robots[0] (R1).max_turn_accel: missing; a differential robot needs it: set [robot].max_turn_accel or max_turn_accel in this entry",
            ),
            (
                "",
                "drive = \"differential\"\nmax_turn_accel = 0.1\n",
                "robots[1] (R2).max_turn_rate: missing; a differential robot needs it",
            ),
            (
                "drive = \"differential\"\nmax_turn_rate = -0.3\nmax_turn_accel = 0.1\n",
                "",
                "robot.max_turn_rate: must be positive, got -0.3",
            ),
            (
                LIMITS,
                "heading = 90.0\n",
                "robots[1] (R2).heading: 90 is more than a whole turn; a heading is in radians (0 faces +x, 1.5708 faces +y)",
            ),
            (
                "",
                "heading = 1.0\n",
                "robots[1] (R2).heading: applies to differential robots only; set drive = \"differential\" in this entry or in [robot], or remove it",
            ),
            (
                "max_turn_rate = 0.3\n",
                "",
                "robot.max_turn_rate: applies to differential robots only and no robot is one; set drive = \"differential\" in [robot] or in a robot's entry, or remove it",
            ),
            (
                "",
                "turn_rate = 0.3\n",
                "robots[1] (R2).turn_rate: unknown key; the keys allowed here are id, start, goal",
            ),
        ];
        for (robot, r2, expected) in cases {
            let e = errors(&text(robot, r2));
            assert!(e.contains(expected), "expected {expected:?} in {e}");
        }
    }
}
