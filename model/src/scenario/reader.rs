//! The span-aware walker of a TOML document that the scenario reader uses: typed getters
//! that record a [`Problem`] (with its line and column) instead of failing, so that one
//! pass collects every problem of a file.

use crate::geom::Vec2;
use crate::input::{InputError, Problem, line_col};
use toml::Spanned;
use toml::de::{DeTable, DeValue};

/// Collects problems while walking a TOML document.
pub(super) struct Reader<'a> {
    text: &'a str,
    /// Each problem with the byte offset it was found at, for sorting into file order.
    pub(super) problems: Vec<(usize, Problem)>,
}

pub(super) type Table<'i> = DeTable<'i>;
pub(super) type Value<'i> = Spanned<DeValue<'i>>;

impl<'a> Reader<'a> {
    pub(super) fn new(text: &'a str) -> Reader<'a> {
        Reader { text, problems: Vec::new() }
    }

    pub(super) fn problem(&mut self, offset: Option<usize>, entry: impl Into<String>, message: impl Into<String>) {
        let position = offset.map(|o| line_col(self.text, o));
        self.problems.push((offset.unwrap_or(usize::MAX), Problem::at(position, entry, message)));
    }

    /// Reports keys of `table` that are not in `allowed`.
    pub(super) fn only_keys(&mut self, table: &Table, entry: &str, allowed: &[&str]) {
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

    pub(super) fn get<'t, 'i>(table: &'t Table<'i>, key: &str) -> Option<&'t Value<'i>> {
        table.iter().find(|(k, _)| k.get_ref().as_ref() == key).map(|(_, v)| v)
    }

    pub(super) fn required<'t, 'i>(
        &mut self,
        table: &'t Table<'i>,
        at: usize,
        entry: &str,
        key: &str,
    ) -> Option<&'t Value<'i>> {
        let v = Self::get(table, key);
        if v.is_none() {
            self.problem(Some(at), join(entry, key), "missing; this key is required");
        }
        v
    }

    pub(super) fn number(&mut self, v: &Value, entry: &str) -> Option<f64> {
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

    pub(super) fn positive(&mut self, v: &Value, entry: &str) -> Option<f64> {
        let x = self.number(v, entry)?;
        if x <= 0.0 {
            self.problem(Some(v.span().start), entry, format!("must be positive, got {x}"));
            return None;
        }
        Some(x)
    }

    /// A whole number from `min` to `max`.
    pub(super) fn count(&mut self, v: &Value, entry: &str, min: u64, max: u64) -> Option<u64> {
        let n = match v.get_ref() {
            DeValue::Integer(i) => u64::from_str_radix(i.as_str(), i.radix()).ok(),
            other => {
                let message = format!("expected a whole number, found {}", other.type_str());
                self.problem(Some(v.span().start), entry, message);
                return None;
            }
        };
        match n {
            Some(n) if (min..=max).contains(&n) => Some(n),
            _ => {
                self.problem(Some(v.span().start), entry, format!("must be a whole number from {min} to {max}"));
                None
            }
        }
    }

    pub(super) fn point(&mut self, v: &Value, entry: &str) -> Option<Vec2> {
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

    pub(super) fn string(&mut self, v: &Value, entry: &str) -> Option<String> {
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

    pub(super) fn table<'t, 'i>(&mut self, v: &'t Value<'i>, entry: &str) -> Option<&'t Table<'i>> {
        let t = v.get_ref().as_table();
        if t.is_none() {
            self.problem(Some(v.span().start), entry, format!("expected a table, found {}", v.get_ref().type_str()));
        }
        t
    }

    /// The tables of an array of tables such as `[[robots]]`.
    pub(super) fn tables<'t, 'i>(&mut self, v: &'t Value<'i>, entry: &str) -> Vec<(usize, &'t Table<'i>)> {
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

pub(super) fn join(entry: &str, key: &str) -> String {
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
pub(super) fn entry_name(kind: &str, i: usize, id: Option<&str>) -> String {
    match id {
        Some(id) => format!("{kind}[{i}] ({id})"),
        None => format!("{kind}[{i}]"),
    }
}

/// Every problem, in the order of the file.
pub(super) fn finish(source: &str, mut problems: Vec<(usize, Problem)>) -> InputError {
    problems.sort_by_key(|(at, _)| *at);
    InputError { source: source.to_string(), problems: problems.into_iter().map(|(_, p)| p).collect() }
}

/// Rounds for messages, so that a distance reads `2.8284` rather than 17 digits.
pub(crate) fn round4(x: f64) -> f64 {
    (x * 1e4).round() / 1e4
}
