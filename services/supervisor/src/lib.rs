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

pub use stale::remove_dead_runs;

pub use launch::{LaunchError, LaunchSpec, ProcessSpec};
pub use supervise::{Event, ProcState, Supervisor};

/// Removes what a run's prefix leaves in `/dev/shm` and `/tmp/iceoryx2/{nodes,services}`
/// (iceoryx2 keeps one `global_mgmt` object per prefix even after a clean shutdown, by design)
/// and returns how many files were left besides that one: after a run whose processes all
/// exited or were cleaned up, 0.
pub fn remove_shm_leftovers(prefix: &str) -> usize {
    let start = format!("fonav_{prefix}_");
    let mut others = 0;
    for dir in ["/dev/shm", "/tmp/iceoryx2/nodes", "/tmp/iceoryx2/services"] {
        for entry in std::fs::read_dir(dir).into_iter().flatten().flatten() {
            let name = entry.file_name().to_string_lossy().into_owned();
            if name.contains(&start) {
                if !name.ends_with("global_mgmt") {
                    others += 1;
                }
                let path = entry.path();
                let _ = if path.is_dir() {
                    std::fs::remove_dir_all(&path)
                } else {
                    std::fs::remove_file(&path)
                };
            }
        }
    }
    others
}
