//! What both transports share: the stamp in the payload, pacing, the latency recorder and the
//! publisher child process.

use crate::{BoxResult, Transport};
use fonav_shared_types::wire;
use hdrhistogram::Histogram;
use serde::Serialize;
use std::io::Read;
use std::process::{Child, ChildStdin, Stdio};
use std::time::{Duration, Instant};

/// Give up on a run when no message arrived for this long (a crashed or stalled publisher).
pub const IDLE_TIMEOUT: Duration = Duration::from_secs(10);

/// One (transport, size) run as both processes see it.
#[derive(Debug, Clone, Copy)]
pub struct Job {
    /// Transport and wait mode.
    pub transport: Transport,
    /// Payload bytes (≥ 16).
    pub size: usize,
    /// Untimed messages sent first.
    pub warmup: usize,
    /// Timed messages after the warm-up.
    pub iterations: usize,
    /// Pause between two sends.
    pub period: Duration,
}

impl Job {
    /// Messages the publisher sends.
    pub fn total(&self) -> usize {
        self.warmup + self.iterations
    }
}

/// Writes the sequence number into bytes 0..8 and the last byte, and, last of all, the publish
/// stamp into 8..16.
pub fn write_stamp(payload: &mut [u8], seq: u64) {
    let last = payload.len() - 1;
    payload[last] = seq as u8;
    payload[0..8].copy_from_slice(&seq.to_le_bytes());
    // Stamped last, right before the hand-over: the fill is not part of the hop.
    payload[8..16].copy_from_slice(&wire::monotonic_ns().to_le_bytes());
}

/// (sequence number, publish stamp) of a payload.
fn read_stamp(payload: &[u8]) -> (u64, u64) {
    let word = |r: std::ops::Range<usize>| {
        let mut b = [0u8; 8];
        b.copy_from_slice(&payload[r]);
        u64::from_le_bytes(b)
    };
    (word(0..8), word(8..16))
}

/// Sends `job.total()` messages at `job.period`, absolute-time paced (so the send time does not
/// make the schedule drift); `send(seq)` fills, stamps and hands over one message.
///
/// A publisher that was descheduled past its slot does not catch up with a burst: a burst
/// overflows the subscriber's small queue and measures queueing instead of the hop (seen on
/// the loaded 2-core VM as 2–4 lost messages per run).
pub fn paced(job: &Job, mut send: impl FnMut(u64) -> BoxResult<()>) -> BoxResult<()> {
    let mut next = Instant::now() + job.period;
    for seq in 0..job.total() as u64 {
        let now = Instant::now();
        if next > now {
            std::thread::sleep(next - now);
            next += job.period;
        } else {
            next = now + job.period;
        }
        send(seq)?;
    }
    Ok(())
}

/// Blocks until the parent closes our stdin (it does so when it has received everything, or
/// when it dies), so the publisher outlives its last sample but never the benchmark.
pub fn wait_for_stdin_eof() {
    let mut sink = [0u8; 64];
    while matches!(std::io::stdin().read(&mut sink), Ok(n) if n > 0) {}
}

/// One (transport, size) measurement.
#[derive(Debug, Serialize)]
pub struct Row {
    /// Transport and wait mode.
    pub transport: Transport,
    /// Payload bytes.
    pub size_bytes: usize,
    /// Period between sends, µs.
    pub period_us: f64,
    /// Timed messages received.
    pub received: u64,
    /// Timed messages never received (safe overflow or timeout).
    pub lost: u64,
    /// Warm-up messages never received (connection set-up).
    pub warmup_lost: u64,
    /// Messages whose last byte did not match their sequence number.
    pub corrupt: u64,
    /// Median hop, µs.
    pub p50_us: f64,
    /// 99th percentile, µs.
    pub p99_us: f64,
    /// 99.9th percentile, µs.
    pub p999_us: f64,
    /// Worst hop, µs.
    pub max_us: f64,
}

/// Collects latencies of the timed messages and counts gaps and bad payloads.
pub struct Recorder {
    hist: Histogram<u64>,
    job: Job,
    seen: u64,
    warmup_seen: u64,
    corrupt: u64,
    /// The last message arrived: nothing more will come, even if some were lost on the way.
    got_last: bool,
}

impl Recorder {
    /// An empty recorder for `job`.
    pub fn new(job: Job) -> BoxResult<Self> {
        Ok(Self {
            // 1 ns .. 60 s at 3 significant digits.
            hist: Histogram::new_with_bounds(1, 60_000_000_000, 3)?,
            job,
            seen: 0,
            warmup_seen: 0,
            corrupt: 0,
            got_last: false,
        })
    }

    /// Records one message; `t_rx` was taken the moment it became readable.
    pub fn record(&mut self, payload: &[u8], t_rx: u64) {
        let (seq, stamp) = read_stamp(payload);
        self.seen += 1;
        self.got_last |= seq + 1 >= self.job.total() as u64;
        // The last byte repeats the sequence number unless the stamp itself is the last byte.
        if payload.len() > 16 && payload[payload.len() - 1] != seq as u8 {
            self.corrupt += 1;
        }
        if seq >= self.job.warmup as u64 {
            self.hist
                .saturating_record(t_rx.saturating_sub(stamp).max(1));
        } else {
            self.warmup_seen += 1;
        }
    }

    /// Whether the run is over: every message, or the last one (after losses), was seen.
    pub fn done(&self) -> bool {
        self.got_last || self.seen >= self.job.total() as u64
    }

    /// The summary row.
    pub fn row(&self) -> Row {
        let us = |ns: u64| ns as f64 / 1e3;
        Row {
            transport: self.job.transport,
            size_bytes: self.job.size,
            period_us: self.job.period.as_secs_f64() * 1e6,
            received: self.hist.len(),
            lost: (self.job.iterations as u64).saturating_sub(self.hist.len()),
            warmup_lost: (self.job.warmup as u64).saturating_sub(self.warmup_seen),
            corrupt: self.corrupt,
            p50_us: us(self.hist.value_at_quantile(0.50)),
            p99_us: us(self.hist.value_at_quantile(0.99)),
            p999_us: us(self.hist.value_at_quantile(0.999)),
            max_us: us(self.hist.max()),
        }
    }
}

/// Starts the publisher process (this binary's hidden `publish` role) and returns it with its
/// stdin; closing that stops it.
pub fn spawn_publisher(job: &Job, endpoint: &str) -> BoxResult<(Child, ChildStdin)> {
    let mut child = std::process::Command::new(std::env::current_exe()?)
        // The counts are top-level options, so they go before the subcommand.
        .args(["--warmup", &job.warmup.to_string()])
        .args(["--iterations", &job.iterations.to_string()])
        .args(["publish", "--transport", job.transport.name()])
        .args(["--endpoint", endpoint])
        .args(["--size", &job.size.to_string()])
        .args(["--period-ns", &job.period.as_nanos().to_string()])
        .stdin(Stdio::piped())
        .stdout(Stdio::null())
        .spawn()?;
    let stdin = child.stdin.take().ok_or("no stdin pipe to the publisher")?;
    Ok((child, stdin))
}

/// Closes the child's stdin and reaps it; a failed publisher fails the run.
pub fn finish(mut child: Child, stdin: ChildStdin) -> BoxResult<()> {
    drop(stdin);
    let status = child.wait()?;
    if !status.success() {
        return Err(format!("publisher exited with {status}").into());
    }
    Ok(())
}
