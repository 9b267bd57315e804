//! Shared-memory hop latency: one message from a publisher process to a receiving process over
//! iceoryx2 (zero-copy) and, for comparison, over a Unix domain socket (the copy-based
//! alternative), at several payload sizes. Budget (ARCHITECTURE.md): shared-memory hop p99 ≤ 50 µs
//! at any payload size.
//!
//! `cargo run --release -p fonav-benches --bin shm-hop -- --iterations 2000 [--sizes 4K,1M,8M]`
//!
//! What is measured: the publisher — a child process, because two processes are what the
//! pipeline runs, and one process would share caches and skip the cross-process wake-up — fills
//! its buffer (the loaned sample for iceoryx2, its own buffer for the socket), writes
//! `CLOCK_MONOTONIC` into bytes 8..16 of the payload and hands the message over (`send()`
//! [+ `notify()`] / `write_all`). The receiver (this process) stamps the moment the whole message
//! is readable and records the difference. Filling is excluded for both, so the numbers are the
//! transport's own cost: the socket's grows with size because the kernel copies every byte
//! twice, iceoryx2's should not.
//!
//! Transports: `shm-poll` spins on `receive()` (lowest latency, burns a core), `shm-waitset`
//! sleeps in a WaitSet on a paired event service (what the pipeline does), `uds-blocking` sleeps
//! in `read`, `uds-poll` spins on a non-blocking socket. Messages are paced (1 ms + 1 ns per
//! byte) so that queueing does not pollute the hop time. Bytes 0..8 carry a sequence number, so
//! lost messages (safe overflow, timeouts) are counted, and the last byte repeats it as a cheap
//! integrity check.

mod probe;
mod shm;
mod uds;

use clap::{Parser, Subcommand, ValueEnum};
use iceoryx2::prelude::{LogLevel, set_log_level};
use probe::{Job, Row};
use serde::Serialize;
use std::time::Duration;

type BoxResult<T> = Result<T, Box<dyn std::error::Error>>;

/// The shared-memory latency budget, µs (p99).
const TARGET_P99_US: f64 = 50.0;

/// How a message travels and how the receiver waits for it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum, Serialize)]
#[serde(rename_all = "kebab-case")]
enum Transport {
    /// iceoryx2, receiver busy-polls `receive()`.
    ShmPoll,
    /// iceoryx2 + event service, receiver sleeps in a WaitSet.
    ShmWaitset,
    /// Unix stream socket, receiver sleeps in `read`.
    UdsBlocking,
    /// Unix stream socket, receiver spins on non-blocking reads.
    UdsPoll,
}

impl Transport {
    /// The command-line (and JSON) name.
    fn name(self) -> &'static str {
        match self {
            Self::ShmPoll => "shm-poll",
            Self::ShmWaitset => "shm-waitset",
            Self::UdsBlocking => "uds-blocking",
            Self::UdsPoll => "uds-poll",
        }
    }

    /// Whether the budget applies (it is a shared-memory budget).
    fn is_shm(self) -> bool {
        matches!(self, Self::ShmPoll | Self::ShmWaitset)
    }
}

/// Command line.
#[derive(Debug, Parser)]
#[command(about = "Publish→receive latency: iceoryx2 shared memory vs a Unix domain socket")]
struct Args {
    /// Timed messages per transport and size (after the warm-up).
    #[arg(long, default_value_t = 2000)]
    iterations: usize,
    /// Payload sizes; K and M suffixes are binary (KiB, MiB). At least 16 bytes.
    #[arg(long, value_delimiter = ',', default_value = "4K,1M,8M", value_parser = parse_size)]
    sizes: Vec<usize>,
    /// Transports to run.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "shm-poll,shm-waitset,uds-blocking,uds-poll"
    )]
    transports: Vec<Transport>,
    /// Untimed messages sent first (page faults, connection set-up, cold caches).
    #[arg(long, default_value_t = 50)]
    warmup: usize,
    /// Fixed period between messages in µs (default: 1 ms + 1 ns per payload byte).
    #[arg(long)]
    period_us: Option<u64>,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
    #[command(subcommand)]
    role: Option<Role>,
}

/// Internal: the benchmark re-executes itself as the publishing process.
#[derive(Debug, Subcommand)]
enum Role {
    #[command(hide = true)]
    Publish {
        #[arg(long)]
        transport: Transport,
        /// Run prefix (shm) or socket path (uds).
        #[arg(long)]
        endpoint: String,
        #[arg(long)]
        size: usize,
        #[arg(long)]
        period_ns: u64,
    },
}

