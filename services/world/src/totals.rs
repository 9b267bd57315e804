//! The run's totals (`world.json`): saved after every episode so that a restarted world can
//! resume where its predecessor left off.

use crate::error::WorldError;
use crate::watchdog::WatchdogCounts;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Totals of a world run (`world.json`).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct WorldTotals {
    /// Episodes completed.
    pub episodes: u32,
    /// Ticks stepped, all episodes.
    pub ticks: u64,
    /// Robot-ticks for which no command of that tick had arrived in time.
    pub missed_commands: u64,
    /// Of those, robot-ticks whose base held its last command (younger than the timeout).
    pub held_commands: u64,
    /// Times a base started braking because its command timed out.
    pub brake_events: u64,
    /// Robot-ticks spent braking on a timeout.
    pub braked_ticks: u64,
    /// Robot-ticks whose command was planned with some people on the constant-velocity
    /// fallback (their prediction stale or missing).
    pub degraded_ticks: u64,
    /// Stand-ins planned around, summed over robot-ticks: another robot's plan that stopped
    /// coming (a link cut between hosts, a lost plan) replaced by its shifted or
    /// constant-velocity stand-in.
    #[serde(default)]
    pub fleet_stand_ins: u64,
    /// Robot-ticks whose command the safety filter replaced.
    #[serde(default)]
    pub safety_ticks: u64,
    /// Commands that arrived after their tick was stepped.
    pub late_commands: u64,
    /// True when lockstep.
    pub lockstep: bool,
    /// Times a restarted world took this run over from the totals an earlier one saved at the
    /// end of an episode, and from the journal of the episode it left (fault injection).
    #[serde(default)]
    pub resumed: u32,
    /// Each robot's docking index on its reference path as its MPC last reported it, in the
    /// last episode stepped (what the base hands a restarted MPC).
    #[serde(default)]
    pub docking: Vec<u32>,
}

impl WorldTotals {
    /// The totals a world restarted in `run_dir` resumes from (the last episode it finished),
    /// or fresh ones.
    pub fn resume_or_new(run_dir: &Path, lockstep: bool) -> Self {
        let saved = std::fs::read_to_string(run_dir.join("world.json"))
            .ok()
            .and_then(|t| serde_json::from_str::<Self>(&t).ok());
        match saved {
            Some(mut t) => {
                t.resumed += 1;
                tracing::warn!(
                    "a previous world of this run died after {} finished episodes ({} ticks): resuming",
                    t.episodes,
                    t.ticks
                );
                t
            }
            None => Self {
                lockstep,
                ..Default::default()
            },
        }
    }

    /// Writes `world.json` (after every episode, so that a restarted world can resume).
    pub fn save(&self, run_dir: &Path) -> Result<(), WorldError> {
        let path = run_dir.join("world.json");
        let text = serde_json::to_string_pretty(self).unwrap_or_default();
        std::fs::write(&path, text).map_err(WorldError::io(&path))
    }

    /// The watchdog counts these totals hold (what earlier worlds of this run counted).
    pub(crate) fn watchdog_counts(&self) -> WatchdogCounts {
        WatchdogCounts {
            held: self.held_commands,
            brake_events: self.brake_events,
            braked: self.braked_ticks,
        }
    }

    /// Books what this world's watchdog counted on top of what `earlier` worlds of this run
    /// did (a watchdog counts from zero), and the bases' docking indices.
    pub(crate) fn settle(&mut self, earlier: WatchdogCounts, now: WatchdogCounts, docking: &[u32]) {
        self.held_commands = earlier.held + now.held;
        self.brake_events = earlier.brake_events + now.brake_events;
        self.braked_ticks = earlier.braked + now.braked;
        self.docking.clear();
        self.docking.extend_from_slice(docking);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fresh directory under the system's temp dir, removed by the caller.
    fn scratch(name: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("fonav-world-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn a_saved_run_resumes_with_its_counts_and_one_more_restart() {
        let dir = scratch("resume");
        assert_eq!(
            WorldTotals::resume_or_new(&dir, true),
            WorldTotals {
                lockstep: true,
                ..Default::default()
            }
        );
        let saved = WorldTotals {
            episodes: 2,
            ticks: 412,
            missed_commands: 9,
            held_commands: 6,
            lockstep: false,
            docking: vec![17, 3],
            ..Default::default()
        };
        saved.save(&dir).unwrap();
        // The flag passed is ignored for a resumed run: the saved one is kept.
        let resumed = WorldTotals::resume_or_new(&dir, true);
        assert_eq!(
            resumed,
            WorldTotals {
                resumed: 1,
                ..saved
            }
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_world_json_that_cannot_be_written_is_an_io_error_exiting_1() {
        let dir = scratch("unwritable").join("missing");
        let e = WorldTotals::default().save(&dir).unwrap_err();
        assert!(matches!(&e, WorldError::Io { path, .. } if path == &dir.join("world.json")));
        assert_eq!(e.exit_code(), 1);
    }

    #[test]
    fn settling_adds_this_worlds_watchdog_counts_to_the_earlier_ones() {
        let mut t = WorldTotals {
            held_commands: 100,
            docking: vec![9, 9, 9],
            ..Default::default()
        };
        let earlier = WatchdogCounts {
            held: 3,
            brake_events: 1,
            braked: 4,
        };
        let now = WatchdogCounts {
            held: 2,
            brake_events: 2,
            braked: 5,
        };
        t.settle(earlier, now, &[4, 0]);
        assert_eq!((t.held_commands, t.brake_events, t.braked_ticks), (5, 3, 9));
        assert_eq!(t.docking, vec![4, 0]);
        // Settling twice gives the same totals (the loop settles after every episode and at
        // the end).
        t.settle(earlier, now, &[4, 0]);
        assert_eq!(
            t.watchdog_counts(),
            WatchdogCounts {
                held: 5,
                brake_events: 3,
                braked: 9
            }
        );
    }
}
