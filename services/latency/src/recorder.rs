//! The recorder: a cheap, never-blocking `record` on the hot path and a writer thread that owns
//! the histograms and the log file.

use crate::{DEFAULT_CAPACITY, DEFAULT_FLUSH_INTERVAL, LOG_EXTENSION, LatencyError, check_name};
use crossbeam_channel::{Sender, TrySendError};
use std::io::{self, LineWriter};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

mod writer;

use writer::{Writer, new_histogram, open_for_append};

/// A stage of one recorder, from [`LatencyRecorder::stage_id`]; stages are numbered in the
/// order they were declared.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct StageId(u32);

/// One declared stage.
#[derive(Debug, Clone)]
struct Stage {
    name: String,
    budget_ms: f64,
}

/// Declares the stages of a [`LatencyRecorder`]; start with [`LatencyRecorder::builder`].
#[derive(Debug, Clone)]
pub struct LatencyRecorderBuilder {
    stages: Vec<Stage>,
    capacity: usize,
    flush_interval: Duration,
    paused: bool,
}

/// What a thread sends to the writer thread.
enum Msg {
    /// One value of one stage.
    Sample { stage: u32, nanos: u64 },
    /// Write the current interval now and answer when it is written.
    Flush(Sender<Result<(), String>>),
}

/// Records per-stage latencies of one process into `<dir>/<process>.hlog` without ever blocking
/// the caller. Finish it with [`finish`](Self::finish) to learn about write errors; dropping it
/// also writes the last interval (and only logs an error).
#[derive(Debug)]
pub struct LatencyRecorder {
    /// `None` once finished: dropping the sender is what tells the thread to stop.
    tx: Option<Sender<Msg>>,
    /// Values dropped per stage because the channel was full (or the thread gone).
    drops: Arc<[AtomicU64]>,
    stages: Vec<Stage>,
    /// Held while paused; dropping it lets the writer thread start draining.
    gate: Option<Sender<()>>,
    thread: Option<JoinHandle<Result<(), LatencyError>>>,
    path: PathBuf,
    process: String,
}

/// What [`LatencyRecorder::finish`] reports.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Finished {
    /// The log that was written.
    pub path: PathBuf,
    /// Values dropped because the channel was full, over all stages.
    pub dropped: u64,
}

impl LatencyRecorder {
    /// Starts declaring stages: `LatencyRecorder::builder().stage("solve", 20.0).spawn(dir,
    /// "mpc")`.
    pub fn builder() -> LatencyRecorderBuilder {
        LatencyRecorderBuilder {
            stages: Vec::new(),
            capacity: DEFAULT_CAPACITY,
            flush_interval: DEFAULT_FLUSH_INTERVAL,
            paused: false,
        }
    }

    /// The id of a declared stage, to look up once at start-up and pass to `record`.
    pub fn stage_id(&self, name: &str) -> Option<StageId> {
        let i = self.stages.iter().position(|s| s.name == name)?;
        Some(StageId(i as u32))
    }

    /// Records one value in nanoseconds. Never blocks and never allocates: when the channel is
    /// full the value is counted as dropped (see [`dropped`](Self::dropped)).
    #[inline]
    pub fn record(&self, stage: StageId, nanos: u64) {
        let sent = match &self.tx {
            Some(tx) => match tx.try_send(Msg::Sample {
                stage: stage.0,
                nanos,
            }) {
                Ok(()) => true,
                Err(TrySendError::Full(_) | TrySendError::Disconnected(_)) => false,
            },
            None => false,
        };
        if !sent && let Some(d) = self.drops.get(stage.0 as usize) {
            d.fetch_add(1, Ordering::Relaxed);
        }
    }

    /// Records a [`Duration`] (saturating at `u64::MAX` ns, which is clamped to 10 s anyway).
    #[inline]
    pub fn record_duration(&self, stage: StageId, d: Duration) {
        self.record(stage, u64::try_from(d.as_nanos()).unwrap_or(u64::MAX));
    }

    /// Records the time since `start`.
    #[inline]
    pub fn record_since(&self, stage: StageId, start: Instant) {
        self.record_duration(stage, start.elapsed());
    }

    /// Records `nanos` at `stage` when it is declared ([`stage_id`](Self::stage_id) found it);
    /// `None` records nothing, so a service can hold its stage ids as looked up.
    #[inline]
    pub fn record_opt(&self, stage: Option<StageId>, nanos: u64) {
        if let Some(id) = stage {
            self.record(id, nanos);
        }
    }

    /// [`record_since`](Self::record_since) for a looked-up stage, as [`record_opt`](Self::record_opt).
    #[inline]
    pub fn record_since_opt(&self, stage: Option<StageId>, start: Instant) {
        if let Some(id) = stage {
            self.record_since(id, start);
        }
    }

    /// Values dropped so far because the channel was full, over all stages.
    pub fn dropped(&self) -> u64 {
        self.drops.iter().map(|d| d.load(Ordering::Relaxed)).sum()
    }

    /// Values dropped so far for one stage.
    pub fn dropped_of(&self, stage: StageId) -> u64 {
        self.drops
            .get(stage.0 as usize)
            .map_or(0, |d| d.load(Ordering::Relaxed))
    }

    /// The log this recorder writes.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Lets a recorder built with [`LatencyRecorderBuilder::paused`] start draining. Idempotent.
    pub fn resume(&mut self) {
        self.gate = None;
    }

