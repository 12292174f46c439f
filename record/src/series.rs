//! Which clearance series a recording holds. Every recording holds the smallest clearance of
//! each kind over the robots at every step (`metrics/min_clearance`, sent with the steps): a
//! plot of three lines whatever the number of robots. A robot's own clearances
//! (`metrics/clearance/<kind>`, one instance per chosen robot) are held only for the robots
//! that touched something or broke a margin ([`robots_with_series`]), which is known only at
//! the end of the run: [`History`] keeps every robot's clearances meanwhile, within a
//! budget, and sends the chosen robots' as one chunk per kind when the run has ended.

use crate::TIMELINE;
use crate::error::Fault;
use crate::map::series_text;
use crate::out::Out;
use crate::paths;
use crate::style::robot_color;
use coati_model::{Event, Kind, Scenario, Summary};
use rerun::{Scalars, SeriesLines, TimeColumn};
use std::collections::{HashMap, HashSet};

/// At most this many robots have series of their own: past it, those that came nearest to
/// something (the smallest clearance of any kind over the run), so the plot stays readable.
pub const MAX_ROBOT_SERIES: usize = 64;

/// How many clearance values (`f32`) [`History`] keeps before it forgets old ones: 128 MiB,
/// 1,100 steps of 10,000 robots with three kinds.
const HISTORY_BUDGET: usize = 32 << 20;

/// Past the budget, a robot with no contact and no margin event so far keeps only its last
/// this many steps (a robot with one keeps all of them, and the budget grows when they fill
/// it).
pub const KEPT_STEPS: usize = 256;

/// The robots, by index in scenario order, whose own clearance series a recording holds:
/// those with a contact episode of any kind or a margin episode, at most
/// [`MAX_ROBOT_SERIES`] of them (those with the smallest clearance over the run, then the
/// first in the scenario), in scenario order.
pub fn robots_with_series(summary: &Summary) -> Vec<usize> {
    let margins: HashSet<&str> = summary.margin_episodes.iter().map(|m| m.robot.as_str()).collect();
    let mut flagged: Vec<(f64, usize)> = summary
        .robots
        .iter()
        .enumerate()
        .filter(|(_, r)| r.contacts.total() > 0 || margins.contains(r.id.as_str()))
        .map(|(i, r)| (Kind::MARGIN.iter().map(|&k| r.min_clearance[k]).fold(f64::INFINITY, f64::min), i))
        .collect();
    if flagged.len() > MAX_ROBOT_SERIES {
        flagged.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        flagged.truncate(MAX_ROBOT_SERIES);
    }
    let mut chosen: Vec<usize> = flagged.into_iter().map(|(_, i)| i).collect();
    chosen.sort_unstable();
    chosen
}

/// Every robot's clearances of the recorded kinds, step by step, until the run has ended.
pub(crate) struct History {
    kinds: Vec<Kind>,
    /// Every step of the run, in order.
    steps: Vec<i64>,
    robots: Vec<Kept>,
    ids: Vec<String>,
    /// Robot ids to their index, to mark the robots events name.
    index: HashMap<String, usize>,
    /// Values held, over every robot.
    held: usize,
    budget: usize,
}

/// One robot's clearances from step `steps[from]` on, the kinds of a step side by side.
#[derive(Default)]
struct Kept {
    from: usize,
    values: Vec<f32>,
    /// It had a contact or a margin event: it keeps every step.
    marked: bool,
}

impl History {
    pub(crate) fn new(scenario: &Scenario, kinds: Vec<Kind>) -> History {
        History::with_budget(scenario, kinds, HISTORY_BUDGET)
    }

    fn with_budget(scenario: &Scenario, kinds: Vec<Kind>, budget: usize) -> History {
        let n = scenario.robots.len();
        // Never so small that it forgets at every step.
        let budget = budget.max(2 * n * KEPT_STEPS * kinds.len());
        History {
            kinds,
            steps: Vec::new(),
            robots: (0..n).map(|_| Kept::default()).collect(),
            ids: scenario.robots.iter().map(|r| r.id.clone()).collect(),
            index: scenario.robots.iter().enumerate().map(|(i, r)| (r.id.clone(), i)).collect(),
            held: 0,
            budget,
        }
    }

