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
//!
//! Robust trials execute one plan many times: an [`Execution`] holds what every trial
//! shares (the checked inputs, the reference trajectories, the Action Dependency Graph of
//! the `adg` [`Policy`]), and [`Execution::run`] runs one [`Trial`] with the noise of
//! [`NoiseOptions`] drawn for it (`noise.rs`); the reference clocks (`clock.rs`) carry
//! delays and the graph's waits. Without noise and with the `time` policy a run is the
//! ideal run, whose trace digests the baselines pin.

pub mod adg;
mod clock;
mod contacts;
mod controller;
mod digest;
mod event;
pub mod kind;
mod measure;
pub mod noise;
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
#[cfg(test)]
mod trials;

pub use adg::{Adg, Places};
pub use controller::{Controller, Target};
pub use event::Event;
pub use kind::{Kind, PerKind};
pub use noise::{Delay, Jitter, NoiseOptions, Trial};
pub use trace::{
    Clearance, ContactCounts, ContactEpisode, Demand, DemandKind, MarginEpisode, Observer, ObserverError, RobotState,
    RobotSummary, StepRecord, Summary, Trace, TraceCollector,
};

use coati_planner::options::DEFAULT_SOUND_MARGIN;
use coati_planner::{Control, InputError, OptionError, OptionNames, Plan, Scenario, Stop, Trajectory, timing};
use run::Run;
use serde::{Deserialize, Serialize};

/// How robots keep to a plan.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[serde(rename_all = "kebab-case")]
pub enum Policy {
    /// Track the plan's clock: every robot is where the plan has it at each step, unless a
    /// delay holds it back.
    #[default]
    Time,
    /// The plan's Action Dependency Graph: a robot starts a stretch of its path only when
    /// every robot the plan sends through the same place earlier has left it.
    Adg,
}

impl Policy {
    pub fn name(self) -> &'static str {
        match self {
            Policy::Time => "time",
            Policy::Adg => "adg",
        }
    }
}

