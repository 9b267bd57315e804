//! The world service: runs the simulated warehouse and stands in for the tracker (it publishes
//! tracks) and for every robot base (it publishes states and applies commands).
//!
//! - **Lockstep** (`--lockstep`): tick k is published, then the world waits until every robot
//!   still driving has answered tick k, then steps. The run equals `fonav eval`'s run for the same
//!   seed, bit for bit.
//! - **Real time**: a tick every `timing.tick_s` of wall-clock time. At tick k+1 the world steps
//!   with the commands of tick k that have arrived; a robot without one is counted as a missed
//!   command, and its base's [`watchdog`] holds the last command for up to
//!   `deadlines.command_timeout_s`, then brakes within the base's acceleration limits.
//!
//! Episodes chain until `--episodes` or `--duration` is reached; each is appended to
//! `<run dir>/records.jsonl`, and `<run dir>/world.json` gets the run's totals. The episode in
//! progress is journaled tick by tick (`episode.jsonl`, see [`Journal`]): a world restarted
//! after its own death or its supervisor's steps those ticks again and goes on from there.
//!
//! The per-tick logic is [`WorldMachine`] (no iceoryx2, time an argument); this file holds the
//! arguments and the iceoryx2 loop around it.

#![deny(missing_docs)]

mod error;
mod journal;
mod machine;
mod totals;

/// The base's command watchdog (in `shared-types`, since the ROS 2 bridge applies it too).
pub use fonav_shared_types::watchdog;

pub use error::WorldError;
pub use journal::{JOURNAL_FILE, Journal, JournalTick, JournalTickRef};
pub use machine::{CommandIn, Poll, Received, RunPlan, WorldMachine};
pub use totals::WorldTotals;

use fonav_ipc::ports::{self, Channel, Ipc};
use fonav_ipc::{
    BaseLatency, NodeArgs, NodeContext, attach, drain, ipc, wait_for_peers, wait_once, waitset,
};
use fonav_shared_types::wire::{
    CommandMsg, Heartbeat, ProcessKind, RobotState, Tracks, monotonic_ns,
};
use fonav_sim::{EpisodeRecord, Scenario};
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::WaitSet;
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// Arguments of the world service.
#[derive(Debug, Clone, clap::Args)]
pub struct WorldArgs {
    /// Scenario: a built-in name or a TOML file.
    #[arg(long)]
    pub scenario: String,
    /// Stop after this many episodes (default: 1, or as many as `--duration` allows).
    #[arg(long)]
    pub episodes: Option<u32>,
    /// Stop after this much wall-clock (real time) or simulated (lockstep) time, seconds;
    /// episodes chain until then.
    #[arg(long)]
    pub duration_s: Option<f64>,
    /// How long to wait for every service's first heartbeat, seconds.
    #[arg(long, default_value_t = 60.0)]
    pub ready_timeout_s: f64,
    /// Common service arguments.
    #[command(flatten)]
    pub node: NodeArgs,
}

/// The world's iceoryx2 ports.
struct Ports {
    /// Kept open for the whole run, as its publisher's service.
    _tracks: Channel<Tracks>,
    tracks: Publisher<Ipc, Tracks, ()>,
    tracks_notifier: Notifier<Ipc>,
    states: Vec<(Publisher<Ipc, RobotState, ()>, Notifier<Ipc>)>,
    commands: Vec<(Subscriber<Ipc, CommandMsg, ()>, Listener<Ipc>)>,
    heartbeats: Subscriber<Ipc, Heartbeat, ()>,
}

impl Ports {
    fn open(ctx: &NodeContext, robots: usize) -> Result<Self, WorldError> {
        let (node, prefix) = (&ctx.node, &ctx.prefix);
        let tracks_ch = ports::tracks(node, prefix)?;
        let mut states = Vec::with_capacity(robots);
        let mut commands = Vec::with_capacity(robots);
        for id in 0..robots as u32 {
            let s = ports::robot_state(node, prefix, id)?;
            states.push((s.publisher()?, s.notifier()?));
            let c = ports::robot_command(node, prefix, id)?;
            commands.push((c.subscriber()?, c.listener()?));
        }
        Ok(Self {
            tracks: tracks_ch.publisher()?,
            tracks_notifier: tracks_ch.notifier()?,
            _tracks: tracks_ch,
            states,
            commands,
            heartbeats: ports::heartbeat(node, prefix)?.subscriber()?,
        })
    }
}

