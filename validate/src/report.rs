//! The verdict on one executed plan and its report file, `coati-report/1` (JSON).
//!
//! A [`Report`] is a pure function of the scenario, the plan and the simulator's
//! [`Summary`]; only `timing_ms` depends on the machine. Numbers are rounded to six
//! decimals so that reports read well and diff cleanly; digests keep the exact values.

use crate::lorr::LorrFacts;
use crate::mapf::{MapfFacts, MapfView};
use coati_model::input::{InputError, JsonFormat, Problem, read_json, repeated_ids, write_json};
use coati_model::plan::nominal_steps;
use coati_model::trace::kind::margin_kinds;
use coati_model::{Kind, NoiseOptions, PerKind, SimOptions, Summary, Trial};
use coati_model::{Plan, Scenario, Vec2};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

pub const REPORT_FORMAT: &str = "coati-report/1";
const FORMAT: JsonFormat = JsonFormat { tag: REPORT_FORMAT, what: "report" };

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Verdict {
    /// No contact episode of any kind.
    pub collision_free: bool,
    /// No clearance to a robot, static or dynamic obstacle below `d_safe`.
    pub margins_ok: bool,
    pub all_arrived: bool,
    /// Whether arrivals count: not for a lifelong run (a League of Robot Runners output),
    /// whose robots have no single goal; its verdict is its contacts and clearances.
    #[serde(default = "yes", skip_serializing_if = "is_true")]
    pub arrivals_judged: bool,
}

fn yes() -> bool {
    true
}

fn is_true(b: &bool) -> bool {
    *b
}

impl Verdict {
    pub fn clean(&self) -> bool {
        self.collision_free && self.margins_ok && (self.all_arrived || !self.arrivals_judged)
    }
}

/// Contact episodes by kind (in a report's totals, robot-robot episodes are counted once per
/// pair; per robot, every episode the robot took part in).
pub type Contacts = PerKind<u32>;

/// Smallest surface-to-surface clearance of each kind held to `d_safe` over the run;
/// `None` when the scenario has nothing of that kind (no wall entry: walls only count as
/// contacts).
pub type MinClearance = PerKind<Option<f64>>;

#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Totals {
    pub planned_length: f64,
    pub travelled_length: f64,
    /// Sum of the arrival steps; a robot that never arrived counts every simulated step.
    pub arrival_steps: u64,
    /// Sum over the robots of the steps each spent below `d_safe` from a robot, a static or
    /// a dynamic obstacle (MRPB's time in the danger zone; 0 in reports written before it).
    #[serde(default)]
    pub steps_below_d_safe: u64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotReport {
    pub id: String,
    pub arrived: bool,
    pub arrival_step: Option<u64>,
    /// ceil(planned length / max_speed), the paper's Table 1.
    pub nominal_steps: u64,
    pub planned_length: f64,
    pub travelled_length: f64,
    pub contacts: Contacts,
    #[serde(with = "margin_kinds")]
    pub min_clearance: MinClearance,
    /// What the plan's `times` ask beyond the robot's limits, if anything.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub flags: Vec<String>,
    /// Steps during which the robot was closer than `d_safe` to a robot, a static or a
    /// dynamic obstacle (MRPB's time in the danger zone).
    #[serde(default)]
    pub steps_below_d_safe: u64,
    /// The largest distance from its reference at the end of a step, map units.
    #[serde(default)]
    pub max_tracking_error: f64,
    /// A differential robot's largest angle between its heading and the direction its
    /// reference moves in, radians. Absent for an omni robot.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_heading_error: Option<f64>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReportEvent {
    pub step: u64,
    /// `contact_started`, `contact_ended`, `margin_started`, `margin_ended` or `arrived`.
    pub kind: String,
    pub a: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub b: Option<String>,
    /// For contacts, its kind (`robot_static`, …); for margins, what the clearance is to.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub what: Option<String>,
    /// For a margin start, the clearance then; for its end, the smallest during it; for a
    /// contact's end, its depth.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub value: Option<f64>,
    /// For a margin event, the physics step within `step` (1 to the substeps; 0 at step 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub substep: Option<u32>,
}

