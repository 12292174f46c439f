//! The event log: every [`Event`] of the run as a text-log entry (a WARN when a contact
//! begins, INFO for its end, margin violations and arrivals), waiting to be sent as columns.

use coati_sim::{Event, Kind};
use rerun::{RecordingStream, TextLog, TextLogLevel, TimeColumn};

use crate::TIMELINE;
use crate::error::Fault;

/// Text-log entries of one entity waiting to be sent.
#[derive(Default)]
struct Entries {
    steps: Vec<i64>,
    texts: Vec<String>,
    levels: Vec<&'static str>,
}

impl Entries {
    fn push(&mut self, step: i64, text: String, level: &'static str) {
        self.steps.push(step);
        self.texts.push(text);
        self.levels.push(level);
    }
}

/// The entries of `events/contacts`, `events/margins` and `events/arrivals`.
pub(crate) struct EventLog {
    d_safe: f64,
    contacts: Entries,
    margins: Entries,
    arrivals: Entries,
    /// Open contact episodes: (a, b, start step), to name the start in the end entry.
    open_contacts: Vec<(String, String, u64)>,
}

impl EventLog {
    pub(crate) fn new(d_safe: f64) -> EventLog {
        EventLog {
            d_safe,
            contacts: Entries::default(),
            margins: Entries::default(),
            arrivals: Entries::default(),
            open_contacts: Vec::new(),
        }
    }

    /// Adds the entry of `e`.
    pub(crate) fn note(&mut self, e: &Event) {
        let step = e.step() as i64;
        match e {
            Event::ContactStarted { step: at, robot, other, kind, point } => {
                let text = format!(
                    "step {at}: contact {robot} – {other} ({}) at ({:.2}, {:.2})",
                    kind.label(),
                    point.x,
                    point.y
                );
                self.contacts.push(step, text, TextLogLevel::WARN);
                self.open_contacts.push((robot.clone(), other.clone(), *at));
            }
            Event::ContactEnded { step: at, robot, other, .. } => {
                let start = self.open_contacts.iter().position(|(a, b, _)| a == robot && b == other);
                let since = start.map(|k| self.open_contacts.remove(k).2);
                let since = since.map(|s| format!(" (began at step {s})")).unwrap_or_default();
                let text = format!("step {at}: contact {robot} – {other} ended{since}");
                self.contacts.push(step, text, TextLogLevel::INFO);
            }
            Event::MarginStarted { step: at, robot, other, kind, clearance } => {
                let what = margin_text(*kind);
                let text = format!(
                    "step {at}: {robot} within d_safe = {} of {what} {other}: clearance {clearance:.3}",
                    self.d_safe
                );
                self.margins.push(step, text, TextLogLevel::INFO);
            }
            Event::MarginEnded { step: at, robot, other, kind, min } => {
                let what = margin_text(*kind);
                let text = format!("step {at}: {robot} clear of {what} {other} again; smallest clearance {min:.3}");
                self.margins.push(step, text, TextLogLevel::INFO);
            }
            Event::Arrived { step: at, robot, .. } => {
                let text = format!("step {at}: {robot} arrived");
                self.arrivals.push(step, text, TextLogLevel::INFO);
            }
        }
    }

    /// Sends the waiting entries, one chunk per entity that has any.
    pub(crate) fn send(&mut self, rec: &RecordingStream) -> Result<(), Fault> {
        for (path, entries) in [
            ("events/contacts", &mut self.contacts),
            ("events/margins", &mut self.margins),
            ("events/arrivals", &mut self.arrivals),
        ] {
            if entries.steps.is_empty() {
                continue;
            }
            let Entries { steps, texts, levels } = std::mem::take(entries);
            let cols =
                TextLog::update_fields().with_many_text(texts).with_many_level(levels).columns_of_unit_batches()?;
            rec.send_columns(path, [TimeColumn::new_sequence(TIMELINE, steps)], cols)?;
        }
        Ok(())
    }
}

/// What a margin event's clearance is to, in words.
fn margin_text(k: Kind) -> &'static str {
    match k {
        Kind::Robot => "robot",
        Kind::Static => "static obstacle",
        Kind::Dynamic => "dynamic obstacle",
        Kind::Wall => "wall",
    }
}
