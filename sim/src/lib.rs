//! coati's simulation stage: executes a [`Plan`] in a rapier2d world and streams the trace.
//!
//! [`simulate`] builds the world of a [`Scenario`] (`world.rs`: fixed colliders for static
//! obstacles and walls, kinematic bodies for dynamic obstacles, dynamic bodies for robots),
//! then advances it one step (one unit of time) at a time, each split into
//! [`SimOptions::substeps`] physics steps. Before every physics step each robot's
//! [`Controller`] turns its reference [`Trajectory`] into an impulse and every dynamic
//! obstacle is moved to [`coati_planner::DynamicObstacle::position_at`]; after it,
//! rapier's collision events become contact episodes ([`ContactEpisode`] explains the
//! debounce). Once per step the clearances are measured through the
//! query pipeline, arrivals and margin violations are noted, and the resulting
//! [`StepRecord`] goes to every [`Observer`] and into the trace digest. The run ends with
//! a [`Summary`]. Data flows one way: `&Scenario, &Plan -> StepRecord* -> Summary`; this
//! crate knows nothing of reports, recordings or files.
//!
//! Nothing depends on wall-clock time or on hash-map order, and rapier runs with
//! `enhanced-determinism`, so the same inputs give the same trace, and the same digest,
//! on every machine.

mod contacts;
mod controller;
mod digest;
mod event;
pub mod kind;
mod measure;
mod run;
pub mod trace;
mod world;

#[cfg(test)]
mod proptests;
#[cfg(test)]
mod robustness;
#[cfg(test)]
mod tests;
#[cfg(test)]
mod testutil;

pub use controller::{Controller, Target};
pub use event::Event;
pub use kind::{Kind, PerKind};
pub use trace::{
    Clearance, ContactCounts, ContactEpisode, Demand, DemandKind, MarginEpisode, Observer, ObserverError, RobotState,
    RobotSummary, StepRecord, Summary, Trace, TraceCollector,
};

use coati_planner::{Control, InputError, OptionError, OptionNames, Plan, Scenario, Stop, Trajectory};
use run::Run;
use serde::{Deserialize, Serialize};

/// How a plan is executed: the simulator's options, defined once (as
/// [`coati_planner::PlanOptions`] is for the planners). The first three are options of the
/// command line and of suite files; the others are fixed settings of the simulator.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "cli", derive(clap::Args))]
#[serde(default, deny_unknown_fields)]
pub struct SimOptions {
    /// Physics steps per step.
    #[cfg_attr(feature = "cli", arg(long, default_value_t = SimOptions::default().substeps))]
    pub substeps: u32,
    /// Last step to simulate (default: three times the longest nominal arrival).
    #[cfg_attr(feature = "cli", arg(long))]
    pub max_steps: Option<u64>,
    /// A robot has arrived when its centre is this close to its goal (map units).
    #[cfg_attr(feature = "cli", arg(long, default_value_t = SimOptions::default().arrival_tolerance))]
    pub arrival_tolerance: f64,
    /// The controller's position gain, 1/step (see [`Controller::gain`]).
    #[serde(skip)]
    #[cfg_attr(feature = "cli", arg(skip = SimOptions::default().gain))]
    pub gain: f64,
    /// Robot mass per unit of disk area; it only matters when bodies of different sizes
    /// push each other.
    #[serde(skip)]
    #[cfg_attr(feature = "cli", arg(skip = SimOptions::default().density))]
    pub density: f64,
    /// A robot is at rest below this speed (map units per step). The run finishes once
    /// every robot has arrived and is at rest; 0.01 is a hundredth of a map unit per step.
    #[serde(skip)]
    #[cfg_attr(feature = "cli", arg(skip = SimOptions::default().rest_speed))]
    pub rest_speed: f64,
}

impl Default for SimOptions {
    fn default() -> Self {
        SimOptions {
            substeps: 10,
            max_steps: None,
            arrival_tolerance: 0.5,
            gain: Controller::default().gain,
            density: 1.0,
            rest_speed: 0.01,
        }
    }
}

/// The default step limit never goes below this, so robots whose paths are very short
/// still have time to settle.
pub const MIN_MAX_STEPS: u64 = 50;

/// Three times the longest nominal arrival (the last reference trajectory's end, rounded
/// up to a step), and at least [`MIN_MAX_STEPS`]; never before the last dynamic obstacle
/// (arriving at `dynamic_end`) has stopped, so a robot it hits after arriving is seen.
pub fn default_max_steps<'a>(trajectories: impl IntoIterator<Item = &'a Trajectory>, dynamic_end: f64) -> u64 {
    let longest = trajectories.into_iter().map(Trajectory::end_time).fold(0.0, f64::max);
    (longest.ceil() as u64).saturating_mul(3).max(MIN_MAX_STEPS).max(dynamic_end.ceil() as u64 + 1)
}