/// A contact episode: who touched whom, when, where it began, and how deep it went.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReportEpisode {
    pub kind: Kind,
    /// A robot; for robot-robot the one that comes first in the scenario.
    pub a: String,
    pub b: String,
    pub start_step: u64,
    /// `None` when still touching at the end of the run.
    pub end_step: Option<u64>,
    /// The smallest clearance of the pair during the episode, measured within every
    /// physics step: negative when they overlapped (by that much), up to 0.02 for a pass
    /// that only came within rapier's contact distance.
    pub depth: f64,
    pub point: Vec2,
    /// For robot-robot on a plan that reads as MAPF: the relative motion of the pair during
    /// the solver step in which the contact began (`following at a right angle`, …), which
    /// names the solver's assumption that broke. Absent otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub motion: Option<String>,
}

/// How a run other than the ideal one was executed: the simulator's options (the policy
/// among them), and for a trial of a robust batch, which one and its noise.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExecutionInfo {
    pub options: SimOptions,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub trial: Option<Trial>,
    #[serde(default)]
    pub noise: NoiseOptions,
    /// The delay model `noise.delay_from` was read into (`--delay-from`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lorr_delay: Option<coati_model::lorr::DelayConfig>,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimingMs {
    pub plan: f64,
    pub sim: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Report {
    pub format: String,
    pub scenario: String,
    pub planner: String,
    pub seed: Option<u64>,
    /// SHA-256 of the plan file's bytes as written (or read).
    pub plan_digest: String,
    /// The simulator's digest of every step of the trace.
    pub trace_digest: String,
    pub verdict: Verdict,
    pub contacts: Contacts,
    #[serde(with = "margin_kinds")]
    pub min_clearance: MinClearance,
    /// Step at which the last robot arrived; `null` when some robot never did.
    pub makespan: Option<u64>,
    pub steps_simulated: u64,
    pub totals: Totals,
    /// The largest distance of any robot from its reference at the end of a step, map
    /// units (MRPB's tracking error; 0 in reports written before it).
    #[serde(default)]
    pub max_tracking_error: f64,
    /// The largest heading error of any differential robot, radians; absent when every
    /// robot is omni.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_heading_error: Option<f64>,
    /// Absent for the ideal run (`time` policy, no noise).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub execution: Option<ExecutionInfo>,
    pub robots: Vec<RobotReport>,
    /// Every contact episode, in the order they started (absent from reports written
    /// before contacts had a depth).
    #[serde(default)]
    pub contact_episodes: Vec<ReportEpisode>,
    /// The plan read as MAPF, when it is a grid plan that moves cell to cell at solver
    /// steps (see [`crate::mapf`]). Absent otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mapf: Option<MapfFacts>,
    /// For a League of Robot Runners output: the kit's verdict beside physics'. Absent
    /// otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lorr: Option<LorrFacts>,
    pub events: Vec<ReportEvent>,
    pub timing_ms: TimingMs,
}

/// SHA-256 of `bytes`, lowercase hex.
pub fn digest(bytes: &[u8]) -> String {
    Sha256::digest(bytes).iter().map(|b| format!("{b:02x}")).collect()
}

/// Six decimals: enough for any map unit, stable to print.
fn r6(x: f64) -> f64 {
    let y = (x * 1e6).round() / 1e6;
    if y == 0.0 { 0.0 } else { y }
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then(|| r6(x))
}

