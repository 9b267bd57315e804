//! fonav's supervisor: starts every service of a run from a launch file ([`LaunchSpec`]),
//! restarts what dies with backoff, kills what hangs, cleans stale iceoryx2 resources, and
//! stops everything on request. `fonav run` and `fonav chaos` drive it through
//! [`Supervisor::poll`].

#![warn(missing_docs)]

pub mod launch;
pub mod supervise;

pub use launch::{LaunchError, LaunchSpec, ProcessSpec};
pub use supervise::{Event, ProcState, Supervisor};

/// Removes the shared-memory objects a run's prefix leaves in `/dev/shm` (iceoryx2 keeps one
/// per prefix even after a clean shutdown) and returns how many were left besides that one.
pub fn remove_shm_leftovers(prefix: &str) -> usize {
    let start = format!("fonav_{prefix}_");
    let mut others = 0;
    for entry in std::fs::read_dir("/dev/shm")
        .into_iter()
        .flatten()
        .flatten()
    {
        let name = entry.file_name().to_string_lossy().into_owned();
        if name.starts_with(&start) {
            if !name.ends_with("global_mgmt") {
                others += 1;
            }
            let _ = std::fs::remove_file(entry.path());
        }
    }
    others
}