    /// Writes the current interval now and waits until it is in the file. Blocks: for an
    /// orderly checkpoint, never for the hot path. Resumes a paused recorder first.
    pub fn flush(&mut self) -> Result<(), LatencyError> {
        self.resume();
        let (ack_tx, ack_rx) = crossbeam_channel::bounded(1);
        let gone = || LatencyError::WriterPanicked(self.process.clone());
        let tx = self.tx.as_ref().ok_or_else(gone)?;
        tx.send(Msg::Flush(ack_tx)).map_err(|_| gone())?;
        match ack_rx.recv() {
            Ok(Ok(())) => Ok(()),
            Ok(Err(what)) => Err(LatencyError::Io {
                action: "writing",
                path: self.path.clone(),
                source: io::Error::other(what),
            }),
            Err(_) => Err(gone()),
        }
    }

    /// Drains what is queued, writes the last interval, closes the log and reports drops, or
    /// the first write error of the writer thread.
    pub fn finish(mut self) -> Result<Finished, LatencyError> {
        self.shut_down()
    }

    fn shut_down(&mut self) -> Result<Finished, LatencyError> {
        self.gate = None;
        // The only sender: dropping it ends the thread's loop once the queue is empty.
        self.tx = None;
        let result = match self.thread.take() {
            Some(t) => t
                .join()
                .unwrap_or_else(|_| Err(LatencyError::WriterPanicked(self.process.clone()))),
            None => Ok(()),
        };
        result.map(|()| Finished {
            path: self.path.clone(),
            dropped: self.dropped(),
        })
    }
}

impl Drop for LatencyRecorder {
    fn drop(&mut self) {
        if self.thread.is_some()
            && let Err(e) = self.shut_down()
        {
            tracing::warn!("latency log of {}: {e}", self.process);
        }
    }
}

impl LatencyRecorderBuilder {
    /// Declares a stage and its budget in milliseconds (checked when spawning).
    pub fn stage(mut self, name: &str, budget_ms: f64) -> Self {
        self.stages.push(Stage {
            name: name.to_string(),
            budget_ms,
        });
        self
    }

    /// Values the channel holds before `record` drops ([`DEFAULT_CAPACITY`]); at least 1.
    pub fn capacity(mut self, capacity: usize) -> Self {
        self.capacity = capacity.max(1);
        self
    }

    /// How often the interval histograms are appended ([`DEFAULT_FLUSH_INTERVAL`]); this is
    /// what a SIGKILL can lose at most.
    pub fn flush_interval(mut self, interval: Duration) -> Self {
        self.flush_interval = interval.max(Duration::from_millis(1));
        self
    }

    /// Starts the writer thread paused: it drains nothing until [`LatencyRecorder::resume`]
    /// (or `flush` / `finish`), so tests can fill the channel deterministically.
    pub fn paused(mut self) -> Self {
        self.paused = true;
        self
    }

    /// Checks the stages, opens `<dir>/<process>.hlog` for appending (creating `dir`), writes
    /// the header and starts the writer thread.
    pub fn spawn(
        self,
        dir: impl AsRef<Path>,
        process: &str,
    ) -> Result<LatencyRecorder, LatencyError> {
        check_name("process", process)?;
        if self.stages.is_empty() {
            return Err(LatencyError::NoStages);
        }
        for (i, s) in self.stages.iter().enumerate() {
            check_name("stage", &s.name)?;
            if !(s.budget_ms.is_finite() && s.budget_ms > 0.0) {
                return Err(LatencyError::InvalidBudget {
                    stage: s.name.clone(),
                    budget_ms: s.budget_ms,
                });
            }
            if self.stages[..i].iter().any(|t| t.name == s.name) {
                return Err(LatencyError::DuplicateStage(s.name.clone()));
            }
        }
        let dir = dir.as_ref();
        let io_err = |action, path: &Path| {
            let path = path.to_path_buf();
            move |source| LatencyError::Io {
                action,
                path,
                source,
            }
        };
        std::fs::create_dir_all(dir).map_err(io_err("creating", dir))?;
        let path = dir.join(format!("{process}.{LOG_EXTENSION}"));
        let file = open_for_append(&path).map_err(io_err("opening", &path))?;

        let (tx, rx) = crossbeam_channel::bounded(self.capacity);
        let (gate, gate_rx) = crossbeam_channel::bounded::<()>(0);
        let drops: Arc<[AtomicU64]> = self.stages.iter().map(|_| AtomicU64::new(0)).collect();
        let writer = Writer {
            file: LineWriter::with_capacity(64 * 1024, file),
            path: path.clone(),
            process: process.to_string(),
            histograms: self.stages.iter().map(|_| new_histogram()).collect(),
            written_drops: vec![0; self.stages.len()],
            drops: Arc::clone(&drops),
            stages: self.stages.clone(),
            error: None,
        };
        let interval = self.flush_interval;
        let gate_rx = self.paused.then_some(gate_rx);
        let thread = std::thread::Builder::new()
            .name(format!("latency-{process}"))
            .spawn(move || writer.run(rx, gate_rx, interval))
            .map_err(io_err("starting the writer thread for", &path))?;
        Ok(LatencyRecorder {
            tx: Some(tx),
            drops,
            stages: self.stages,
            gate: self.paused.then_some(gate),
            thread: Some(thread),
            path,
            process: process.to_string(),
        })
    }
}
