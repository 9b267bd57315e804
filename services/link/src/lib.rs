//! `fonav-link`: one robot host's link to the others. Each host is its own iceoryx2 domain
//! (prefix); the link sends the fleet topics this host makes to the hosts that need them, and
//! publishes what the other hosts make on the local domain, over Zenoh ([`Layout`] says which).
//! The services never know: an MPC reads another robot's plan from local shared memory, as on
//! one host.
//!
//! - Out: a WaitSet on the local topics; each sample's bytes go out with `put` on
//!   `fonav/<fleet>/<topic>` (reliable, blocking on congestion, real-time priority, express: a
//!   tick's few messages are not batched).
//! - In: Zenoh's callbacks queue the samples; a thread of its own publishes them on the local
//!   domain, through the injected [`Faults`] (delay, loss), and records each message's age
//!   (`link_<topic>`: publication on the other host to publication here; one monotonic clock
//!   on one machine, so across real hosts the clocks must be synchronised, e.g. PTP).
//! - Order: one session per host and one priority keep a host's messages in order, so the
//!   tracks of a tick come in before its ellipses. A plan from a third host may still come
//!   after the state it belongs to: the state names the plans of its fleet and a lockstep MPC
//!   waits for them ([`RobotState::fleet`](fonav_shared_types::wire::RobotState::fleet)).

#![deny(missing_docs)]

mod error;
mod faults;
mod layout;
mod ports;

pub use error::{LinkError, Result};
pub use faults::Faults;
pub use layout::{Layout, Routes, Topic};

use crate::error::zenoh;
use crossbeam_channel::{Receiver, RecvTimeoutError};
use fonav_ipc::{NodeArgs, NodeContext, attach, drain, wait_once, waitset};
use fonav_latency::{LatencyRecorder, StageId};
use fonav_shared_types::wire::{ProcessKind, ServicePrefix, monotonic_ns};
use std::collections::VecDeque;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::Duration;
use zenoh::Wait;
use zenoh::qos::{CongestionControl, Priority};
use zenoh::sample::Sample;

/// Arguments of a link (`fonav node link`).
#[derive(Debug, Clone, clap::Args)]
pub struct LinkArgs {
    /// The service's common arguments (this host's prefix, the run directory, …).
    #[command(flatten)]
    pub node: NodeArgs,
    /// This host's index; host 0 is the edge (world or tracker, predictor, grouper).
    #[arg(long)]
    pub host: usize,
    /// Hosts in the fleet.
    #[arg(long)]
    pub hosts: usize,
    /// Each robot's host, in robot order (e.g. `0,1,2`).
    #[arg(long, value_delimiter = ',', required = true)]
    pub robot_hosts: Vec<usize>,
    /// The fleet's name: every host's link keys its topics `fonav/<fleet>/…`.
    #[arg(long)]
    pub fleet: String,
    /// Zenoh endpoints this link listens on (e.g. `tcp/127.0.0.1:7447`).
    #[arg(long)]
    pub listen: Vec<String>,
    /// Zenoh endpoints of other hosts' links to connect to.
    #[arg(long)]
    pub connect: Vec<String>,
    /// Delay added to every message this host takes in, ms (fault injection).
    #[arg(long, default_value_t = 0.0)]
    pub delay_ms: f64,
    /// Share of the messages this host takes in that are dropped, % (fault injection; not in
    /// lockstep, which waits for every message).
    #[arg(long, default_value_t = 0.0)]
    pub loss_pct: f64,
}

/// What a link counted, in its log at the end.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct LinkCounts {
    /// Messages sent to other hosts.
    pub sent: u64,
    /// Messages from other hosts published here.
    pub received: u64,
    /// Messages dropped by the injected loss.
    pub lost: u64,
    /// Messages refused: not the size of their topic's type.
    pub refused: u64,
    /// Messages dropped because the inbound queue was full (the local side stuck).
    pub overflowed: u64,
}