/// Everything the loop drives.
struct Loop<'a> {
    ctx: NodeContext,
    ports: &'a Ports,
    ws: &'a WaitSet<Ipc>,
    latency: BaseLatency,
    records: File,
    records_path: PathBuf,
    journal: Journal,
}

/// Runs the world until its episodes are done (or SIGTERM); returns the totals.
pub fn run(args: &WorldArgs) -> Result<WorldTotals, WorldError> {
    let mut ctx = NodeContext::start(ProcessKind::World, 0, &args.node)?;
    let scenario = Scenario::load(&args.scenario).map_err(|source| WorldError::Scenario {
        name: args.scenario.clone(),
        source,
    })?;
    let config = ctx.config.clone();
    let n = scenario.file.robots.len();
    if n != ctx.mission.tasks.len() {
        return Err(WorldError::Usage(format!(
            "scenario {} has {n} robots, the mission {}",
            args.scenario,
            ctx.mission.tasks.len()
        )));
    }
    let ports = Ports::open(&ctx, n)?;
    let latency = BaseLatency::spawn(&ctx, "world")?;
    wait_for_peers(&mut ctx, &ports.heartbeats, n, args.ready_timeout_s)?;
    let ws = waitset()?;
    let _guards = ports
        .commands
        .iter()
        .map(|(_, l)| attach(&ws, l))
        .collect::<fonav_ipc::Result<Vec<_>>>()?;
    let run_dir = args.node.run_dir.clone();
    let records_path = run_dir.join("records.jsonl");
    let records = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&records_path)
        .map_err(WorldError::io(&records_path))?;
    let lockstep = args.node.lockstep;
    let totals = WorldTotals::resume_or_new(&run_dir, lockstep);
    let tick_s = config.timing.tick_s.get();
    let plan = RunPlan::new(
        lockstep,
        args.node.seed,
        args.episodes,
        args.duration_s,
        tick_s,
    );
    let episode = totals.episodes;
    let mut machine = WorldMachine::new(scenario, config, plan, totals, monotonic_ns());
    let replayed = machine.resume_episode(&Journal::load(&run_dir, episode));
    if replayed > 0 {
        tracing::warn!(
            "resumed episode {episode} at tick {} after stepping its {replayed} journaled ticks \
             again",
            machine.tick()
        );
    }
    let mut lp = Loop {
        ctx,
        ports: &ports,
        ws: &ws,
        latency,
        records,
        records_path,
        journal: Journal::new(&run_dir),
    };
    lp.drive(&mut machine, &run_dir)?;
    if lp.ctx.orphaned() {
        // The episode in progress stays in the journal for the world that takes over.
        tracing::warn!(
            "the supervisor died: leaving episode {} to the next world",
            episode
        );
        return Ok(machine.settle().clone());
    }
    let totals = machine.settle();
    totals.save(&run_dir)?;
    Ok(totals.clone())
}