impl std::fmt::Display for Policy {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// How a plan is executed: the simulator's options, defined once (as
/// [`coati_planner::PlanOptions`] is for the planners). The first six are options of the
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
    /// How robots keep to the plan: `time` tracks the plan's clock, `adg` its Action
    /// Dependency Graph (robots wait for whoever the plan sends through a shared place first).
    #[cfg_attr(feature = "cli", arg(long, value_enum, default_value_t = SimOptions::default().policy))]
    pub policy: Policy,
    /// adg: two robots' stretches of path share a place when they come within D_min plus
    /// this (map units): room for the controller's tracking error.
    #[cfg_attr(feature = "cli", arg(long, default_value_t = SimOptions::default().place_margin))]
    pub place_margin: f64,
    /// adg for grid plans: places are the cells of a grid of this size (map units) from the
    /// world's min corner, instead of swept disks.
    #[cfg_attr(feature = "cli", arg(long, value_name = "SIZE"))]
    pub place_cell: Option<f64>,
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
            policy: Policy::Time,
            place_margin: DEFAULT_SOUND_MARGIN,
            place_cell: None,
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
        if !(self.place_margin.is_finite() && self.place_margin >= 0.0) {
            return Err(OptionError::new(
                "place_margin",
                format!("must be a non-negative number, got {}", self.place_margin),
            ));
        }
        if let Some(c) = self.place_cell
            && !(c.is_finite() && c > 0.0)
        {
            return Err(OptionError::new("place_cell", format!("must be a positive number of map units, got {c}")));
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
/// every step). This is the ideal run: no noise (under `opts.policy`).
pub fn simulate(
    scenario: &Scenario,
    plan: &Plan,
    opts: &SimOptions,
    observers: &mut [&mut dyn Observer],
    control: &Control,
) -> Result<Summary, SimError> {
    Execution::new(scenario, plan, opts, &NoiseOptions::default())?.run(Trial::default(), observers, control)
}

/// What one robot's every run shares besides its reference trajectory: when its last leg
/// begins and what the plan's times ask of it.
pub(crate) struct Reference {
    /// The reference is on its last leg from this plan time on: arrival only counts then,
    /// so a path that passes near its goal earlier is still driven to the end.
    pub(crate) last_leg: f64,
    pub(crate) demands: Vec<Demand>,
}

/// A plan ready to be executed any number of times: the inputs checked once, the reference
/// trajectories and (under the `adg` policy) the Action Dependency Graph built once, shared
/// by every trial (and by threads: runs borrow it).
pub struct Execution<'a> {
    pub(crate) scenario: &'a Scenario,
    pub(crate) opts: SimOptions,
    pub(crate) noise: NoiseOptions,
    pub(crate) references: Vec<Reference>,
    pub(crate) trajectories: Vec<Trajectory>,
    pub(crate) adg: Option<Adg>,
}

impl<'a> Execution<'a> {
    /// Checks the options, the noise, the scenario and the plan, and builds what every run
    /// of it shares.
    pub fn new(
        scenario: &'a Scenario,
        plan: &Plan,
        opts: &SimOptions,
        noise: &NoiseOptions,
    ) -> Result<Execution<'a>, SimError> {
        opts.validate()?;
        noise.validate()?;
        check_scenario(scenario)?;
        plan.check(scenario, "plan")?;
        let ordered = plan.ordered(scenario);
        let mut references = Vec::with_capacity(scenario.robots.len());
        let mut trajectories = Vec::with_capacity(scenario.robots.len());
        for (r, rp) in scenario.robots.iter().zip(&ordered) {
            let trajectory = Trajectory::for_plan(rp, &r.params);
            let knots = trajectory.knot_times();
            let last_leg = if knots.len() >= 2 { knots[knots.len() - 2] } else { 0.0 };
            let demands = match &rp.times {
                Some(times) => timing::demands(&rp.waypoints, times, &r.params),
                None => Vec::new(),
            };
            references.push(Reference { last_leg, demands });
            trajectories.push(trajectory);
        }
        let adg = (opts.policy == Policy::Adg).then(|| {
            let places = match opts.place_cell {
                Some(size) => Places::Cells { size },
                None => Places::Swept { margin: opts.place_margin },
            };
            Adg::build(scenario, &trajectories, places)
        });
        Ok(Execution { scenario, opts: *opts, noise: *noise, references, trajectories, adg })
    }

    /// Runs `trial`: its noise drawn from `trial.seed` and `trial.index` (see `noise.rs`),
    /// every step pushed to the observers as [`simulate`] does.
    pub fn run(
        &self,
        trial: Trial,
        observers: &mut [&mut dyn Observer],
        control: &Control,
    ) -> Result<Summary, SimError> {
        self.execute(&self.noise, trial, observers, control)
    }

    /// The run without noise under the same policy: what every trial departs from.
    pub fn run_ideal(&self, observers: &mut [&mut dyn Observer], control: &Control) -> Result<Summary, SimError> {
        self.execute(&NoiseOptions::default(), Trial::default(), observers, control)
    }

    fn execute(
        &self,
        noise: &NoiseOptions,
        trial: Trial,
        observers: &mut [&mut dyn Observer],
        control: &Control,
    ) -> Result<Summary, SimError> {
        let mut run = Run::new(self, noise, trial);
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

    pub fn scenario(&self) -> &Scenario {
        self.scenario
    }

    pub fn options(&self) -> &SimOptions {
        &self.opts
    }

    pub fn noise(&self) -> &NoiseOptions {
        &self.noise
    }

    /// The robots' reference trajectories, in scenario order.
    pub fn trajectories(&self) -> &[Trajectory] {
        &self.trajectories
    }

    /// The Action Dependency Graph, under the `adg` policy.
    pub fn adg(&self) -> Option<&Adg> {
        self.adg.as_ref()
    }
}
