//! What runs whose processes all died (a SIGKILLed supervisor, a power cut) left in `/dev/shm`
//! and `/tmp/iceoryx2`: found by prefix in the file names, removed once iceoryx2 lists no live
//! node under that prefix and either a dead one or none at all for [`QUIET`] (a run that is
//! starting creates its node within milliseconds of its first file).

use fonav_ipc::ports::Ipc;
use fonav_shared_types::wire::ServicePrefix;
use iceoryx2::node::NodeState;
use iceoryx2::prelude::*;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::{Duration, SystemTime};

/// A prefix without any node whose newest file is older than this belongs to no live run.
pub const QUIET: Duration = Duration::from_secs(5);

/// The run prefix in an iceoryx2 file name `fonav_<prefix>_<40 hex digits>…`.
fn prefix_of(name: &str) -> Option<&str> {
    let rest = name.strip_prefix("fonav_")?;
    let mut at = 0;
    for part in rest.split('_') {
        if part.len() >= 40 && part[..40].bytes().all(|b| b.is_ascii_hexdigit()) {
            return (at > 0).then(|| &rest[..at - 1]);
        }
        at += part.len() + 1;
    }
    None
}

/// Where iceoryx2 keeps a run's files: `/dev/shm`, `/tmp/iceoryx2/services` and every node's
/// directory under `/tmp/iceoryx2/nodes`.
fn run_dirs() -> Vec<PathBuf> {
    let mut dirs = vec![
        PathBuf::from("/dev/shm"),
        PathBuf::from("/tmp/iceoryx2/services"),
    ];
    dirs.extend(
        std::fs::read_dir("/tmp/iceoryx2/nodes")
            .into_iter()
            .flatten()
            .flatten()
            .map(|e| e.path()),
    );
    dirs
}

/// Every file (or directory) in [`run_dirs`] whose name starts with `fonav_` and passes `keep`.
fn entries(mut keep: impl FnMut(&str) -> bool) -> Vec<std::fs::DirEntry> {
    run_dirs()
        .into_iter()
        .flat_map(|d| std::fs::read_dir(d).into_iter().flatten().flatten())
        .filter(|e| {
            let name = e.file_name();
            let name = name.to_string_lossy();
            name.starts_with("fonav_") && keep(&name)
        })
        .collect()
}

/// The files run `prefix` has in `/dev/shm` and `/tmp/iceoryx2`.
pub fn run_files(prefix: &str) -> Vec<PathBuf> {
    // `run1` must not take `run1_0`'s files; a name without a hash is matched by its start.
    let start = format!("fonav_{prefix}_");
    entries(|name| name.starts_with(&start) && prefix_of(name).is_none_or(|p| p == prefix))
        .into_iter()
        .map(|e| e.path())
        .collect()
}

/// Removes what run `prefix` left in `/dev/shm` and `/tmp/iceoryx2` (iceoryx2 keeps one
/// `global_mgmt` object per prefix even after a clean shutdown, by design) and returns how many
/// files were left besides that one: after a run whose processes all exited or were cleaned
/// up, 0.
pub fn remove_shm_leftovers(prefix: &str) -> usize {
    let mut others = 0;
    for path in run_files(prefix) {
        if !path.to_string_lossy().ends_with("global_mgmt") {
            others += 1;
        }
        let _ = if path.is_dir() {
            std::fs::remove_dir_all(&path)
        } else {
            std::fs::remove_file(&path)
        };
    }
    others
}

/// Every run prefix with files in [`run_dirs`], with the time its newest file was modified.
fn prefixes_on_disk() -> BTreeMap<String, SystemTime> {
    let mut out = BTreeMap::new();
    for e in entries(|name| prefix_of(name).is_some()) {
        let name = e.file_name();
        let Some(p) = prefix_of(&name.to_string_lossy()).map(str::to_string) else {
            continue;
        };
        let modified = e
            .metadata()
            .and_then(|m| m.modified())
            .unwrap_or_else(|_| SystemTime::now());
        let newest = out.entry(p).or_insert(modified);
        *newest = (*newest).max(modified);
    }
    out
}

/// Removes the resources of every run other than `own` whose nodes are all dead; returns each
/// such prefix with the number of files removed besides its iceoryx2 management object.
pub fn remove_dead_runs(own: &str) -> Vec<(String, usize)> {
    let mut removed = Vec::new();
    for (prefix, newest) in prefixes_on_disk() {
        let Ok(p) = ServicePrefix::new(&prefix) else {
            continue;
        };
        if prefix == own {
            continue;
        }
        let (mut alive, mut dead) = (0usize, Vec::new());
        let _ = Node::<Ipc>::list(&p.iceoryx_config(), |state| {
            match state {
                NodeState::Dead(v) => dead.push(v),
                NodeState::Alive(_) => alive += 1,
                _ => {}
            }
            CallbackProgression::Continue
        });
        let quiet = newest.elapsed().is_ok_and(|age| age > QUIET);
        if alive > 0 || (dead.is_empty() && !quiet) {
            continue;
        }
        for v in dead {
            let _ = v.try_remove_stale_resources();
        }
        removed.push((prefix.clone(), remove_shm_leftovers(&prefix)));
    }
    removed
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_prefix_is_what_comes_before_the_first_hash() {
        let hash = "9204dd183d1c4d8e1ff592a30766ffa6765aa8b5";
        assert_eq!(
            prefix_of(&format!("fonav_run30203_0_{hash}_node.0_10_0.global")),
            Some("run30203_0")
        );
        assert_eq!(
            prefix_of(&format!("fonav_pdeath1575_{hash}.service_tag")),
            Some("pdeath1575")
        );
        assert_eq!(prefix_of(&format!("fonav_{hash}")), None);
        assert_eq!(prefix_of("other_run_x"), None);
    }
}
