//! What every service process has: its arguments, the run's configuration and mission, an
//! iceoryx2 node, a shutdown flag set by SIGTERM/SIGINT, heartbeats, the wait loop, and reading
//! the tracks every service takes in.

use crate::error::{Error, Result, ipc};
use crate::ports::{self, Ipc};
use fonav_rt_config::Config;
use fonav_shared_types::StaticMap;
use fonav_shared_types::Track;
use fonav_shared_types::mission::Mission;
use fonav_shared_types::wire::{
    Header, Heartbeat, ProcessKind, ServicePrefix, Tracks, WireError, monotonic_ns,
};
use iceoryx2::port::listener::Listener;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::prelude::*;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

/// Arguments every service takes (the supervisor passes them).
#[derive(Debug, Clone, clap::Args)]
pub struct NodeArgs {
    /// The run's service prefix (isolates it from every other run on the machine).
    #[arg(long)]
    pub prefix: String,
    /// The run directory: holds `config.toml` and `mission.json`; latency logs go here.
    #[arg(long)]
    pub run_dir: PathBuf,
    /// Lockstep: the world advances once every command of the tick has arrived, and nobody
    /// gives up waiting on a peer (for runs that must equal `fonav eval`).
    #[arg(long)]
    pub lockstep: bool,
    /// Pin this process (and the threads it starts) to this CPU core.
    #[arg(long)]
    pub core: Option<usize>,
    /// Run this process (and the threads it starts) under SCHED_FIFO at this priority, 1..=99
    /// (needs CAP_SYS_NICE or root; without it the process warns and runs normally).
    #[arg(long, value_parser = clap::value_parser!(u8).range(1..=99))]
    pub rt_priority: Option<u8>,
    /// Seed of the run's random draws (the world's and the map sampler's).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
}

/// A running service's shared state (see the module docs).
pub struct NodeContext {
    /// The iceoryx2 node.
    pub node: Node<Ipc>,
    /// The run's prefix.
    pub prefix: ServicePrefix,
    /// The run's configuration.
    pub config: Config,
    /// The map and tasks.
    pub mission: Mission,
    /// The mission's map, built.
    pub map: StaticMap,
    /// The arguments.
    pub args: NodeArgs,
    kind: ProcessKind,
    source: u32,
    shutdown: Arc<AtomicBool>,
    parent: u32,
    heartbeat: Publisher<Ipc, Heartbeat, ()>,
    beats: u64,
    last_beat_ns: u64,
}

impl NodeContext {
    /// Pins the process, installs the signal flag, reads the run directory and joins the run.
    pub fn start(kind: ProcessKind, instance: u16, args: &NodeArgs) -> Result<Self> {
        if let Some(core) = args.core {
            let ids = core_affinity::get_core_ids().unwrap_or_default();
            match ids.into_iter().find(|c| c.id == core) {
                Some(id) if core_affinity::set_for_current(id) => {}
                _ => tracing::warn!("cannot pin to core {core}; running unpinned"),
            }
        }
        if let Some(prio) = args.rt_priority
            && let Err(e) = set_realtime(prio)
        {
            tracing::warn!("cannot run at SCHED_FIFO priority {prio} ({e}); running normally");
        }
        let shutdown = Arc::new(AtomicBool::new(false));
        for sig in [signal_hook::consts::SIGTERM, signal_hook::consts::SIGINT] {
            signal_hook::flag::register(sig, Arc::clone(&shutdown))
                .map_err(|e| Error::Usage(format!("installing a signal handler: {e}")))?;
        }
        let prefix =
            ServicePrefix::new(&args.prefix).map_err(|e| Error::Usage(format!("--prefix: {e}")))?;
        let config = Config::builder()
            .file(args.run_dir.join("config.toml"))
            .build()?;
        let (mission, map) = Mission::load(&args.run_dir.join("mission.json"))?;
        let name = format!("{}-{instance}", kind_name(kind));
        let node = ports::make_node(&prefix, &name)?;
        let heartbeat = ports::heartbeat(&node, &prefix)?.publisher()?;
        Ok(Self {
            node,
            prefix,
            config,
            mission,
            map,
            args: args.clone(),
            kind,
            source: kind.source_id(instance),
            shutdown,
            parent: std::os::unix::process::parent_id(),
            heartbeat,
            beats: 0,
            last_beat_ns: 0,
        })
    }

    /// This process's source id for message headers.
    pub fn source(&self) -> u32 {
        self.source
    }

    /// A header for `tick`, stamped now.
    pub fn header(&self, tick: u64) -> Header {
        Header::now(tick, self.source)
    }

    /// False once SIGTERM or SIGINT arrived.
    pub fn running(&self) -> bool {
        !self.shutdown.load(Ordering::Relaxed)
    }

