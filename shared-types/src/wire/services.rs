//! Every iceoryx2 service name fonav uses, in one place.
//!
//! Names have the form `fonav/<prefix>/<topic>`. The prefix names one run (or one test), so
//! two runs on one machine never share a service. For complete isolation — node lists, dead-node
//! cleanup and the files in `/dev/shm` too, which a per-name prefix does not separate — pass
//! [`ServicePrefix::iceoryx_config`] to every `NodeBuilder::config` of the run: parallel tests
//! that only differ in service names still collide in `ExceedsMaxSupported*` errors and in each
//! other's cleanup (measured, notes/iceoryx2.md §5.3).
//!
//! A topic that needs a wake-up pairs its publish-subscribe service with an `event()` service of
//! the **same** name (iceoryx2 keeps the two messaging patterns apart), so no separate event
//! names exist here.

use super::WireError;
use iceoryx2::config::Config;
use iceoryx2::prelude::{FileName, SemanticString};
use iceoryx2::service::service_name::ServiceName;

/// A validated run prefix: 1 to [`MAX_LEN`](Self::MAX_LEN) characters from `[A-Za-z0-9_.-]`.
///
/// Validated once so that every name built from it is a valid iceoryx2 service name and a valid
/// file-name prefix, and so that no prefix can smuggle in a `/` and alias another run's topics.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct ServicePrefix(String);

impl ServicePrefix {
    /// Longest prefix accepted; keeps every service name far below iceoryx2's 255-byte limit.
    pub const MAX_LEN: usize = 64;

    /// Checks and wraps `prefix`.
    pub fn new(prefix: &str) -> Result<Self, WireError> {
        let bad = |reason| WireError::BadPrefix {
            prefix: prefix.to_owned(),
            reason,
        };
        if prefix.is_empty() {
            return Err(bad("must not be empty"));
        }
        if prefix.len() > Self::MAX_LEN {
            return Err(bad("longer than 64 characters"));
        }
        let allowed = |c: char| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.');
        if !prefix.chars().all(allowed) {
            return Err(bad(
                "may contain only ASCII letters, digits, '_', '-' and '.'",
            ));
        }
        if prefix.chars().all(|c| c == '.') {
            return Err(bad("must not consist of dots only"));
        }
        Ok(Self(prefix.to_owned()))
    }

    /// The prefix itself.
    pub fn as_str(&self) -> &str {
        &self.0
    }

    /// An iceoryx2 configuration whose `global.prefix` is `fonav_<prefix>_`, so this run's
    /// shared-memory objects, node registry and cleanup are separate from every other run's.
    ///
    /// Built from `Config::default()` rather than the global config so that no
    /// `config/iceoryx2.toml` lying around (cwd, home, /etc) silently changes QoS limits.
    pub fn iceoryx_config(&self) -> Config {
        let mut cfg = Config::default();
        let name = format!("fonav_{}_", self.0);
        // The character set and length checked in `new` are a subset of what FileName accepts.
        cfg.global.prefix =
            FileName::new(name.as_bytes()).expect("validated prefix is a file name");
        cfg
    }

    fn name(&self, topic: &str) -> ServiceName {
        let full = format!("fonav/{}/{topic}", self.0);
        // Prefix ≤ 64 bytes and topics ≤ 40 bytes stay under the 255-byte limit, and the name is
        // never empty nor starts with "iox2://", so this cannot fail.
        ServiceName::new(&full).expect("validated prefix gives a valid service name")
    }
}

impl std::fmt::Display for ServicePrefix {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

/// `fonav/<prefix>/tracks`: [`Tracks`](super::Tracks), world/tracker → predictor and MPCs.
pub fn tracks(prefix: &ServicePrefix) -> ServiceName {
    prefix.name("tracks")
}

/// `fonav/<prefix>/probmaps`: `[f32]` slices with a
/// [`ProbMapStackHeader`](super::ProbMapStackHeader), predictor → grouper.
pub fn probmaps(prefix: &ServicePrefix) -> ServiceName {
    prefix.name("probmaps")
}

/// `fonav/<prefix>/ellipses`: [`EllipseSet`](super::EllipseSet), grouper → every MPC.
pub fn ellipses(prefix: &ServicePrefix) -> ServiceName {
    prefix.name("ellipses")
}

/// `fonav/<prefix>/robot/<id>/state`: [`RobotState`](super::RobotState), world → that MPC.
pub fn robot_state(prefix: &ServicePrefix, robot_id: u32) -> ServiceName {
    prefix.name(&format!("robot/{robot_id}/state"))
}

/// `fonav/<prefix>/robot/<id>/command`: [`CommandMsg`](super::CommandMsg), MPC → world.
pub fn robot_command(prefix: &ServicePrefix, robot_id: u32) -> ServiceName {
    prefix.name(&format!("robot/{robot_id}/command"))
}

/// `fonav/<prefix>/robot/<id>/plan`: [`PlanMsg`](super::PlanMsg), MPC → the other MPCs.
pub fn robot_plan(prefix: &ServicePrefix, robot_id: u32) -> ServiceName {
    prefix.name(&format!("robot/{robot_id}/plan"))
}

/// `fonav/<prefix>/robot/<id>/route`: [`RouteMsg`](super::RouteMsg), a bridge → that MPC.
pub fn robot_route(prefix: &ServicePrefix, robot_id: u32) -> ServiceName {
    prefix.name(&format!("robot/{robot_id}/route"))
}

/// `fonav/<prefix>/heartbeat`: [`Heartbeat`](super::Heartbeat), every process → supervisor
/// (many publishers on one service; the header's source tells them apart).
pub fn heartbeat(prefix: &ServicePrefix) -> ServiceName {
    prefix.name("heartbeat")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_follow_the_scheme() {
        let p = ServicePrefix::new("run-7").unwrap();
        assert_eq!(tracks(&p).as_str(), "fonav/run-7/tracks");
        assert_eq!(probmaps(&p).as_str(), "fonav/run-7/probmaps");
        assert_eq!(ellipses(&p).as_str(), "fonav/run-7/ellipses");
        assert_eq!(heartbeat(&p).as_str(), "fonav/run-7/heartbeat");
        assert_eq!(robot_state(&p, 3).as_str(), "fonav/run-7/robot/3/state");
        assert_eq!(robot_command(&p, 3).as_str(), "fonav/run-7/robot/3/command");
        assert_eq!(robot_plan(&p, 12).as_str(), "fonav/run-7/robot/12/plan");
        assert_eq!(robot_route(&p, 1).as_str(), "fonav/run-7/robot/1/route");
    }

    #[test]
    fn longest_prefix_and_largest_robot_id_fit() {
        let p = ServicePrefix::new(&"x".repeat(ServicePrefix::MAX_LEN)).unwrap();
        let name = robot_command(&p, u32::MAX);
        assert!(name.as_str().len() <= ServiceName::max_len());
        let _ = p.iceoryx_config();
    }

    #[test]
    fn bad_prefixes_are_refused() {
        for bad in ["", "a/b", "run 1", "ü", "..", &"x".repeat(65)] {
            assert!(
                matches!(ServicePrefix::new(bad), Err(WireError::BadPrefix { .. })),
                "{bad:?}"
            );
        }
        assert!(ServicePrefix::new("test_1234.5-a").is_ok());
    }

    #[test]
    fn config_prefix_isolates_the_run() {
        let p = ServicePrefix::new("t42").unwrap();
        assert_eq!(p.iceoryx_config().global.prefix.as_bytes(), b"fonav_t42_");
    }
}
