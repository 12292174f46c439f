//! The run as it is recorded: [`Steps`] buffers what every [`StepRecord`] brings (positions,
//! the smallest clearance of each kind, arrivals, pieces of trail, contact markers, event
//! entries) and sends it as columns, one chunk per entity, rather than a message per step and
//! entity. Every robot's own clearances go to the [`History`], which sends those of the
//! robots that touched or broke a margin once the run has ended.

use crate::TIMELINE;
use crate::error::Fault;
use crate::events::EventLog;
use crate::out::Out;
use crate::paths::{self, ARRIVED, CONTACTS, D_SAFE, DYNAMIC, HEADINGS, MIN_CLEARANCE, ROBOTS, TRAILS};
use crate::series::{History, robots_with_series};
use crate::style::xy;
use crate::trails::{Markers, Strip, Trails};
use coati_model::{Event, Kind, StepRecord};
use coati_model::{Scenario, Summary};
use rerun::{LineStrips2D, Points2D, Scalars, TimeColumn};

/// Everything of the steps since the last send.
pub(crate) struct Steps {
    robots: usize,
    d_safe: f64,
    /// The kinds whose clearances are recorded.
    kinds: Vec<Kind>,
    /// Every step's smallest clearance of each recorded kind over the robots, a row of one
    /// value per kind.
    minima: Vec<f64>,
    /// Every robot's clearances, until the run has ended.
    history: History,
    steps: Vec<i64>,
    robot_positions: Vec<[f32; 2]>,
    /// The radius of every differential robot, in scenario order, and the heading lines
    /// of the steps since the last send (one per differential robot and step).
    turning_radii: Vec<f64>,
    headings: Vec<Strip>,
    dynamic_positions: Vec<[f32; 2]>,
    arrived: Arrivals,
    /// The pieces of path driven, for a run drawn in detail ([`crate::detailed`]).
    trails: Option<Trails>,
    markers: Markers,
    events: EventLog,
}

impl Steps {
    /// The steps of a run of `scenario`.
    pub(crate) fn new(scenario: &Scenario) -> Steps {
        let robots = scenario.robots.len();
        let kinds = paths::clearance_kinds(scenario);
        Steps {
            robots,
            d_safe: scenario.d_safe,
            history: History::new(scenario, kinds.clone()),
            kinds,
            minima: Vec::new(),
            steps: Vec::new(),
            robot_positions: Vec::new(),
            turning_radii: scenario
                .robots
                .iter()
                .filter(|r| r.drive.differential().is_some())
                .map(|r| r.params.radius)
                .collect(),
            headings: Vec::new(),
            dynamic_positions: Vec::new(),
            arrived: Arrivals::default(),
            trails: crate::detailed(scenario).then(|| Trails::new(robots)),
            markers: Markers::default(),
            events: EventLog::new(scenario.d_safe),
        }
    }

    /// How many steps wait to be sent.
    pub(crate) fn waiting(&self) -> usize {
        self.steps.len()
    }

    pub(crate) fn push(&mut self, r: &StepRecord) {
        let step = r.step as i64;
        self.steps.push(step);
        self.robot_positions.extend(r.robots.iter().map(|s| xy(s.position)));
        let turning = r.robots.iter().filter_map(|s| Some((s.position, s.heading?)));
        self.headings.extend(turning.zip(&self.turning_radii).map(|((p, h), &radius)| {
            let rim = p + coati_model::Vec2::new(h.cos(), h.sin()) * radius;
            vec![xy(p), xy(rim)]
        }));
        // A kind is recorded only when the scenario has something of it, and the simulator's
        // queries are unbounded, so every value is finite; NaN (a gap in the line) would mark
        // one that is not.
        for kind in &self.kinds {
            let min = r.robots.iter().map(|s| s.clearance[*kind]).filter(|v| v.is_finite()).fold(f64::NAN, f64::min);
            self.minima.push(min);
        }
        self.history.push(step, r.robots.iter().map(|s| s.clearance), &r.events);
        if let Some(trails) = &mut self.trails {
            trails.visit(step, r.robots.iter().map(|s| s.position));
        }
        self.dynamic_positions.extend(r.dynamic.iter().map(|&p| xy(p)));
        self.arrived.visit(step, r.robots.iter().filter(|s| s.arrived).count());
        for e in &r.events {
            if let Event::ContactStarted { step: at, robot, other, point, .. } = e {
                self.markers.add(e.step() as i64, xy(*point), format!("{robot}–{other} @{at}"));
            }
            self.events.note(e);
        }
    }

