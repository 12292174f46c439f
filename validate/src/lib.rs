//! coati's validation stage: verdicts and reports on executed plans, and the nightly
//! regression that compares a suite of runs with committed baselines.
//!
//! - [`report::Report`] (`coati-report/1`) is built from a scenario, a plan and the
//!   simulator's [`coati_model::Summary`].
//! - [`suite`] reads the suite file and shards it; [`regress`] compares reports with
//!   baselines ([`finding`]: what a comparison finds), merges shard results and writes
//!   JUnit XML.
//! - [`summary`] writes a run's Markdown summary; [`history`] keeps the nightly trend
//!   (`coati-history/1`): one line per night and run, read back as each run's series.
//! - [`lorr`] sets the verdict of a League of Robot Runners output beside physics'.
//! - [`stats`] summarises many runs of one planner (`coati compare`).
//! - [`robust`] summarises many noisy trials of one plan (`coati robust`, `coati-robust/1`).
//!
//! Data flows one way: `(&Scenario, &Plan, &Summary) -> Report`. This crate never calls
//! rapier: it reads what the simulator produced. It knows nothing of files on disk, and never reads a clock.

pub mod finding;
pub mod history;
pub mod lorr;
pub mod mapf;
pub mod regress;
pub mod report;
pub mod robust;
pub mod stats;
pub mod suite;
pub mod summary;

pub use report::{Report, Verdict};