/// Runs a link until SIGTERM (or its supervisor's death).
pub fn run(args: &LinkArgs) -> Result<LinkCounts> {
    let layout = Layout::new(args.hosts, args.robot_hosts.clone())?;
    if args.host >= layout.hosts() {
        return Err(LinkError::Usage(format!(
            "--host {}: out of range 0..{}",
            args.host,
            layout.hosts()
        )));
    }
    let faults =
        Faults::new(args.delay_ms, args.loss_pct, args.node.seed).map_err(LinkError::Usage)?;
    if args.node.lockstep && faults.lossy() {
        return Err(LinkError::Usage(
            "--loss-pct: lockstep waits for every message, so nothing may be lost".into(),
        ));
    }
    let routes = layout.routes(args.host);
    let mut ctx = NodeContext::start(ProcessKind::Link, args.host as u16, &args.node)?;
    // Zenoh's threads carry states and commands: they run at this process's priority.
    ctx.realtime_for_threads();
    let session = open_session(args)?;
    let key = |t: Topic| match t {
        // One key per sending host under `heartbeat/`, so hosts never echo each other's.
        Topic::Heartbeat => format!("fonav/{}/heartbeat/{}", args.fleet, args.host),
        t => format!("fonav/{}/{}", args.fleet, t.key()),
    };

    // In: Zenoh callbacks → one queue → a thread with its own iceoryx2 node.
    let (tx, rx) = crossbeam_channel::bounded::<(usize, Sample)>(1024);
    let overflowed = Arc::new(AtomicU64::new(0));
    let mut subscribers = Vec::new();
    for (i, &t) in routes.import.iter().enumerate() {
        let k = match t {
            Topic::Heartbeat => format!("fonav/{}/heartbeat/*", args.fleet),
            t => key(t),
        };
        let (tx, overflowed) = (tx.clone(), overflowed.clone());
        let sub = session
            .declare_subscriber(&k)
            .callback(move |s| {
                // A full queue means the local side is stuck; blocking here would stall the
                // whole session, so the sample is dropped (counted) and goes stale instead.
                if tx.try_send((i, s)).is_err() {
                    overflowed.fetch_add(1, Ordering::Relaxed);
                }
            })
            .wait()
            .map_err(|e| zenoh(&format!("subscribing to {k}"), &e))?;
        subscribers.push(sub);
    }
    let d = &ctx.config.deadlines;
    // The heartbeats' age is the export loop's timeout, not a latency: no stage.
    let mut stages: Vec<String> = routes
        .import
        .iter()
        .filter(|t| **t != Topic::Heartbeat)
        .map(|&t| stage_name(t))
        .collect();
    stages.sort();
    stages.dedup();
    let mut builder = LatencyRecorder::builder();
    for s in &stages {
        builder = builder.stage(s, d.link_s.ms());
    }
    let rec = builder
        .spawn(&args.node.run_dir, &format!("link-{}", args.host))
        .map_err(fonav_ipc::Error::from)?;
    let stop = Arc::new(AtomicBool::new(false));
    let inbound = {
        let (prefix, import, stop) = (ctx.prefix.clone(), routes.import.clone(), stop.clone());
        let name = format!("link-{}-in", args.host);
        std::thread::spawn(move || take_in(&prefix, &name, &import, rx, faults, rec, &stop))
    };

    // Out: local samples → Zenoh.
    let (mut outs, mut listeners) = (Vec::new(), Vec::new());
    for &t in &routes.export {
        let k = key(t);
        let publisher = session
            .declare_publisher(k.clone())
            .congestion_control(CongestionControl::Block)
            .priority(Priority::RealTime)
            .express(true)
            .wait()
            .map_err(|e| zenoh(&format!("declaring {k}"), &e))?;
        let (out, listener) = ports::outbound(&ctx.node, &ctx.prefix, t)?;
        outs.push((out, publisher));
        listeners.push(listener);
    }
    // Plans and heartbeats come without a wake-up; a robot's plan goes out just before its
    // command, so the command's wake-up sends the plan too (a heartbeat waits ≤ 50 ms).
    for r in routes.export.iter().filter_map(|t| match t {
        Topic::Plan(r) => Some(*r),
        _ => None,
    }) {
        listeners.push(fonav_ipc::ports::robot_command(&ctx.node, &ctx.prefix, r)?.listener()?);
    }
    let ws = waitset()?;
    let guards = listeners
        .iter()
        .map(|l| attach(&ws, l))
        .collect::<fonav_ipc::Result<Vec<_>>>()?;
    let mut counts = LinkCounts::default();
    let mut failed = None;
    while ctx.running() && !ctx.orphaned() && failed.is_none() && !inbound.is_finished() {
        wait_once(&ws, Duration::from_millis(50));
        listeners.iter().for_each(drain);
        for (out, publisher) in &mut outs {
            let topic = out.topic();
            let mut put = |bytes: &[u8]| {
                if let Err(e) = publisher.put(bytes).wait() {
                    let tick = ports::header_of(bytes).map(|h| h.tick);
                    failed.get_or_insert(zenoh(&format!("sending {topic:?} of tick {tick:?}"), &e));
                }
            };
            counts.sent += out.pump(&mut put)? as u64;
        }
        ctx.beat(0);
    }
    drop(guards);
    stop.store(true, Ordering::Relaxed);
    let taken = inbound
        .join()
        .map_err(|_| LinkError::Usage("the inbound thread panicked".into()))??;
    counts.received = taken.received;
    counts.lost = taken.lost;
    counts.refused = taken.refused;
    counts.overflowed = overflowed.load(Ordering::Relaxed);
    drop(subscribers);
    if let Err(e) = session.close().wait() {
        tracing::warn!("closing the Zenoh session: {e}");
    }
    if counts.lost + counts.refused + counts.overflowed > 0 {
        tracing::warn!(?counts, "link stopped");
    } else {
        tracing::info!(?counts, "link stopped");
    }
    match failed {
        Some(e) => Err(e),
        None => Ok(counts),
    }
}

