//! The episode in progress, tick by tick (`episode.jsonl`): the commands each stepped tick
//! applied and the totals after it. A world that dies mid-episode (its own SIGKILL, or its
//! supervisor's death) leaves it behind; its successor steps the same ticks again with the same
//! commands — the simulation is deterministic — and goes on from the same state, so no part of
//! the episode in progress is lost or replayed from its start.

use crate::error::WorldError;
use crate::totals::WorldTotals;
use fonav_shared_types::{Command, Intervention, Outcome};
use serde::{Deserialize, Serialize};
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

/// The journal's file name in the run directory.
pub const JOURNAL_FILE: &str = "episode.jsonl";

/// One stepped tick, as read back.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct JournalTick {
    /// The episode (0-based, over the run).
    pub episode: u32,
    /// The tick stepped (counted over the run).
    pub tick: u64,
    /// Each robot's command as its base applied it (after the watchdog).
    pub commands: Vec<Command>,
    /// Each robot's reported outcome and safety intervention (`None`: no command arrived).
    pub outcomes: Vec<Option<(Outcome, Intervention)>>,
    /// The run's totals after the tick, settled (watchdog counts, docking indices).
    pub totals: WorldTotals,
}

/// One stepped tick, as written (borrowed from the machine: no copy, no allocation).
#[derive(Debug, Serialize)]
pub struct JournalTickRef<'a> {
    /// See [`JournalTick::episode`].
    pub episode: u32,
    /// See [`JournalTick::tick`].
    pub tick: u64,
    /// See [`JournalTick::commands`].
    pub commands: &'a [Command],
    /// See [`JournalTick::outcomes`].
    pub outcomes: &'a [Option<(Outcome, Intervention)>],
    /// See [`JournalTick::totals`].
    pub totals: &'a WorldTotals,
}

/// The journal file of a run directory: appended once per tick, removed when the episode ends.
pub struct Journal {
    path: PathBuf,
    file: Option<File>,
    line: Vec<u8>,
}

impl Journal {
    /// The journal of `run_dir` (nothing is opened until the first append).
    pub fn new(run_dir: &Path) -> Self {
        Self {
            path: run_dir.join(JOURNAL_FILE),
            file: None,
            line: Vec::with_capacity(1024),
        }
    }

    /// The ticks of episode `episode` a dead world left, in order, each following the one
    /// before; empty when there is no journal or it belongs to another episode. A line cut
    /// short by the death ends the read.
    pub fn load(run_dir: &Path, episode: u32) -> Vec<JournalTick> {
        let Ok(text) = std::fs::read_to_string(run_dir.join(JOURNAL_FILE)) else {
            return Vec::new();
        };
        let mut out: Vec<JournalTick> = Vec::new();
        for line in text.lines() {
            let Ok(t) = serde_json::from_str::<JournalTick>(line) else {
                break;
            };
            let follows = out.last().is_none_or(|last| t.tick == last.tick + 1);
            if t.episode != episode || !follows {
                break;
            }
            out.push(t);
        }
        out
    }

    /// Appends one tick: one `write` of one line, which outlives a SIGKILL of this process.
    pub fn append(&mut self, tick: &JournalTickRef<'_>) -> Result<(), WorldError> {
        self.line.clear();
        serde_json::to_writer(&mut self.line, tick).map_err(|e| WorldError::Io {
            path: self.path.clone(),
            source: e.into(),
        })?;
        self.line.push(b'\n');
        if self.file.is_none() {
            let f = std::fs::OpenOptions::new()
                .create(true)
                .append(true)
                .open(&self.path)
                .map_err(WorldError::io(&self.path))?;
            self.file = Some(f);
        }
        let file = self.file.as_mut().ok_or_else(|| WorldError::Io {
            path: self.path.clone(),
            source: std::io::Error::other("journal not open"),
        })?;
        file.write_all(&self.line)
            .map_err(WorldError::io(&self.path))
    }

    /// The episode ended (its record and the totals are saved): its journal goes.
    pub fn clear(&mut self) -> Result<(), WorldError> {
        self.file = None;
        match std::fs::remove_file(&self.path) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                Err(WorldError::io(&self.path)(e))
            }
            _ => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("fonav-journal-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    fn tick(j: &mut Journal, episode: u32, tick: u64, v: f64) {
        let totals = WorldTotals {
            ticks: tick + 1,
            ..Default::default()
        };
        j.append(&JournalTickRef {
            episode,
            tick,
            commands: &[Command::new(v, -0.25)],
            outcomes: &[Some((Outcome::Solved, Intervention::None))],
            totals: &totals,
        })
        .unwrap();
    }

    #[test]
    fn ticks_read_back_exactly_up_to_a_cut_line_or_a_gap() {
        let dir = scratch("read");
        let mut j = Journal::new(&dir);
        // 0.1 has no exact binary form: it must come back bit for bit.
        for (k, v) in [(7, 0.1), (8, 0.2), (9, 1.0 / 3.0)] {
            tick(&mut j, 2, k, v);
        }
        let back = Journal::load(&dir, 2);
        assert_eq!(back.len(), 3);
        assert_eq!(back[0].tick, 7);
        assert_eq!(back[2].commands[0].v.to_bits(), (1.0f64 / 3.0).to_bits());
        assert_eq!(back[1].totals.ticks, 9);
        assert_eq!(
            back[0].outcomes,
            vec![Some((Outcome::Solved, Intervention::None))]
        );
        // Another episode's journal is not this one's.
        assert!(Journal::load(&dir, 3).is_empty());
        // A death mid-write leaves half a line: the ticks before it are kept.
        let path = dir.join(JOURNAL_FILE);
        let mut f = std::fs::OpenOptions::new()
            .append(true)
            .open(&path)
            .unwrap();
        f.write_all(b"{\"episode\":2,\"tick\":10,\"comm").unwrap();
        assert_eq!(Journal::load(&dir, 2).len(), 3);
        // A gap (tick 12 after 9) ends the read too.
        j.clear().unwrap();
        for k in [4, 5, 12] {
            tick(&mut j, 0, k, 0.5);
        }
        assert_eq!(Journal::load(&dir, 0).len(), 2);
        j.clear().unwrap();
        assert!(!path.exists());
        assert!(Journal::load(&dir, 0).is_empty());
        j.clear().unwrap();
        let _ = std::fs::remove_dir_all(&dir);
    }
}
