//! coati's simulation stage: executes a [`Plan`] in a rapier2d world and streams the trace.
//!
//! [`simulate`] builds the world of a [`Scenario`] (`world.rs`: fixed colliders for static
//! obstacles and walls, kinematic bodies for dynamic obstacles, dynamic bodies for robots),
//! then advances it one step (one unit of time) at a time, each split into
//! [`SimOptions::substeps`] physics steps. Before every physics step each robot's
//! [`Controller`] turns its reference [`Trajectory`] into an impulse and every dynamic
//! obstacle is moved to [`coati_model::DynamicObstacle::position_at`]; after it,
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
pub mod drive;
mod error;
mod execution;
mod kit_delay;
mod measure;
mod noise;
mod run;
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
pub use error::SimError;
pub use execution::{Execution, MIN_MAX_STEPS, default_max_steps};
pub use run::PARALLEL_FROM_ROBOTS;

use coati_model::trace::{Observer, Summary};
use coati_model::{Control, NoiseOptions, Plan, Scenario, SimOptions, Trial};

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
