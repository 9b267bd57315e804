//! What runs whose processes all died (a SIGKILLed supervisor, a power cut) left in `/dev/shm`
//! and `/tmp/iceoryx2`: found by prefix in the file names, removed only once iceoryx2 lists a
//! dead node and no live one under that prefix (a run still starting has neither).

use crate::remove_shm_leftovers;
use fonav_ipc::ports::Ipc;
use fonav_shared_types::wire::ServicePrefix;
use iceoryx2::node::NodeState;
use iceoryx2::prelude::*;
use std::collections::BTreeSet;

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

/// Every run prefix with files in `/dev/shm`, `/tmp/iceoryx2/services` or a node directory.
fn prefixes_on_disk() -> BTreeSet<String> {
    let mut dirs = vec![
        std::path::PathBuf::from("/dev/shm"),
        std::path::PathBuf::from("/tmp/iceoryx2/services"),
    ];
    dirs.extend(
        std::fs::read_dir("/tmp/iceoryx2/nodes")
            .into_iter()
            .flatten()
            .flatten()
            .map(|e| e.path()),
    );
    let mut out = BTreeSet::new();
    for dir in dirs {
        for e in std::fs::read_dir(dir).into_iter().flatten().flatten() {
            if let Some(p) = prefix_of(&e.file_name().to_string_lossy()) {
                out.insert(p.to_string());
            }
        }
    }
    out
}

/// Removes the resources of every run other than `own` whose nodes are all dead; returns each
/// such prefix with the number of files removed besides its iceoryx2 management object.
pub fn remove_dead_runs(own: &str) -> Vec<(String, usize)> {
    let mut removed = Vec::new();
    for prefix in prefixes_on_disk() {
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
        if alive > 0 || dead.is_empty() {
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
