//! Per-stage latency for fonav's processes, measured rather than assumed (architecture
//! principle 5).
//!
//! Each process builds one [`LatencyRecorder`] with the stages it times and their budgets, and
//! calls [`LatencyRecorder::record`] on its hot path. `record` is a `try_send` into a bounded
//! channel: it never blocks a tick, and when the channel is full the value is counted as
//! dropped instead. A dedicated thread keeps one HdrHistogram per stage and appends them, once per
//! flush interval, to `<run dir>/<process>.hlog`; [`read_run`] reads a run directory back.
//!
//! # The log (`<process>.hlog`)
//!
//! HdrHistogram's standard interval-log format (readable by the Java `HistogramLogProcessor`):
//! - **Unit: nanoseconds**, 3 significant digits (values are exact to 0.1 %), trackable range
//!   1 ns ..= 10 s ([`HIGHEST_TRACKABLE_NS`]); longer values are clamped to 10 s, which is still
//!   over every budget. Nanoseconds because the tightest budget (the shared-memory hop, p99
//!   ≤ 50 µs) lives at microsecond scale, where whole microseconds would blur it, and because
//!   `record` takes what `Instant::elapsed().as_nanos()` gives without a division on the hot path.
//!   The Java processor's default output unit ratio (10⁶) turns these into milliseconds.
//! - One **tag per stage** (`Tag=<stage>,…`); one line per stage and interval, V2 + deflate
//!   compressed, base64. Intervals in which a stage recorded nothing are not written.
//! - Interval timestamps are seconds since `#[BaseTime: …]` (the recorder's start); the
//!   interval-max column is in milliseconds (`#[MaxValueDivisor: 1000000.000]`).
//! - fonav's own header comments, which other readers skip:
//!   `#fonav-latency v1 process=<name> unit=ns`, then one `#fonav-stage name=<stage>
//!   budget_ms=<ms>` per stage; at each flush where drops grew, `#fonav-dropped name=<stage>
//!   total=<n>` (cumulative since that header).
//! - **Flushing**: every [`DEFAULT_FLUSH_INTERVAL`] (configurable), on [`LatencyRecorder::flush`]
//!   and on [`LatencyRecorder::finish`] / drop. The file is line-buffered, so each line goes to
//!   the kernel as soon as it is complete and a process killed by SIGKILL loses at most its
//!   current interval (no fsync: this survives a crash of the process, not of the machine). A
//!   torn last line is cut off when the log is next opened and ignored by [`read_run`].
//! - A restarted process **appends** a new header section instead of wiping the dead
//!   instance's intervals; [`read_run`] merges all sections of a file.

#![deny(missing_docs)]

mod read;
mod recorder;

pub use read::{StageSummary, read_run};
pub use recorder::{Finished, LatencyRecorder, LatencyRecorderBuilder, StageId};

use std::path::PathBuf;
use std::time::Duration;

/// Largest value a stage histogram tracks, in nanoseconds (10 s); larger values are clamped.
pub const HIGHEST_TRACKABLE_NS: u64 = 10_000_000_000;

/// Significant decimal digits every histogram keeps (relative error ≤ 0.1 %).
pub const SIGNIFICANT_DIGITS: u8 = 3;

/// How often the recorder thread appends its interval histograms unless told otherwise.
pub const DEFAULT_FLUSH_INTERVAL: Duration = Duration::from_secs(1);

/// Values the channel holds before `record` starts dropping. At 5 ticks/s and a few dozen
/// values per tick this covers several seconds of a writer thread that is not scheduled.
pub const DEFAULT_CAPACITY: usize = 4096;

/// File extension of a latency log in a run directory.
pub const LOG_EXTENSION: &str = "hlog";

/// Nanoseconds per millisecond: budgets are given in ms, histograms hold ns.
const NS_PER_MS: f64 = 1e6;

/// What went wrong declaring, writing or reading latency logs.
#[derive(Debug, thiserror::Error)]
pub enum LatencyError {
    /// A process or stage name that cannot be a file name, an interval-log tag and a report key.
    #[error("invalid {what} name {name:?}: use 1-64 letters, digits, '_', '-' or '.'")]
    InvalidName {
        /// "process" or "stage".
        what: &'static str,
        /// The name given.
        name: String,
    },
    /// A budget that is not a positive, finite number of milliseconds.
    #[error("stage {stage:?}: budget {budget_ms} ms is not a positive finite number")]
    InvalidBudget {
        /// The stage.
        stage: String,
        /// The budget given.
        budget_ms: f64,
    },
    /// The same stage declared twice on one recorder.
    #[error("stage {0:?} is declared twice")]
    DuplicateStage(String),
    /// A recorder without stages (nothing could ever be recorded).
    #[error("a latency recorder needs at least one stage")]
    NoStages,
    /// Creating, writing or reading a file failed.
    #[error("{action} {}: {source}", path.display())]
    Io {
        /// What was being done ("writing", "reading", …).
        action: &'static str,
        /// The file or directory.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// A latency log that does not parse.
    #[error("{}, line {line}: {what}", path.display())]
    Parse {
        /// The log.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What is wrong with it.
        what: String,
    },
    /// The writer thread panicked, so the last interval may be missing.
    #[error("the latency writer thread of process {0:?} panicked")]
    WriterPanicked(String),
}

/// Checks a process or stage name: it becomes a file name, an interval-log tag (no ',' or
/// spaces), a `key=value` token in the header and half of a `process/stage` report key.
fn check_name(what: &'static str, name: &str) -> Result<(), LatencyError> {
    let ok = (1..=64).contains(&name.len())
        && name
            .bytes()
            .all(|b| b.is_ascii_alphanumeric() || matches!(b, b'_' | b'-' | b'.'))
        && !name.starts_with('.');
    if ok {
        Ok(())
    } else {
        Err(LatencyError::InvalidName {
            what,
            name: name.to_string(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_that_fit_a_tag_and_a_file_pass_others_are_named_in_the_error() {
        for ok in ["inference_per_person", "mpc-solve", "hop.v2", "A1"] {
            check_name("stage", ok).unwrap();
        }
        for bad in ["", "a b", "a,b", "a/b", "a=b", ".hidden", &"x".repeat(65)] {
            let e = check_name("stage", bad).unwrap_err().to_string();
            assert!(e.contains(&format!("{bad:?}")), "{e}");
        }
    }
}