/// When the last dynamic obstacle reaches its goal and stops.
pub(crate) fn dynamic_end(scenario: &Scenario) -> f64 {
    scenario.dynamic_obstacles.iter().map(|d| d.arrival_time()).fold(0.0, f64::max)
}

#[derive(Debug, thiserror::Error)]
pub enum SimError {
    #[error("the plan does not fit the scenario: {0}")]
    Plan(#[from] InputError),
    #[error(transparent)]
    Option(#[from] OptionError),
    #[error("scenario: {0}")]
    Scenario(String),
    /// An observer could not do its work (a recording that cannot be written).
    #[error("{0}")]
    Observer(ObserverError),
    /// Cancelled or out of time after `step` steps.
    #[error("simulation stopped after step {step}: {stop}")]
    Stopped { step: u64, stop: Stop },
}

impl SimError {
    /// The message, naming options as `names` says (the binary names them as flags).
    pub fn describe(&self, names: OptionNames) -> String {
        match self {
            SimError::Option(e) => e.describe(names),
            other => other.to_string(),
        }
    }
}

impl SimOptions {
    /// Checks every option under its key.
    pub fn validate(&self) -> Result<(), OptionError> {
        if self.substeps == 0 {
            return Err(OptionError::new("substeps", "must be at least 1 (physics steps per step), got 0"));
        }
        if self.max_steps == Some(0) {
            return Err(OptionError::new("max_steps", "must be at least 1, got 0; leave it unset for the default"));
        }
        for (key, x) in [
            ("arrival_tolerance", self.arrival_tolerance),
            ("gain", self.gain),
            ("density", self.density),
            ("rest_speed", self.rest_speed),
        ] {
            if !(x.is_finite() && x > 0.0) {
                return Err(OptionError::new(key, format!("must be a positive finite number, got {x}")));
            }
        }
        Ok(())
    }
}

/// Checks what the plan check does not: values a hand-built scenario could get wrong
/// and rapier cannot work with.
fn check_scenario(scenario: &Scenario) -> Result<(), SimError> {
    let positive = |x: f64| x.is_finite() && x > 0.0;
    for r in &scenario.robots {
        let p = r.params;
        if !(positive(p.radius) && positive(p.max_speed) && positive(p.max_accel)) {
            return Err(SimError::Scenario(format!(
                "robot {}: radius, max_speed and max_accel must be positive and finite, got {}, {}, {}",
                r.id, p.radius, p.max_speed, p.max_accel
            )));
        }
        if !(r.start.is_finite() && r.goal.is_finite()) {
            return Err(SimError::Scenario(format!("robot {}: start and goal must be finite", r.id)));
        }
    }
    for d in &scenario.dynamic_obstacles {
        if !(positive(d.radius) && positive(d.speed) && d.start.is_finite() && d.goal.is_finite()) {
            return Err(SimError::Scenario(format!(
                "dynamic obstacle {}: radius and speed must be positive and finite, start and goal finite",
                d.id
            )));
        }
    }
    let w = scenario.world;
    if !(w.min.is_finite() && w.max.is_finite() && w.min.x < w.max.x && w.min.y < w.max.y) {
        return Err(SimError::Scenario("world: min must be below max on both axes".into()));
    }
    if !scenario.d_safe.is_finite() {
        return Err(SimError::Scenario(format!("d_safe must be finite, got {}", scenario.d_safe)));
    }
    Ok(())
}

/// Executes `plan` in `scenario`, pushing every step (step 0, the initial state, first)
/// and then the summary to each observer. Contacts and margin violations are recorded,
/// never fatal: the run goes on to the end, unless `control` stops it (checked before
/// every step).
pub fn simulate(
    scenario: &Scenario,
    plan: &Plan,
    opts: &SimOptions,
    observers: &mut [&mut dyn Observer],
    control: &Control,
) -> Result<Summary, SimError> {
    opts.validate()?;
    check_scenario(scenario)?;
    plan.check(scenario, "plan")?;
    let mut run = Run::new(scenario, plan, opts);

    let (first, mut finished) = run.first_step();
    run.publish(first, observers).map_err(SimError::Observer)?;
    let mut step = 0;
    while step < run.max_steps && !finished {
        control.check().map_err(|stop| SimError::Stopped { step, stop })?;
        step += 1;
        let (record, done) = run.step(step);
        finished = done;
        run.publish(record, observers).map_err(SimError::Observer)?;
    }
    let summary = run.finish(step, finished);
    for o in observers.iter_mut() {
        o.finish(&summary).map_err(SimError::Observer)?;
    }
    Ok(summary)
}