/// `link_tracks`, `link_plan`, …: the latency stage of a topic taken in.
fn stage_name(t: Topic) -> String {
    let kind = match t {
        Topic::Tracks => "tracks",
        Topic::Ellipses => "ellipses",
        Topic::State(_) => "state",
        Topic::Command(_) => "command",
        Topic::Plan(_) => "plan",
        Topic::Heartbeat => "heartbeat",
    };
    format!("link_{kind}")
}

/// A peer session: no multicast scouting (runs on one machine must not find each other), the
/// given endpoints only.
fn open_session(args: &LinkArgs) -> Result<zenoh::Session> {
    let mut config = zenoh::Config::default();
    let json = |v: &[String]| {
        let quoted: Vec<String> = v.iter().map(|e| format!("\"{e}\"")).collect();
        format!("[{}]", quoted.join(","))
    };
    for (k, v) in [
        ("mode", "\"peer\"".to_string()),
        ("scouting/multicast/enabled", "false".into()),
        ("listen/endpoints", json(&args.listen)),
        ("connect/endpoints", json(&args.connect)),
    ] {
        config
            .insert_json5(k, &v)
            .map_err(|e| LinkError::Usage(format!("zenoh config {k} = {v}: {e}")))?;
    }
    zenoh::open(config)
        .wait()
        .map_err(|e| zenoh("opening the session", &e))
}

/// The inbound thread's counts.
struct Taken {
    received: u64,
    lost: u64,
    refused: u64,
}

/// Publishes what the other hosts sent on this host's domain, after the injected faults.
fn take_in(
    prefix: &ServicePrefix,
    name: &str,
    import: &[Topic],
    rx: Receiver<(usize, Sample)>,
    mut faults: Faults,
    rec: LatencyRecorder,
    stop: &AtomicBool,
) -> Result<Taken> {
    let node = fonav_ipc::ports::make_node(prefix, name)?;
    let mut ins = import
        .iter()
        .map(|&t| ports::inbound(&node, prefix, t))
        .collect::<Result<Vec<_>>>()?;
    let stages: Vec<Option<StageId>> = import
        .iter()
        .map(|&t| rec.stage_id(&stage_name(t)))
        .collect();
    let mut delayed: VecDeque<(u64, usize, Sample)> = VecDeque::with_capacity(256);
    let mut taken = Taken {
        received: 0,
        lost: 0,
        refused: 0,
    };
    while !stop.load(Ordering::Relaxed) {
        // Wait for the next message, or until the oldest delayed one is due.
        let wait = delayed
            .front()
            .map_or(Duration::from_millis(50), |(due, _, _)| {
                Duration::from_nanos(due.saturating_sub(monotonic_ns()))
            });
        match rx.recv_timeout(wait) {
            Ok((i, s)) => {
                if let Some(due) = faults.admit(monotonic_ns()) {
                    delayed.push_back((due, i, s));
                }
            }
            Err(RecvTimeoutError::Timeout) => {}
            Err(RecvTimeoutError::Disconnected) => break,
        }
        let now = monotonic_ns();
        while delayed.front().is_some_and(|(due, _, _)| *due <= now) {
            let Some((_, i, s)) = delayed.pop_front() else {
                break;
            };
            let bytes = s.payload().to_bytes();
            if ins[i].publish(&bytes)? {
                taken.received += 1;
                if let Some(h) = ports::header_of(&bytes) {
                    rec.record_opt(stages[i], monotonic_ns().saturating_sub(h.stamp_ns));
                }
            } else {
                taken.refused += 1;
            }
        }
    }
    taken.lost = faults.lost;
    if let Err(e) = rec.finish() {
        tracing::warn!("latency log: {e}");
    }
    Ok(taken)
}
