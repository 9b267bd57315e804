//! fonav's supervisor: starts every service of a run from a launch file ([`LaunchSpec`]),
//! restarts what dies with backoff, kills what hangs, cleans stale iceoryx2 resources, and
//! stops everything on request. `fonav run` and `fonav chaos` drive it through
//! [`Supervisor::poll`]; as a process of its own it runs [`serve()`].

#![deny(missing_docs)]

mod child;
pub mod launch;
mod proc;
pub mod serve;
mod stale;
pub mod supervise;
pub mod systemd;

pub use child::die_with_parent;
pub use stale::{remove_dead_runs, remove_shm_leftovers, run_files};

pub use launch::{DEFAULT_RT_PRIORITY, LaunchError, LaunchSpec, ProcessSpec};
pub use serve::{EVENT_LOG, serve};
pub use supervise::{Event, ProcState, Supervisor};