    /// Sends the buffered steps as columns: one chunk per entity.
    pub(crate) fn send(&mut self, out: &Out) -> Result<(), Fault> {
        let (Some(&first), Some(&last)) = (self.steps.first(), self.steps.last()) else {
            return Ok(());
        };
        let steps = std::mem::take(&mut self.steps);
        let rows = steps.len();
        let index = || [TimeColumn::new_sequence(TIMELINE, steps.iter().copied())];
        let per_row = |n: usize| std::iter::repeat_n(n, rows);

        let robots = std::mem::take(&mut self.robot_positions);
        out.send_columns(
            ROBOTS,
            index(),
            Points2D::update_fields().with_positions(robots).columns(per_row(self.robots))?,
        )?;
        if !self.turning_radii.is_empty() {
            let headings = std::mem::take(&mut self.headings);
            let n = self.turning_radii.len();
            out.send_columns(
                HEADINGS,
                index(),
                LineStrips2D::update_fields().with_strips(headings).columns(per_row(n))?,
            )?;
        }
        let dynamic = std::mem::take(&mut self.dynamic_positions);
        if !dynamic.is_empty() {
            let n = dynamic.len() / rows;
            out.send_columns(DYNAMIC, index(), Points2D::update_fields().with_positions(dynamic).columns(per_row(n))?)?;
        }
        if !self.kinds.is_empty() {
            let values = std::mem::take(&mut self.minima);
            out.send_columns(MIN_CLEARANCE, index(), Scalars::new(values).columns(per_row(self.kinds.len()))?)?;
        }
        // A constant needs only the ends of the block for its line.
        let ends: &[i64] = if first == last { &[first] } else { &[first, last] };
        out.send_columns(
            D_SAFE,
            [TimeColumn::new_sequence(TIMELINE, ends.iter().copied())],
            Scalars::new(ends.iter().map(|_| self.d_safe)).columns_of_unit_batches()?,
        )?;
        let (s, counts): (Vec<i64>, Vec<f64>) = self.arrived.take(last).into_iter().unzip();
        out.send_columns(
            ARRIVED,
            [TimeColumn::new_sequence(TIMELINE, s)],
            Scalars::new(counts).columns_of_unit_batches()?,
        )?;

        if let Some(trails) = self.trails.as_mut().filter(|t| !t.rows.is_empty()) {
            let (s, strips): (Vec<i64>, Vec<Vec<Strip>>) = std::mem::take(&mut trails.rows).into_iter().unzip();
            let lengths = std::iter::repeat_n(self.robots, s.len());
            let cols = LineStrips2D::update_fields().with_strips(strips.into_iter().flatten()).columns(lengths)?;
            out.send_columns(TRAILS, [TimeColumn::new_sequence(TIMELINE, s)], cols)?;
        }
        if !self.markers.rows.is_empty() {
            let rows = std::mem::take(&mut self.markers.rows);
            let lengths: Vec<usize> = rows.iter().map(|(_, points, _)| points.len()).collect();
            let s: Vec<i64> = rows.iter().map(|(s, _, _)| *s).collect();
            // Past a few dozen markers in the run their labels would bury the map: later
            // markers show theirs on hover only.
            let mut seen = self.markers.sent;
            let show: Vec<bool> = lengths
                .iter()
                .map(|&n| {
                    seen += n;
                    seen <= MARKER_LABELS_SHOWN
                })
                .collect();
            self.markers.sent = seen;
            let shown = Points2D::update_fields().with_many_show_labels(show).columns_of_unit_batches()?;
            let (points, labels): (Vec<_>, Vec<_>) = rows.into_iter().map(|(_, p, l)| (p, l)).unzip();
            let cols = Points2D::update_fields()
                .with_positions(points.into_iter().flatten())
                .with_labels(labels.into_iter().flatten())
                .columns(lengths)?;
            // One chunk: each column has a row per step, the labels' switch one value a row.
            out.send_columns(CONTACTS, [TimeColumn::new_sequence(TIMELINE, s)], cols.chain(shown))?;
        }
        self.events.send(out)
    }

    /// Once the run has ended: the clearances of every robot that touched or broke a margin.
    pub(crate) fn send_series(&self, out: &Out, summary: &Summary) -> Result<(), Fault> {
        self.history.send(out, &robots_with_series(summary))
    }
}

/// The contact markers of a run whose labels are drawn; a later marker's label shows on hover.
const MARKER_LABELS_SHOWN: usize = 24;

/// How many robots have arrived: a row where the count changes (and at step 0), drawn as
/// a stepped line, so a count that holds for a hundred steps is one row, not a hundred.
#[derive(Default)]
struct Arrivals {
    count: Option<usize>,
    rows: Vec<(i64, f64)>,
}

impl Arrivals {
    fn visit(&mut self, step: i64, count: usize) {
        if self.count != Some(count) {
            self.count = Some(count);
            self.rows.push((step, count as f64));
        }
    }

    /// The waiting rows, ending with one at `last` (the last step sent), so the line
    /// reaches it.
    fn take(&mut self, last: i64) -> Vec<(i64, f64)> {
        let mut rows = std::mem::take(&mut self.rows);
        if let Some(count) = self.count
            && rows.last().is_none_or(|(s, _)| *s != last)
        {
            rows.push((last, count as f64));
        }
        rows
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arrivals_are_rows_where_the_count_changes_and_at_the_last_step() {
        let mut a = Arrivals::default();
        for (step, count) in [(0, 0), (1, 0), (2, 1), (3, 1), (4, 3), (5, 3)] {
            a.visit(step, count);
        }
        assert_eq!(a.take(5), [(0, 0.0), (2, 1.0), (4, 3.0), (5, 3.0)]);
        a.visit(6, 3);
        assert_eq!(a.take(6), [(6, 3.0)], "the next block continues the line");
        a.visit(7, 4);
        assert_eq!(a.take(7), [(7, 4.0)], "no second row at a step that changed");
    }
}