impl Report {
    /// The report of `plan` (whose file had `plan_bytes`) executed as `summary` says.
    ///
    /// One function: the report is one struct literal fed by one pass over the robots;
    /// each field is computed where it is set, in the order the report writes them.
    pub fn build(scenario: &Scenario, plan: &Plan, plan_bytes: &[u8], summary: &Summary, timing: TimingMs) -> Report {
        let d_safe = scenario.d_safe;
        let mut robots = Vec::with_capacity(scenario.robots.len());
        let mut totals = Totals::default();
        let mut contacts = Contacts::default();
        let mut min = PerKind::<f64>::NONE;
        let mut margins_ok = true;
        let by_id = plan.by_id();
        for (robot, rs) in scenario.robots.iter().zip(&summary.robots) {
            let planned = by_id.get(robot.id.as_str()).map(|p| p.length()).unwrap_or(0.0);
            let mc = rs.min_clearance;
            min = min.min(&mc);
            if Kind::MARGIN.iter().any(|&k| mc[k] < d_safe) {
                margins_ok = false;
            }
            totals.planned_length += planned;
            totals.travelled_length += rs.travelled;
            totals.arrival_steps += rs.arrival_step.unwrap_or(summary.steps_simulated);
            totals.steps_below_d_safe += rs.steps_below_d_safe;
            contacts = contacts.zip_with(&rs.contacts, |a, b| a + b);
            let flags = rs
                .demands
                .iter()
                .map(|d| {
                    let what = match d.kind {
                        coati_model::trace::DemandKind::Speed => "speed",
                        coati_model::trace::DemandKind::Accel => "acceleration",
                    };
                    format!("segment {}: {what} {} exceeds the limit {}", d.segment, r6(d.required), r6(d.limit))
                })
                .collect();
            robots.push(RobotReport {
                id: robot.id.clone(),
                arrived: rs.arrived,
                arrival_step: rs.arrival_step,
                nominal_steps: nominal_steps(planned, robot.params.max_speed),
                planned_length: r6(planned),
                travelled_length: r6(rs.travelled),
                contacts: rs.contacts,
                min_clearance: margin_minima(&mc),
                flags,
                steps_below_d_safe: rs.steps_below_d_safe,
                max_tracking_error: r6(rs.max_tracking_error),
                max_heading_error: rs.max_heading_error.map(r6),
            });
        }
        // Robot-robot episodes are counted once per pair in the totals, not once per robot.
        contacts[Kind::Robot] = summary.contacts(Kind::Robot).count() as u32;
        let all_arrived = summary.robots.iter().all(|r| r.arrived);
        let makespan =
            if all_arrived { summary.robots.iter().filter_map(|r| r.arrival_step).max().or(Some(0)) } else { None };
        let events = summary
            .events
            .iter()
            .map(|e| ReportEvent {
                step: e.step(),
                kind: e.name().into(),
                a: e.robot().to_string(),
                b: e.other().map(String::from),
                what: e.kind().map(|k| k.name().to_string()),
                value: e.value().map(r6),
                substep: e.substep(),
            })
            .collect();
        let mapf = MapfView::of(scenario, plan);
        let lorr = LorrFacts::of(scenario, plan, summary);
        let contact_episodes = summary
            .episodes
            .iter()
            .map(|e| ReportEpisode {
                motion: match (&mapf, e.kind) {
                    (Some(m), Kind::Robot) => m.motion(&e.a, &e.b, e.start_step).map(|c| c.as_str().to_string()),
                    _ => None,
                },
                kind: e.kind,
                a: e.a.clone(),
                b: e.b.clone(),
                start_step: e.start_step,
                end_step: e.end_step,
                depth: r6(e.depth),
                point: Vec2::new(r6(e.point.x), r6(e.point.y)),
            })
            .collect();
        totals.planned_length = r6(totals.planned_length);
        totals.travelled_length = r6(totals.travelled_length);
        Report {
            format: REPORT_FORMAT.into(),
            scenario: scenario.name.clone(),
            planner: plan.planner.clone().unwrap_or_else(|| "external".into()),
            seed: plan.seed,
            plan_digest: digest(plan_bytes),
            trace_digest: summary.digest.clone(),
            verdict: Verdict {
                collision_free: summary.episodes.is_empty(),
                margins_ok,
                all_arrived,
                arrivals_judged: lorr.is_none(),
            },
            contacts,
            min_clearance: margin_minima(&min),
            makespan,
            steps_simulated: summary.steps_simulated,
            totals,
            max_tracking_error: r6(summary.robots.iter().map(|r| r.max_tracking_error).fold(0.0, f64::max)),
            max_heading_error: summary.robots.iter().filter_map(|r| r.max_heading_error).reduce(f64::max).map(r6),
            execution: None,
            robots,
            contact_episodes,
            mapf: mapf.map(|m| m.facts),
            lorr,
            events,
            timing_ms: TimingMs { plan: r3(timing.plan), sim: r3(timing.sim) },
        }
    }

