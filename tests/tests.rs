//! Integration tests of the `coati` binary: one test binary (every extra one costs a link
//! of the whole dependency tree), one module per area.

mod architecture;
mod cli;
mod common;
mod degenerate;
mod determinism;
mod docs;
mod drive;
mod faults;
mod lorr;
mod mapf;
mod physical;
mod physics_reports;
mod record;
mod regress;
mod robust;
mod signals;