    /// True once the process that started this one has died (this one was re-parented): a
    /// SIGTERM then came from the supervisor's death signal, not from a stop.
    pub fn orphaned(&self) -> bool {
        std::os::unix::process::parent_id() != self.parent
    }

    /// Lets the threads this process starts from now on inherit its real-time priority (a
    /// library's runtime whose threads carry the tick's messages, e.g. Zenoh's); no-op without
    /// `--rt-priority`. Call it before starting them.
    pub fn realtime_for_threads(&self) {
        if let Some(prio) = self.args.rt_priority
            && let Err(e) = set_fifo(prio, 0)
        {
            tracing::warn!("cannot let threads inherit SCHED_FIFO {prio}: {e}");
        }
    }

    /// Publishes a heartbeat (at most every 50 ms); `tick` is the last tick handled.
    pub fn beat(&mut self, tick: u64) {
        let now = monotonic_ns();
        if self.beats > 0 && now.saturating_sub(self.last_beat_ns) < 50_000_000 {
            return;
        }
        self.beats += 1;
        self.last_beat_ns = now;
        let hb = Heartbeat::new(Header::at(tick, now, self.source), self.kind, self.beats);
        if let Err(e) = self.heartbeat.send_copy(hb) {
            tracing::warn!("heartbeat not sent: {e}");
        }
    }
}

/// Puts the calling thread under SCHED_FIFO at `priority`. With `SCHED_RESET_ON_FORK` neither
/// a child it forks nor a thread it starts inherits it (the kernel resets both), so helper
/// threads (the latency recorder's) run normally.
fn set_realtime(priority: u8) -> std::io::Result<()> {
    set_fifo(priority, libc::SCHED_RESET_ON_FORK)
}

fn set_fifo(priority: u8, flags: i32) -> std::io::Result<()> {
    let param = libc::sched_param {
        sched_priority: i32::from(priority),
    };
    // SAFETY: `param` is a valid sched_param for the call; pid 0 is the calling thread.
    let rc = unsafe { libc::sched_setscheduler(0, libc::SCHED_FIFO | flags, &param) };
    if rc == 0 {
        Ok(())
    } else {
        Err(std::io::Error::last_os_error())
    }
}

/// The short name of a process kind (node names, log files).
pub fn kind_name(kind: ProcessKind) -> &'static str {
    match kind {
        ProcessKind::World => "world",
        ProcessKind::Predictor => "predictor",
        ProcessKind::Grouper => "grouper",
        ProcessKind::Mpc => "mpc",
        ProcessKind::Supervisor => "supervisor",
        ProcessKind::Tool => "tool",
        ProcessKind::Link => "link",
    }
}

/// A WaitSet with iceoryx2's signal handling off. Attach the listeners once, then call
/// [`wait_once`] every loop.
pub fn waitset() -> Result<WaitSet<Ipc>> {
    WaitSetBuilder::new()
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .create::<Ipc>()
        .map_err(|e| ipc("creating a WaitSet", &e))
}

/// Waits until an attached listener fires or `timeout` passes. An interrupted wait (a signal)
/// returns normally: the caller checks [`NodeContext::running`].
pub fn wait_once(ws: &WaitSet<Ipc>, timeout: Duration) {
    if let Err(e) = ws.wait_and_process_once_with_timeout(|_| CallbackProgression::Stop, timeout) {
        tracing::debug!("wait: {e}");
    }
}

/// Drains a listener: an undrained one stays readable and every later wait would return at
/// once.
pub fn drain(listener: &Listener<Ipc>) {
    if let Err(e) = listener.try_wait(|_| {}) {
        tracing::warn!("draining a listener: {e}");
    }
}

/// Attaches `listener` to `ws`.
pub fn attach<'a>(
    ws: &'a WaitSet<Ipc>,
    listener: &'a Listener<Ipc>,
) -> Result<WaitSetGuard<'a, 'a, Ipc>> {
    ws.attach_notification(listener)
        .map_err(|e| ipc("attaching a listener", &e))
}

/// Reads a tracks message into `out` (see [`Tracks::to_tracks`]), warning about the people it
/// left out for a NaN or infinite position: one bad measurement drops that person, not the
/// tick. Fails only when the message itself is refused.
pub fn read_tracks(msg: &Tracks, out: &mut Vec<Track>) -> std::result::Result<(), WireError> {
    if msg.to_tracks(out)? > 0 {
        // Collecting the ids allocates, but only on a bad tick.
        let ids: Vec<u32> = msg.non_finite_ids().collect();
        tracing::warn!(
            tick = msg.header.tick,
            ?ids,
            "people left out: position not finite"
        );
    }
    Ok(())
}
