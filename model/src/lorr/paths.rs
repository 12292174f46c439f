//! The path strings of a LoRR output file, in both forms the kit has written:
//!
//! - 2026: segments `[(t,row,col,ori,counter):(A d,A d,...)]`, one after another, where `t`
//!   is the tick the segment starts at, `(row, col, ori, counter)` a snapshot of the robot's
//!   state then, and each `A d` action `A` held for `d` consecutive ticks;
//! - 2023 and 2024: one comma-separated string of actions (`F,R,W,...`), one tick each.
//!
//! `A` is `F` (forward), `R` (clockwise), `C` (counter-clockwise), `W` (wait) or `T`
//! (timeout: the planner gave no action, the robot waits). A malformed string is a problem
//! naming the segment and the character (1-based, in the string).

/// One action of the MAPF_T action model.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Action {
    Forward,
    Clockwise,
    CounterClockwise,
    Wait,
    Timeout,
}

impl Action {
    fn from_letter(c: u8) -> Option<Action> {
        Some(match c {
            b'F' => Action::Forward,
            b'R' => Action::Clockwise,
            b'C' => Action::CounterClockwise,
            b'W' => Action::Wait,
            b'T' => Action::Timeout,
            _ => return None,
        })
    }

    /// Whether the action advances the robot's counter (a wait or a timeout pauses it).
    pub fn acts(self) -> bool {
        matches!(self, Action::Forward | Action::Clockwise | Action::CounterClockwise)
    }
}

/// An action held for `ticks` consecutive ticks, and where it was written.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct Run {
    pub action: Action,
    pub ticks: u32,
    /// The segment it belongs to (0 in the older form).
    pub segment: u32,
    /// Its 1-based character in the path string (u32 keeps a run in 16 bytes: a
    /// 10,000-robot output holds millions; a longer string saturates).
    pub at: u32,
}

/// A segment's header: the tick it starts at and the snapshot of the robot's state.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct Snapshot {
    pub tick: u64,
    pub row: u64,
    pub col: u64,
    pub orientation: u64,
    pub counter: u64,
}

/// Which form a path string has.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum PathForm {
    Segmented,
    OneString,
}

/// One robot's path string, read.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RobotPath {
    pub form: PathForm,
    pub runs: Vec<Run>,
    /// One per segment (none in the older form).
    pub snapshots: Vec<Snapshot>,
}

impl RobotPath {
    /// The ticks the path covers.
    pub fn ticks(&self) -> u64 {
        self.runs.iter().map(|r| r.ticks as u64).sum()
    }
}

/// What is wrong with a path string: the segment (when in one), the character, the words.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PathError {
    pub segment: Option<usize>,
    pub at: usize,
    pub message: String,
}

/// Reads one path string in either form (a string that starts with `[` is segmented).
pub fn parse_path(s: &str) -> Result<RobotPath, PathError> {
    if s.trim_start().starts_with('[') { Cursor::new(s).segments() } else { one_string(s) }
}

/// The older form: comma-separated single letters, one tick each.
fn one_string(s: &str) -> Result<RobotPath, PathError> {
    let mut runs: Vec<Run> = Vec::new();
    if s.trim().is_empty() {
        return Ok(RobotPath { form: PathForm::OneString, runs, snapshots: Vec::new() });
    }
    let mut offset = 0;
    let ascii = s.is_ascii();
    for token in s.split(',') {
        let lead = token.len() - token.trim_start().len();
        let t = token.trim();
        let at = char_at(s, ascii, offset + lead);
        let action = match t.as_bytes() {
            [c] => Action::from_letter(*c),
            _ => None,
        };
        let Some(action) = action else {
            let message =
                format!("character {at}: expected one action letter (F, R, C, W or T) between commas, found {t:?}");
            return Err(PathError { segment: None, at, message });
        };
        match runs.last_mut() {
            Some(last) if last.action == action && last.ticks < u32::MAX => last.ticks += 1,
            _ => runs.push(Run { action, ticks: 1, segment: 0, at: small(at) }),
        }
        offset += token.len() + 1;
    }
    Ok(RobotPath { form: PathForm::OneString, runs, snapshots: Vec::new() })
}

fn small(n: usize) -> u32 {
    u32::try_from(n).unwrap_or(u32::MAX)
}

/// The 1-based character of byte `offset` of `s` (`ascii`: whether `s` is ASCII, where a
/// character is a byte; counting the characters before every action of a long path would
/// make reading it quadratic).
fn char_at(s: &str, ascii: bool, offset: usize) -> usize {
    if ascii { offset + 1 } else { crate::mapf::column(s, offset) }
}

/// A reader of the segmented form, byte by byte (the format is ASCII; anything else is
/// reported at its character).
struct Cursor<'a> {
    s: &'a str,
    b: &'a [u8],
    i: usize,
    segment: Option<usize>,
    ascii: bool,
}

