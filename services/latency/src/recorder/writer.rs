//! The recorder's writer thread: it owns the histograms and the log file, and turns each
//! interval into one HdrHistogram interval-log line per stage.

use super::{Msg, Stage};
use crate::{HIGHEST_TRACKABLE_NS, LatencyError, NS_PER_MS, SIGNIFICANT_DIGITS};
use crossbeam_channel::{Receiver, RecvTimeoutError};
use hdrhistogram::Histogram;
use hdrhistogram::serialization::V2DeflateSerializer;
use hdrhistogram::serialization::interval_log::{IntervalLogWriterBuilder, Tag};
use std::fs::{File, OpenOptions};
use std::io::{self, LineWriter, Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant, SystemTime};

/// A stage histogram: nanoseconds, 1 ns ..= 10 s, 3 significant digits.
pub(super) fn new_histogram() -> Histogram<u64> {
    Histogram::new_with_bounds(1, HIGHEST_TRACKABLE_NS, SIGNIFICANT_DIGITS)
        .expect("constant bounds are valid")
}

/// Opens a log for appending. A previous instance killed mid-line left a torn last line; cut it
/// off, or the new section would be glued to it and the whole rest of the file would not parse.
pub(super) fn open_for_append(path: &Path) -> io::Result<File> {
    let mut file = OpenOptions::new()
        .read(true)
        .append(true)
        .create(true)
        .open(path)?;
    let len = file.metadata()?.len();
    if len > 0 {
        // Only the tail can be torn: read back far enough to find the last complete line.
        let mut keep = 0;
        let mut end = len;
        while end > 0 {
            let start = end.saturating_sub(64 * 1024);
            let mut chunk = vec![0; (end - start) as usize];
            file.seek(SeekFrom::Start(start))?;
            file.read_exact(&mut chunk)?;
            if let Some(i) = chunk.iter().rposition(|&b| b == b'\n') {
                keep = start + i as u64 + 1;
                break;
            }
            end = start;
        }
        if keep < len {
            file.set_len(keep)?;
        }
    }
    Ok(file)
}

/// The writer thread's state.
pub(super) struct Writer {
    pub(super) file: LineWriter<File>,
    pub(super) path: PathBuf,
    pub(super) process: String,
    pub(super) stages: Vec<Stage>,
    /// The current interval, one per stage.
    pub(super) histograms: Vec<Histogram<u64>>,
    pub(super) drops: Arc<[AtomicU64]>,
    /// Drop totals last written per stage, so unchanged totals are not repeated.
    pub(super) written_drops: Vec<u64>,
    /// The first write error; after it nothing more is written (a half-written line may be in
    /// the buffer) but values are still drained so the hot path never notices.
    pub(super) error: Option<io::Error>,
}

impl Writer {
    pub(super) fn run(
        mut self,
        rx: Receiver<Msg>,
        gate: Option<Receiver<()>>,
        interval: Duration,
    ) -> Result<(), LatencyError> {
        let base = Instant::now();
        let mut serializer = V2DeflateSerializer::new();
        let header = self.header(SystemTime::now());
        let mut log = match header.begin_log_with(&mut self.file, &mut serializer) {
            Ok(log) => Some(log),
            Err(e) => {
                self.error = Some(e);
                None
            }
        };
        if let Some(gate) = gate {
            // Paused: wait until the recorder resumes (drops the gate's sender).
            let _ = gate.recv();
        }
        let mut interval_start = Instant::now();
        let mut next_flush = interval_start + interval;
        loop {
            let mut ack = None;
            let mut last = false;
            match rx.recv_deadline(next_flush) {
                Ok(Msg::Sample { stage, nanos }) => {
                    if let Some(h) = self.histograms.get_mut(stage as usize) {
                        h.saturating_record(nanos);
                    }
                }
                Ok(Msg::Flush(reply)) => ack = Some(reply),
                Err(RecvTimeoutError::Timeout) => {}
                Err(RecvTimeoutError::Disconnected) => last = true,
            }
            // Checked after every value, not only on timeouts: under steady load
            // `recv_deadline` keeps returning values and would never time out.
            let now = Instant::now();
            if ack.is_some() || last || now >= next_flush {
                let (start, length) = (interval_start - base, now - interval_start);
                if let Some(log) = log.as_mut()
                    && self.error.is_none()
                    && let Err(e) = write_interval(
                        log,
                        &self.stages,
                        &mut self.histograms,
                        &self.drops,
                        &mut self.written_drops,
                        start,
                        length,
                    )
                {
                    self.error = Some(e);
                }
                for h in &mut self.histograms {
                    h.reset();
                }
                interval_start = now;
                next_flush = now + interval;
                if let Some(reply) = ack {
                    let _ = reply.send(self.error.as_ref().map_or(Ok(()), |e| Err(e.to_string())));
                }
            }
            if last {
                break;
            }
        }
        drop(log);
        let flushed = self.file.flush();
        match self.error.take().map_or(flushed, Err) {
            Ok(()) => Ok(()),
            Err(source) => Err(LatencyError::Io {
                action: "writing",
                path: self.path,
                source,
            }),
        }
    }

    /// The header of this process instance's section (see the crate documentation).
    fn header(&self, now: SystemTime) -> IntervalLogWriterBuilder {
        let mut b = IntervalLogWriterBuilder::new();
        b.add_comment("[Histogram log format version 1.3]");
        b.add_comment(&format!(
            "fonav-latency v1 process={} unit=ns",
            self.process
        ));
        for s in &self.stages {
            b.add_comment(&format!(
                "fonav-stage name={} budget_ms={}",
                s.name, s.budget_ms
            ));
        }
        b.with_start_time(now)
            .with_base_time(now)
            .with_max_value_divisor(NS_PER_MS);
        b
    }
}

/// Appends one interval: a line per stage that recorded something, then the drop totals that
/// grew. The line writer hands each finished line to the kernel, so a kill loses no more.
fn write_interval<W: Write>(
    log: &mut hdrhistogram::serialization::interval_log::IntervalLogWriter<
        '_,
        '_,
        W,
        V2DeflateSerializer,
    >,
    stages: &[Stage],
    histograms: &mut [Histogram<u64>],
    drops: &[AtomicU64],
    written_drops: &mut [u64],
    start: Duration,
    length: Duration,
) -> io::Result<()> {
    use hdrhistogram::serialization::interval_log::IntervalLogWriterError as E;
    for (s, h) in stages.iter().zip(histograms.iter()) {
        if h.is_empty() {
            continue;
        }
        // Names were checked at spawn, so the tag is always valid.
        let tag = Tag::new(&s.name);
        log.write_histogram(h, start, length, tag)
            .map_err(|e| match e {
                E::IoError(e) => e,
                E::SerializeError(e) => io::Error::other(format!("serializing {}: {e:?}", s.name)),
            })?;
    }
    for ((s, d), written) in stages.iter().zip(drops).zip(written_drops.iter_mut()) {
        let total = d.load(Ordering::Relaxed);
        if total != *written {
            log.write_comment(&format!("fonav-dropped name={} total={total}", s.name))?;
            *written = total;
        }
    }
    Ok(())
}