    /// Keeps a step's clearances (NaN for one that is not finite: a gap in the line) and
    /// marks the robots its events name.
    pub(crate) fn push(
        &mut self,
        step: i64,
        clearances: impl Iterator<Item = coati_model::trace::Clearance>,
        events: &[Event],
    ) {
        self.steps.push(step);
        for (kept, c) in self.robots.iter_mut().zip(clearances) {
            kept.values.extend(self.kinds.iter().map(|&k| if c[k].is_finite() { c[k] as f32 } else { f32::NAN }));
        }
        self.held += self.robots.len() * self.kinds.len();
        for e in events {
            let (robot, other) = match e {
                Event::ContactStarted { robot, other, kind, .. } => (robot, (*kind == Kind::Robot).then_some(other)),
                Event::MarginStarted { robot, .. } => (robot, None),
                _ => continue,
            };
            for id in std::iter::once(robot).chain(other) {
                if let Some(&i) = self.index.get(id) {
                    self.robots[i].marked = true;
                }
            }
        }
        if self.held > self.budget {
            self.forget();
            // What the marked robots hold is never forgotten: once it fills half the budget,
            // the budget grows with it, so that forgetting does not come back every step.
            if self.held > self.budget / 2 {
                self.budget = 2 * self.held;
            }
        }
    }

    /// Drops all but the last [`KEPT_STEPS`] steps of every robot not marked yet.
    fn forget(&mut self) {
        let kinds = self.kinds.len();
        let keep_from = self.steps.len().saturating_sub(KEPT_STEPS);
        for kept in self.robots.iter_mut().filter(|k| !k.marked && k.from < keep_from) {
            let drop = (keep_from - kept.from) * kinds;
            kept.values.drain(..drop);
            kept.values.shrink_to(KEPT_STEPS * kinds * 2);
            kept.from = keep_from;
            self.held -= drop;
        }
    }

    /// The first step whose clearances are held for robot `i`.
    #[cfg(test)]
    fn first_step(&self, i: usize) -> i64 {
        self.steps[self.robots[i].from]
    }