impl Loop<'_> {
    /// Ticks until the run is over or stopped; a tick interrupted by a stop is not stepped.
    fn drive(&mut self, m: &mut WorldMachine, run_dir: &Path) -> Result<(), WorldError> {
        let lockstep = self.ctx.args.lockstep;
        loop {
            if !self.ctx.running() {
                // Stopped by its supervisor, the run ends here; orphaned (the supervisor died),
                // the episode is left to the journal, as after this world's own death.
                if !self.ctx.orphaned()
                    && let Some(record) = m.end_episode()
                {
                    self.end_episode(m, &record, run_dir)?;
                }
                return Ok(());
            }
            let Some(scheduled) = m.next_tick() else {
                return Ok(());
            };
            if !lockstep {
                self.sleep_until(m, scheduled)?;
                let late = monotonic_ns().saturating_sub(scheduled);
                self.latency.rec.record_opt(self.latency.tick_jitter, late);
            }
            m.open_tick();
            let stamp = self.publish(m)?;
            if !self.await_commands(m, stamp)? {
                return Ok(());
            }
            let ended = m.step();
            self.ctx.beat(m.tick());
            match ended {
                Some(record) => self.end_episode(m, &record, run_dir)?,
                None => {
                    if let Some(t) = m.journal_tick() {
                        self.journal.append(&t)?;
                    }
                }
            }
        }
    }

    /// Real time: sleeps to the tick boundary, taking in (late) commands meanwhile.
    fn sleep_until(&mut self, m: &mut WorldMachine, scheduled: u64) -> Result<(), WorldError> {
        while monotonic_ns() < scheduled && self.ctx.running() {
            let left = scheduled.saturating_sub(monotonic_ns());
            wait_once(self.ws, Duration::from_nanos(left));
            self.receive(m, None)?;
        }
        Ok(())
    }

    /// Publishes the open tick's tracks and robot states; returns the tracks' stamp.
    fn publish(&self, m: &WorldMachine) -> Result<u64, WorldError> {
        let (ctx, ports) = (&self.ctx, self.ports);
        let tick = m.tick();
        let mut msg = ports.tracks.loan().map_err(|e| ipc("loaning tracks", &e))?;
        let header = ctx.header(tick);
        if let Err(e) = msg.payload_mut().fill_from_tracks(header, m.tracks()) {
            return Err(WorldError::Usage(format!("tracks of tick {tick}: {e}")));
        }
        msg.send().map_err(|e| ipc("sending tracks", &e))?;
        let _ = ports.tracks_notifier.notify();
        for (i, (p, notifier)) in ports.states.iter().enumerate() {
            if let Some(s) = m.robot_state(i, ctx.header(tick)) {
                p.send_copy(s).map_err(|e| ipc("sending a state", &e))?;
                let _ = notifier.notify();
            }
        }
        Ok(header.stamp_ns)
    }

    /// Waits until the open tick is complete; false when stopped meanwhile.
    fn await_commands(&mut self, m: &mut WorldMachine, stamp: u64) -> Result<bool, WorldError> {
        while self.ctx.running() {
            let timeout = match m.poll(monotonic_ns())? {
                Poll::Complete => break,
                Poll::Wait(t) => t,
            };
            wait_once(self.ws, timeout);
            self.ctx.beat(m.tick());
            self.receive(m, Some(stamp))?;
        }
        Ok(self.ctx.running())
    }

    /// Hands every command that arrived to the machine. While a tick is open (`stamp`: its
    /// tracks' stamp) the hop and the tracks-to-command latencies are recorded.
    fn receive(&self, m: &mut WorldMachine, stamp: Option<u64>) -> Result<(), WorldError> {
        for (i, (sub, l)) in self.ports.commands.iter().enumerate() {
            drain(l);
            while let Some(s) = sub.receive().map_err(|e| ipc("commands", &e))? {
                let now = monotonic_ns();
                if stamp.is_some() {
                    let hop = s.header.age_ns(now);
                    self.latency.rec.record_opt(self.latency.hop_command, hop);
                }
                match (m.on_command(CommandIn::decode(i, &s)), stamp) {
                    (Received::Taken, Some(stamp)) => {
                        let e2e = now.saturating_sub(stamp);
                        self.latency
                            .rec
                            .record_opt(self.latency.tracks_to_command, e2e);
                    }
                    (Received::Refused(e), _) => {
                        tracing::warn!("command of robot {i} refused: {e}")
                    }
                    _ => {}
                }
            }
        }
        Ok(())
    }

    /// An episode ended: its record, then the totals, then no more journal (a death between
    /// the first two writes the record twice, never loses it).
    fn end_episode(
        &mut self,
        m: &mut WorldMachine,
        record: &EpisodeRecord,
        run_dir: &Path,
    ) -> Result<(), WorldError> {
        self.write_record(record)?;
        m.settle().save(run_dir)?;
        self.journal.clear()
    }

    /// Appends an episode's record to `records.jsonl`.
    fn write_record(&mut self, record: &EpisodeRecord) -> Result<(), WorldError> {
        let line = serde_json::to_string(record).unwrap_or_default();
        writeln!(self.records, "{line}").map_err(WorldError::io(&self.records_path))
    }
}
