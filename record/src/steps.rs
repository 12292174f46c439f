//! The run as it is recorded: [`Steps`] buffers what every [`StepRecord`] brings (positions,
//! clearances, arrivals, trails, contact markers, event entries) and sends it as columns,
//! one chunk per entity, rather than a message per step and entity.

use crate::TIMELINE;
use crate::error::Fault;
use crate::events::EventLog;
use crate::style::{CONTACT, rgb, robot_color, xy};
use crate::windows::{Markers, Strip, Trails, Window};
use coati_planner::Scenario;
use coati_sim::{Event, Kind, StepRecord};
use rerun::{LineStrips2D, Points2D, Radius, RecordingStream, Scalars, TimeColumn};

/// One clearance series waiting to be sent.
#[derive(Default)]
struct ScalarBuffer {
    steps: Vec<i64>,
    values: Vec<f64>,
}

impl ScalarBuffer {
    fn push(&mut self, step: i64, v: f64) {
        self.steps.push(step);
        self.values.push(v);
    }
}

/// Everything of the steps since the last send.
pub(crate) struct Steps {
    robot_ids: Vec<String>,
    d_safe: f64,
    steps: Vec<i64>,
    robot_positions: Vec<[f32; 2]>,
    dynamic_positions: Vec<[f32; 2]>,
    clearances: Vec<[ScalarBuffer; 3]>,
    arrived: Vec<f64>,
    trails: Trails,
    markers: Markers,
    events: EventLog,
}

impl Steps {
    pub(crate) fn new(scenario: &Scenario) -> Steps {
        let n = scenario.robots.len();
        Steps {
            robot_ids: scenario.robots.iter().map(|r| r.id.clone()).collect(),
            d_safe: scenario.d_safe,
            steps: Vec::new(),
            robot_positions: Vec::new(),
            dynamic_positions: Vec::new(),
            clearances: (0..n).map(|_| Default::default()).collect(),
            arrived: Vec::new(),
            trails: Trails::new(n),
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
        for (i, s) in r.robots.iter().enumerate() {
            self.robot_positions.push(xy(s.position));
            for (k, kind) in Kind::MARGIN.into_iter().enumerate() {
                let v = s.clearance[kind];
                if v.is_finite() {
                    self.clearances[i][k].push(step, v);
                }
            }
        }
        self.trails.visit(step, r.robots.iter().map(|s| s.position));
        self.dynamic_positions.extend(r.dynamic.iter().map(|&p| xy(p)));
        self.arrived.push(r.robots.iter().filter(|s| s.arrived).count() as f64);
        for e in &r.events {
            if let Event::ContactStarted { step: at, robot, other, point, .. } = e {
                self.markers.add(e.step() as i64, xy(*point), format!("{robot}–{other} @{at}"));
            }
            self.events.note(e);
        }
    }

    /// Sends the buffered steps as columns: one chunk per entity.
    pub(crate) fn send(&mut self, rec: &RecordingStream) -> Result<(), Fault> {
        if self.steps.is_empty() {
            return Ok(());
        }
        let steps = std::mem::take(&mut self.steps);
        let rows = steps.len();
        let index = || [TimeColumn::new_sequence(TIMELINE, steps.iter().copied())];
        let per_row = |n: usize| std::iter::repeat_n(n, rows);

        let robots = std::mem::take(&mut self.robot_positions);
        let n = robots.len() / rows;
        rec.send_columns(
            "world/robots",
            index(),
            Points2D::update_fields().with_positions(robots).columns(per_row(n))?,
        )?;
        let dynamic = std::mem::take(&mut self.dynamic_positions);
        if !dynamic.is_empty() {
            let n = dynamic.len() / rows;
            rec.send_columns(
                "world/dynamic",
                index(),
                Points2D::update_fields().with_positions(dynamic).columns(per_row(n))?,
            )?;
        }

        for (id, series) in self.robot_ids.iter().zip(&mut self.clearances) {
            for (kind, buf) in ["robot", "static", "dynamic"].into_iter().zip(series.iter_mut()) {
                if buf.steps.is_empty() {
                    continue;
                }
                let (s, v) = (std::mem::take(&mut buf.steps), std::mem::take(&mut buf.values));
                rec.send_columns(
                    format!("metrics/clearance/{id}/{kind}"),
                    [TimeColumn::new_sequence(TIMELINE, s)],
                    Scalars::new(v).columns_of_unit_batches()?,
                )?;
            }
        }
        rec.send_columns(
            "metrics/clearance/d_safe",
            index(),
            Scalars::new(std::iter::repeat_n(self.d_safe, rows)).columns_of_unit_batches()?,
        )?;
        rec.send_columns(
            "metrics/arrived",
            index(),
            Scalars::new(std::mem::take(&mut self.arrived)).columns_of_unit_batches()?,
        )?;

        let n = self.robot_ids.len();
        for Window { index, rows, new } in self.trails.rows.take() {
            let path = format!("world/trails/{index}");
            if new {
                rec.log_static(
                    path.as_str(),
                    &LineStrips2D::update_fields()
                        .with_colors((0..n).map(robot_color))
                        .with_radii([Radius::new_ui_points(2.0)])
                        .with_draw_order(30.0),
                )?;
            }
            let (s, strips): (Vec<i64>, Vec<Vec<Strip>>) = rows.into_iter().unzip();
            let lengths = std::iter::repeat_n(n, s.len());
            let cols = LineStrips2D::update_fields().with_strips(strips.into_iter().flatten()).columns(lengths)?;
            rec.send_columns(path, [TimeColumn::new_sequence(TIMELINE, s)], cols)?;
        }
        self.events.send(rec)?;
        for Window { index, rows, new } in self.markers.rows.take() {
            let path = format!("world/contacts/{index}");
            if new {
                rec.log_static(
                    path.as_str(),
                    &Points2D::update_fields()
                        .with_radii([Radius::new_ui_points(5.0)])
                        .with_colors([rgb(CONTACT)])
                        .with_draw_order(60.0),
                )?;
            }
            let lengths: Vec<usize> = rows.iter().map(|(_, (points, _))| points.len()).collect();
            let (s, markers): (Vec<i64>, Vec<_>) = rows.into_iter().unzip();
            let (points, labels): (Vec<_>, Vec<_>) = markers.into_iter().unzip();
            let cols = Points2D::update_fields()
                .with_positions(points.into_iter().flatten())
                .with_labels(labels.into_iter().flatten())
                .columns(lengths)?;
            rec.send_columns(path, [TimeColumn::new_sequence(TIMELINE, s)], cols)?;
        }
        Ok(())
    }
}
