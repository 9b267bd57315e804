//! fonav's supervisor: starts every service of a run from a launch file ([`LaunchSpec`]),
//! restarts what dies with backoff, kills what hangs, cleans stale iceoryx2 resources, and
//! stops everything on request. `fonav run` and `fonav chaos` drive it through
//! [`Supervisor::poll`].

#![deny(missing_docs)]

mod child;
pub mod launch;
mod stale;
pub mod supervise;
pub mod systemd;

pub use stale::{remove_dead_runs, remove_shm_leftovers, run_files};

pub use launch::{LaunchError, LaunchSpec, ProcessSpec};
pub use supervise::{Event, ProcState, Supervisor};
