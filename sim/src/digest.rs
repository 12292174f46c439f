//! The trace digest: a running SHA-256 of every step record, the run's fingerprint.
//!
//! The encoding is fixed, and a change to it moves every baseline's `trace_digest`:
//! little-endian integers, the bits of every `f64`, strings as their length and UTF-8
//! bytes, absent values as a 0 byte and present ones as a 1 byte before them. An event is
//! its step, a tag for its variant (contact started 0, contact ended 1, arrived 2, margin
//! started 3, margin ended 4), its robot, the other party, the contact kind and the margin
//! kind (each its [`Kind::index`] + 1, or 0), its point, its value and its physics step.
//! Version 2 (the tag `coati-trace/2`) measures clearances over whole steps and gives
//! margin events their physics step and contact ends their depth. A differential robot's
//! heading follows its clearances; an omni robot has none, so a run of omni robots has
//! the digest it always had.

use coati_model::Vec2;
use coati_model::trace::Event;
use coati_model::trace::StepRecord;
use coati_model::trace::kind::Kind;
use sha2::{Digest, Sha256};

pub(crate) struct TraceDigest(Sha256);

impl TraceDigest {
    pub(crate) fn new() -> Self {
        let mut h = Sha256::new();
        h.update(b"coati-trace/2");
        TraceDigest(h)
    }

    fn u64(&mut self, x: u64) {
        self.0.update(x.to_le_bytes());
    }
    fn f64(&mut self, x: f64) {
        self.0.update(x.to_bits().to_le_bytes());
    }
    fn vec2(&mut self, v: Vec2) {
        self.f64(v.x);
        self.f64(v.y);
    }
    fn str(&mut self, s: &str) {
        self.u64(s.len() as u64);
        self.0.update(s.as_bytes());
    }
    fn tag(&mut self, t: u8) {
        self.0.update([t]);
    }
    fn kind(&mut self, k: Option<Kind>) {
        self.tag(k.map_or(0, |k| k.index() as u8 + 1));
    }
    fn option<T>(&mut self, v: Option<T>, mut f: impl FnMut(&mut Self, T)) {
        match v {
            Some(x) => {
                self.tag(1);
                f(self, x);
            }
            None => self.tag(0),
        }
    }

    pub(crate) fn step(&mut self, r: &StepRecord) {
        self.u64(r.step);
        self.u64(r.robots.len() as u64);
        for s in &r.robots {
            self.vec2(s.position);
            self.vec2(s.velocity);
            self.vec2(s.reference);
            self.tag(s.arrived as u8);
            for k in Kind::ALL {
                self.f64(s.clearance[k]);
            }
            // Only a differential robot has a heading: an omni robot's encoding is unchanged.
            if let Some(h) = s.heading {
                self.f64(h);
            }
        }
        self.u64(r.dynamic.len() as u64);
        for &p in &r.dynamic {
            self.vec2(p);
        }
        self.u64(r.events.len() as u64);
        for e in &r.events {
            self.event(e);
        }
    }

    fn event(&mut self, e: &Event) {
        let tag = match e {
            Event::ContactStarted { .. } => 0,
            Event::ContactEnded { .. } => 1,
            Event::Arrived { .. } => 2,
            Event::MarginStarted { .. } => 3,
            Event::MarginEnded { .. } => 4,
        };
        self.u64(e.step());
        self.tag(tag);
        self.str(e.robot());
        self.option(e.other(), |d, b| d.str(b));
        self.kind(e.kind().filter(|_| e.is_contact()));
        self.kind(e.kind().filter(|_| !e.is_contact()));
        self.option(e.point(), |d, p| d.vec2(p));
        self.option(e.value(), |d, v| d.f64(v));
        self.option(e.substep(), |d, k| d.u64(k as u64));
    }

    pub(crate) fn hex(self) -> String {
        use std::fmt::Write;
        let mut s = String::with_capacity(64);
        for b in self.0.finalize() {
            let _ = write!(s, "{b:02x}");
        }
        s
    }
}