    /// Two-space indented JSON with a final newline.
    pub fn to_json(&self) -> String {
        write_json(self)
    }

    /// Reads a report (or a baseline, which is a report). `source` names the file.
    pub fn parse(text: &str, source: &str) -> Result<Report, InputError> {
        let report: Report = read_json(text, source, FORMAT)?;
        // The comparison with a baseline matches robots by id: each must appear once.
        let problems: Vec<Problem> = repeated_ids(report.robots.iter().map(|r| r.id.as_str()))
            .into_iter()
            .map(|(k, first)| {
                let id = &report.robots[k].id;
                Problem {
                    position: None,
                    entry: format!("robots[{k}] ({id})"),
                    message: format!(
                        "robot {id} appears twice (also robots[{first}]); a report has one entry per robot"
                    ),
                }
            })
            .collect();
        InputError::check(source, problems)?;
        Ok(report)
    }

    /// The same report, saying how the run was executed when it is not the ideal run
    /// (another policy, or a trial with noise).
    pub fn executed(self, options: &SimOptions, trial: Option<Trial>, noise: &NoiseOptions) -> Report {
        let ideal = options.policy == coati_model::Policy::Time && !noise.any();
        let execution = (!ideal).then_some(ExecutionInfo {
            options: *options,
            trial,
            noise: noise.clone(),
            lorr_delay: noise.lorr_delay,
        });
        Report { execution, ..self }
    }

    /// The same report with `timing_ms` zeroed: what two runs of the same inputs share.
    pub fn without_timing(&self) -> Report {
        Report { timing_ms: TimingMs::default(), ..self.clone() }
    }
}

fn r3(x: f64) -> f64 {
    (x * 1e3).round() / 1e3
}

/// The minima of the kinds held to `d_safe`, rounded; `None` where there is nothing of a
/// kind (and always for the walls).
fn margin_minima(c: &PerKind<f64>) -> MinClearance {
    PerKind::from_fn(|k| if Kind::MARGIN.contains(&k) { finite(c[k]) } else { None })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::regress::{Strictness, compare};

    const BASELINE: &str = include_str!("../../scenarios/baselines/seed12-coa-s1.report.json");

    // Found with the `report` fuzz target's self-comparison: a report whose robots repeat an
    // id was accepted, and `compare` matches robots by id (the first one wins), so such a
    // baseline compared with itself reported a robot that stopped or started arriving.
    #[test]
    fn report_with_a_robot_twice_is_rejected_instead_of_differing_from_itself() {
        let mut value: serde_json::Value = serde_json::from_str(BASELINE).unwrap();
        let robots = value["robots"].as_array_mut().unwrap();
        let mut twin = robots[0].clone();
        twin["arrived"] = serde_json::Value::Bool(false);
        twin["arrival_step"] = serde_json::Value::Null;
        robots.push(twin);
        let k = robots.len() - 1;
        let e = Report::parse(&value.to_string(), "b.json").unwrap_err();
        assert_eq!(
            e.to_string(),
            format!(
                "b.json: 1 problem\n  b.json: robots[{k}] (R1): robot R1 appears twice (also robots[0]); a report has one entry per robot"
            )
        );
        // The file as written compares equal to itself.
        let r = Report::parse(BASELINE, "b.json").unwrap();
        assert!(compare(&r, &r, Strictness::default()).is_empty());
    }
}