    /// Sends the clearances of the robots `chosen` (indices in scenario order): per kind, the
    /// looks of the lines (`A7 to robots`, in the robot's colour) and one chunk, a row per
    /// step from the first step any of them holds, one value per chosen robot (NaN before a
    /// robot's first held step).
    pub(crate) fn send(&self, out: &Out, chosen: &[usize]) -> Result<(), Fault> {
        let Some(from) = chosen.iter().map(|&i| self.robots[i].from).min() else {
            return Ok(());
        };
        let rows = self.steps.len() - from;
        for (k, &kind) in self.kinds.iter().enumerate() {
            let mut values = Vec::with_capacity(rows * chosen.len());
            for row in from..self.steps.len() {
                values.extend(chosen.iter().map(|&i| {
                    let kept = &self.robots[i];
                    match row.checked_sub(kept.from) {
                        Some(t) => kept.values[t * self.kinds.len() + k] as f64,
                        None => f64::NAN,
                    }
                }));
            }
            let names = chosen.iter().map(|&i| format!("{} to {}", self.ids[i], series_text(kind)));
            let looks = SeriesLines::new()
                .with_names(names)
                .with_colors(chosen.iter().map(|&i| robot_color(i)))
                .with_widths([1.5]);
            out.log_static(&paths::clearance(kind), &looks)?;
            let index = [TimeColumn::new_sequence(TIMELINE, self.steps[from..].iter().copied())];
            let columns = Scalars::new(values).columns(std::iter::repeat_n(chosen.len(), rows))?;
            out.send_columns(&paths::clearance(kind), index, columns)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use coati_model::PerKind;
    use coati_model::trace::Clearance;
    use coati_model::trace::{MarginEpisode, RobotSummary};

    fn robot(id: &str, contacts: u32, min: f64) -> RobotSummary {
        let mut c = PerKind::<u32>::default();
        c[Kind::Robot] = contacts;
        let mut m = Clearance::NONE;
        m[Kind::Static] = min;
        RobotSummary {
            id: id.into(),
            arrived: true,
            arrival_step: Some(1),
            travelled: 1.0,
            min_clearance: m,
            contacts: c,
            demands: Vec::new(),
            steps_below_d_safe: 0,
            max_tracking_error: 0.0,
            max_heading_error: None,
        }
    }

    fn summary(robots: Vec<RobotSummary>, margins: &[&str]) -> Summary {
        let margin = |r: &&str| MarginEpisode {
            robot: r.to_string(),
            kind: Kind::Static,
            other: "S1".into(),
            start_step: 1,
            end_step: None,
            min: 0.0,
            min_step: 1,
            min_substep: 1,
        };
        Summary {
            steps_simulated: 1,
            substeps: 10,
            finished: true,
            robots,
            dynamic_ids: Vec::new(),
            episodes: Vec::new(),
            margin_episodes: margins.iter().map(margin).collect(),
            events: Vec::new(),
            digest: String::new(),
        }
    }

    #[test]
    fn series_are_for_the_robots_that_touched_or_broke_a_margin() {
        let robots = vec![robot("A", 0, 3.0), robot("B", 2, -0.1), robot("C", 0, 0.05), robot("D", 0, 2.0)];
        assert_eq!(robots_with_series(&summary(robots.clone(), &["C"])), [1, 2], "B touched, C broke a margin");
        assert_eq!(robots_with_series(&summary(robots, &[])), [1]);
    }

    #[test]
    fn past_the_cap_the_nearest_robots_keep_their_series_in_scenario_order() {
        let n = MAX_ROBOT_SERIES + 10;
        // Robot i touched with a clearance of (n - i) / 100: the last ones came nearest.
        let robots = (0..n).map(|i| robot(&format!("R{i}"), 1, (n - i) as f64 / 100.0)).collect();
        let chosen = robots_with_series(&summary(robots, &[]));
        assert_eq!(chosen, (10..n).collect::<Vec<_>>());
    }

    #[test]
    fn past_its_budget_the_history_keeps_every_step_of_a_marked_robot_only() {
        let text = "name = \"h\"\n[world]\nmin = [0.0, 0.0]\nmax = [50.0, 10.0]\n[robot]\nradius = 0.5\nmax_speed = 1.0\nmax_accel = 1.0\n[safety]\nd_safe = 0.5\n[[robots]]\nid = \"A\"\nstart = [5.0, 5.0]\ngoal = [5.0, 5.0]\n[[robots]]\nid = \"B\"\nstart = [15.0, 5.0]\ngoal = [15.0, 5.0]\n[[robots]]\nid = \"C\"\nstart = [25.0, 5.0]\ngoal = [25.0, 5.0]\n";
        let scenario = Scenario::parse(text, "h.toml").unwrap().scenario;
        let mut h = History::with_budget(&scenario, vec![Kind::Robot], 0);
        let steps = 4 * KEPT_STEPS;
        for s in 0..steps {
            let c = |v: f64| {
                let mut c = Clearance::NONE;
                c[Kind::Robot] = v;
                c
            };
            let events = if s == 5 {
                vec![Event::MarginStarted {
                    step: 5,
                    substep: 1,
                    robot: "B".into(),
                    other: "C".into(),
                    kind: Kind::Robot,
                    clearance: 0.1,
                }]
            } else {
                Vec::new()
            };
            h.push(s as i64, [c(s as f64), c(s as f64 + 0.5), c(f64::INFINITY)].into_iter(), &events);
        }
        assert_eq!(h.first_step(1), 0, "B was marked at step 5 and keeps every step");
        for i in [0, 2] {
            let first = h.first_step(i);
            assert!(first > 0 && first <= (steps - KEPT_STEPS) as i64, "robot {i} forgot its start: {first}");
            assert_eq!(h.robots[i].values.len(), steps - first as usize, "robot {i}: one value per step kept");
        }
        assert_eq!(h.robots[0].values.last(), Some(&((steps - 1) as f32)));
        assert!(h.robots[2].values[0].is_nan(), "nothing of that kind in reach: a gap");
        assert_eq!(h.held, h.robots.iter().map(|k| k.values.len()).sum::<usize>());
        assert!(h.budget > 2 * 3 * KEPT_STEPS, "B's steps filled the budget, which grew: {}", h.budget);
        assert!(h.held <= h.budget);
    }
}