fn parse_size(s: &str) -> Result<usize, String> {
    let t = s.trim().to_ascii_uppercase();
    let (digits, scale) = if let Some(d) = t.strip_suffix('K') {
        (d, 1 << 10)
    } else if let Some(d) = t.strip_suffix('M') {
        (d, 1 << 20)
    } else {
        (t.as_str(), 1)
    };
    let n: usize = digits.parse().map_err(|e| format!("size {s:?}: {e}"))?;
    let bytes = n
        .checked_mul(scale)
        .ok_or(format!("size {s:?} overflows"))?;
    if bytes < 16 {
        return Err(format!(
            "size {s:?}: at least 16 bytes (sequence number + stamp)"
        ));
    }
    Ok(bytes)
}

fn human_size(bytes: usize) -> String {
    match bytes {
        b if b >= 1 << 20 && b.is_multiple_of(1 << 20) => format!("{} MiB", b >> 20),
        b if b >= 1 << 10 && b.is_multiple_of(1 << 10) => format!("{} KiB", b >> 10),
        b => format!("{b} B"),
    }
}

/// The `--json` document.
#[derive(Serialize)]
struct Report<'a> {
    target_p99_us: f64,
    iterations: usize,
    warmup: usize,
    cpus: usize,
    /// /proc/loadavg at the end: the numbers are only as quiet as the machine was.
    loadavg: String,
    rows: &'a [Row],
}

fn print_table(rows: &[Row]) {
    println!(
        "{:<13} {:>8} {:>8} {:>5} {:>7} {:>8} {:>8} {:>9} {:>8}  target",
        "transport",
        "payload",
        "received",
        "lost",
        "period",
        "p50 µs",
        "p99 µs",
        "p99.9 µs",
        "max µs"
    );
    for r in rows {
        let verdict = match (r.transport.is_shm(), r.p99_us <= TARGET_P99_US) {
            (false, _) => "",
            (true, true) => "ok",
            (true, false) => "OVER",
        };
        println!(
            "{:<13} {:>8} {:>8} {:>5} {:>5.1}ms {:>8.1} {:>8.1} {:>9.1} {:>8.1}  {verdict}",
            r.transport.name(),
            human_size(r.size_bytes),
            r.received,
            r.lost + r.corrupt,
            r.period_us / 1e3,
            r.p50_us,
            r.p99_us,
            r.p999_us,
            r.max_us,
        );
    }
    println!("target: shared-memory hop p99 <= {TARGET_P99_US} µs at every payload size");
}

fn main() -> BoxResult<()> {
    let args = Args::parse();
    set_log_level(LogLevel::Error);
    if let Some(Role::Publish {
        transport,
        endpoint,
        size,
        period_ns,
    }) = &args.role
    {
        let job = Job {
            transport: *transport,
            size: *size,
            warmup: args.warmup,
            iterations: args.iterations,
            period: Duration::from_nanos(*period_ns),
        };
        return if transport.is_shm() {
            shm::publish(&job, endpoint)
        } else {
            uds::publish(&job, endpoint)
        };
    }

    let mut rows = Vec::new();
    for &size in &args.sizes {
        let period = args.period_us.map_or_else(
            || Duration::from_millis(1) + Duration::from_nanos(size as u64),
            Duration::from_micros,
        );
        for &transport in &args.transports {
            let job = Job {
                transport,
                size,
                warmup: args.warmup,
                iterations: args.iterations,
                period,
            };
            let row = if transport.is_shm() {
                shm::run(&job)?
            } else {
                uds::run(&job)?
            };
            eprintln!(
                "{} {}: p50 {:.1} µs, p99 {:.1} µs",
                transport.name(),
                human_size(size),
                row.p50_us,
                row.p99_us
            );
            rows.push(row);
        }
    }
    if args.json {
        let report = Report {
            target_p99_us: TARGET_P99_US,
            iterations: args.iterations,
            warmup: args.warmup,
            cpus: std::thread::available_parallelism().map_or(0, |n| n.get()),
            loadavg: std::fs::read_to_string("/proc/loadavg")
                .unwrap_or_default()
                .trim()
                .to_owned(),
            rows: &rows,
        };
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_table(&rows);
    }
    Ok(())
}