impl<'a> Cursor<'a> {
    fn new(s: &'a str) -> Cursor<'a> {
        Cursor { s, b: s.as_bytes(), i: 0, segment: None, ascii: s.is_ascii() }
    }

    fn error(&self, what: &str) -> PathError {
        let at = char_at(self.s, self.ascii, self.i);
        let found = match self.s.get(self.i..).and_then(|r| r.chars().next()) {
            Some(c) => format!("found {c:?}"),
            None => "the string ends".to_string(),
        };
        PathError { segment: self.segment, at, message: format!("character {at}: expected {what}, {found}") }
    }

    fn expect(&mut self, c: u8, what: &str) -> Result<(), PathError> {
        if self.b.get(self.i) == Some(&c) {
            self.i += 1;
            Ok(())
        } else {
            Err(self.error(what))
        }
    }

    fn number(&mut self, what: &str) -> Result<u64, PathError> {
        let start = self.i;
        let mut n: u64 = 0;
        while let Some(d) = self.b.get(self.i).filter(|d| d.is_ascii_digit()) {
            n = match n.checked_mul(10).and_then(|n| n.checked_add((d - b'0') as u64)) {
                Some(n) => n,
                None => {
                    self.i = start;
                    return Err(self.error(&format!("{what} below 2^64")));
                }
            };
            self.i += 1;
        }
        if self.i == start { Err(self.error(what)) } else { Ok(n) }
    }

    fn segments(mut self) -> Result<RobotPath, PathError> {
        let (mut runs, mut snapshots) = (Vec::new(), Vec::new());
        while self.i < self.b.len() {
            let k = snapshots.len();
            self.segment = Some(k);
            self.expect(b'[', "'[' that opens a segment")?;
            self.expect(b'(', "'(' before the segment's tick")?;
            let tick = self.number("the segment's tick (a whole number)")?;
            let mut fields = [0u64; 4];
            for (f, name) in fields.iter_mut().zip(["row", "col", "orientation", "counter"]) {
                self.expect(b',', &format!("',' before the snapshot's {name}"))?;
                *f = self.number(&format!("the snapshot's {name} (a whole number)"))?;
            }
            let [row, col, orientation, counter] = fields;
            snapshots.push(Snapshot { tick, row, col, orientation, counter });
            self.expect(b')', "')' after the snapshot (t,row,col,ori,counter)")?;
            self.expect(b':', "':' between the snapshot and the actions")?;
            self.expect(b'(', "'(' before the actions")?;
            if self.b.get(self.i) != Some(&b')') {
                loop {
                    let at = char_at(self.s, self.ascii, self.i);
                    let Some(action) = self.b.get(self.i).and_then(|&c| Action::from_letter(c)) else {
                        return Err(self.error("an action F, R, C, W or T"));
                    };
                    self.i += 1;
                    self.expect(b' ', "a space between the action and its ticks")?;
                    let ticks = self.number("the action's ticks (a whole number)")?;
                    let Ok(ticks) = u32::try_from(ticks) else {
                        return Err(PathError {
                            segment: self.segment,
                            at,
                            message: format!("character {at}: {ticks} ticks of one action; at most {} fit", u32::MAX),
                        });
                    };
                    if ticks > 0 {
                        runs.push(Run { action, ticks, segment: small(k), at: small(at) });
                    }
                    if self.b.get(self.i) == Some(&b',') {
                        self.i += 1;
                    } else {
                        break;
                    }
                }
            }
            self.expect(b')', "',' or the ')' that ends the actions")?;
            self.expect(b']', "']' that closes the segment")?;
        }
        Ok(RobotPath { form: PathForm::Segmented, runs, snapshots })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_forms_read_into_runs() {
        let p = parse_path("[(0,1,2,0,0):(F 3,R 3,W 2)][(8,1,2,0,0):(F 1)]").unwrap();
        assert_eq!(p.form, PathForm::Segmented);
        let runs: Vec<(Action, u32, u32, u32)> = p.runs.iter().map(|r| (r.action, r.ticks, r.segment, r.at)).collect();
        assert_eq!(
            runs,
            vec![
                (Action::Forward, 3, 0, 15),
                (Action::Clockwise, 3, 0, 19),
                (Action::Wait, 2, 0, 23),
                (Action::Forward, 1, 1, 42)
            ]
        );
        assert_eq!(p.snapshots[1], Snapshot { tick: 8, row: 1, col: 2, orientation: 0, counter: 0 });
        assert_eq!(p.ticks(), 9);
        let q = parse_path("F,F,R, W,T").unwrap();
        assert_eq!(q.form, PathForm::OneString);
        let runs: Vec<(Action, u32, u32)> = q.runs.iter().map(|r| (r.action, r.ticks, r.at)).collect();
        assert_eq!(
            runs,
            vec![(Action::Forward, 2, 1), (Action::Clockwise, 1, 5), (Action::Wait, 1, 8), (Action::Timeout, 1, 10)]
        );
        assert!(parse_path("").unwrap().runs.is_empty());
    }

    #[test]
    fn malformed_strings_name_segment_and_character() {
        let cases: &[(&str, Option<usize>, &str)] = &[
            ("[(0,1,2,0,0):(F 3,X 3)]", Some(0), "character 19: expected an action F, R, C, W or T, found 'X'"),
            (
                "[(0,1,2,0,0):(F 3)][(3,1,2,0):(W 1)]",
                Some(1),
                "character 29: expected ',' before the snapshot's counter, found ')'",
            ),
            (
                "[(0,1,2,0,0):(F3)]",
                Some(0),
                "character 16: expected a space between the action and its ticks, found '3'",
            ),
            ("[(0,1,2,0,0):(F 3)", Some(0), "character 19: expected ']' that closes the segment, the string ends"),
            (
                "[(0,1,2,0,0):(F 99999999999)]",
                Some(0),
                "character 15: 99999999999 ticks of one action; at most 4294967295 fit",
            ),
            ("[(0,1,2,0,0):(F 3)]x", Some(1), "character 20: expected '[' that opens a segment, found 'x'"),
            ("F,FF,R", None, "character 3: expected one action letter (F, R, C, W or T) between commas, found \"FF\""),
            ("F,,R", None, "character 3: expected one action letter (F, R, C, W or T) between commas, found \"\""),
            ("[(0,1,é,0,0):(F 3)]", Some(0), "character 7: expected the snapshot's col (a whole number), found 'é'"),
        ];
        for (s, segment, message) in cases {
            let e = parse_path(s).unwrap_err();
            assert_eq!((e.segment, e.message.as_str()), (*segment, *message), "{s}");
        }
    }
}
