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
//! `<run dir>/records.jsonl`, and `<run dir>/world.json` gets the run's totals.

#![warn(missing_docs)]

mod ready;
pub mod watchdog;

use fonav_ipc::ipc;
use fonav_ipc::{Error as NodeError, NodeArgs, NodeContext, Result, ports};
use fonav_ipc::{attach, drain, wait_once, waitset};
use fonav_latency::LatencyRecorder;
use fonav_shared_types::wire::{ProcessKind, RobotState, monotonic_ns};
use fonav_shared_types::{Command, Outcome, Track};
use fonav_sim::{Scenario, Stepper, run_seed};
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::time::Duration;
use watchdog::CommandWatchdog;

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
    /// Commands that arrived after their tick was stepped.
    pub late_commands: u64,
    /// True when lockstep.
    pub lockstep: bool,
    /// Times a restarted world of this run resumed from the totals an earlier one saved at the
    /// end of an episode (fault injection).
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
    fn resume_or_new(run_dir: &std::path::Path, lockstep: bool) -> Self {
        let saved = std::fs::read_to_string(run_dir.join("world.json"))
            .ok()
            .and_then(|t| serde_json::from_str::<Self>(&t).ok());
        match saved {
            Some(mut t) => {
                t.resumed += 1;
                tracing::warn!(
                    "resuming after episode {} (tick {}): a previous world of this run died",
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
    fn save(&self, run_dir: &std::path::Path) -> Result<()> {
        let path = run_dir.join("world.json");
        let text = serde_json::to_string_pretty(self).unwrap_or_default();
        std::fs::write(&path, text)
            .map_err(|e| NodeError::Usage(format!("{}: {e}", path.display())))
    }
}

/// Runs the world until its episodes are done (or SIGTERM); returns the totals.
pub fn run(args: &WorldArgs) -> Result<WorldTotals> {
    let mut ctx = NodeContext::start(ProcessKind::World, 0, &args.node)?;
    let scenario = Scenario::load(&args.scenario)
        .map_err(|e| NodeError::Usage(format!("--scenario {}: {e}", args.scenario)))?;
    let config = ctx.config.clone();
    let n = scenario.file.robots.len();
    if n != ctx.mission.tasks.len() {
        return Err(NodeError::Usage(format!(
            "scenario {} has {n} robots, the mission {}",
            args.scenario,
            ctx.mission.tasks.len()
        )));
    }
    let (node, prefix) = (&ctx.node, &ctx.prefix);
    let tracks_ch = ports::tracks(node, prefix)?;
    let tracks_pub = tracks_ch.publisher()?;
    let tracks_n = tracks_ch.notifier()?;
    let mut states = Vec::with_capacity(n);
    let mut commands_in = Vec::with_capacity(n);
    for id in 0..n as u32 {
        let s = ports::robot_state(node, prefix, id)?;
        states.push((s.publisher()?, s.notifier()?));
        let c = ports::robot_command(node, prefix, id)?;
        commands_in.push((c.subscriber()?, c.listener()?));
    }
    let hb_sub = ports::heartbeat(node, prefix)?.subscriber()?;
    let rec = LatencyRecorder::builder()
        .stage("tracks_to_command", 30.0)
        .stage("hop_command", 1.0)
        .stage("tick_jitter", 10.0)
        .spawn(&args.node.run_dir, "world")?;
    let (s_e2e, s_hop, s_jitter) = (
        rec.stage_id("tracks_to_command"),
        rec.stage_id("hop_command"),
        rec.stage_id("tick_jitter"),
    );
    ready::wait_for_peers(&mut ctx, &hb_sub, n, args.ready_timeout_s)?;

    let ws = waitset()?;
    let _guards = commands_in
        .iter()
        .map(|(_, l)| attach(&ws, l))
        .collect::<Result<Vec<_>>>()?;
    let lockstep = args.node.lockstep;
    let tick_ns = (config.timing.tick_s.get() * 1e9) as u64;
    let max_episodes = args.episodes.unwrap_or(if args.duration_s.is_some() {
        u32::MAX
    } else {
        1
    });
    let limit_ticks = args
        .duration_s
        .map(|d| (d / config.timing.tick_s.get()).round() as u64);
    let records_path = args.node.run_dir.join("records.jsonl");
    let mut records = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&records_path)
        .map_err(|e| NodeError::Usage(format!("{}: {e}", records_path.display())))?;
    let mut totals = WorldTotals::resume_or_new(&args.node.run_dir, lockstep);
    // The watchdog counts from zero; what earlier worlds of this run counted is added on save.
    let base = (
        totals.held_commands,
        totals.brake_events,
        totals.braked_ticks,
    );
    let mut tracks = Vec::<Track>::new();
    let mut cmd = vec![Command::default(); n];
    let mut outcome: Vec<Option<Outcome>> = vec![None; n];
    let mut got = vec![false; n];
    let mut watchdog = CommandWatchdog::new(
        n,
        config.timing.tick_s.get(),
        config.deadlines.command_timeout_s.get(),
    );
    // Each robot's docking index as its MPC last reported it: handed back with the state so a
    // restarted MPC resumes where the robot is on its route.
    let mut docking = vec![0u32; n];
    // A resumed world goes on from the ticks and episodes its predecessor finished: the MPCs
    // see a new episode number and start it afresh.
    let (first_global, first_episode) = (totals.ticks, totals.episodes);
    let mut global = first_global;
    let start_ns = monotonic_ns();
    let out_of_time = |g: u64| limit_ticks.is_some_and(|l| g >= l);
    // What `world.json` gets beyond the running counts: the watchdog's (on top of what earlier
    // worlds of this run counted) and the bases' docking indices.
    let settle = |totals: &mut WorldTotals, w: &CommandWatchdog, docking: &[u32]| {
        let c = w.counts();
        totals.held_commands = base.0 + c.held;
        totals.brake_events = base.1 + c.brake_events;
        totals.braked_ticks = base.2 + c.braked;
        totals.docking.clear();
        totals.docking.extend_from_slice(docking);
    };
    'episodes: for ep in first_episode..max_episodes {
        let mut stepper = Stepper::new(&scenario, &config, ep, run_seed(args.node.seed, ep));
        watchdog.reset();
        docking.iter_mut().for_each(|d| *d = 0);
        while !stepper.finished() && ctx.running() {
            let world = stepper.world();
            let scheduled = start_ns + (global - first_global) * tick_ns;
            if !lockstep {
                // Sleep to the tick boundary, taking in late commands meanwhile.
                while monotonic_ns() < scheduled && ctx.running() {
                    let left = scheduled.saturating_sub(monotonic_ns());
                    wait_once(&ws, Duration::from_nanos(left));
                    for (sub, l) in &commands_in {
                        drain(l);
                        while let Some(s) = sub.receive().map_err(|e| ipc("commands", &e))? {
                            let _ = s;
                            totals.late_commands += 1;
                        }
                    }
                }
                if let Some(id) = s_jitter {
                    rec.record(id, monotonic_ns().saturating_sub(scheduled));
                }
            }
            stepper.tracks(&mut tracks);
            let mut msg = tracks_pub.loan().map_err(|e| ipc("loaning tracks", &e))?;
            let header = ctx.header(global);
            let stamp = header.stamp_ns;
            if let Err(e) = msg.payload_mut().fill_from_tracks(header, &tracks) {
                return Err(NodeError::Usage(format!("tracks of tick {global}: {e}")));
            }
            msg.send().map_err(|e| ipc("sending tracks", &e))?;
            let _ = tracks_n.notify();
            for (i, (p, notifier)) in states.iter().enumerate() {
                let s = RobotState::new(
                    ctx.header(global),
                    i as u32,
                    world.robot_pose(i),
                    world.last_command(i),
                    world.is_done(i),
                )
                .in_episode(ep, world.tick())
                .with_docking(docking[i]);
                p.send_copy(s).map_err(|e| ipc("sending a state", &e))?;
                let _ = notifier.notify();
            }
            for i in 0..n {
                got[i] = world.is_done(i);
                cmd[i] = Command::default();
                outcome[i] = None;
            }
            let deadline = scheduled + tick_ns;
            let waited_since = monotonic_ns();
            while got.iter().any(|g| !g) && ctx.running() {
                let now = monotonic_ns();
                if !lockstep && now >= deadline {
                    break;
                }
                if lockstep && now - waited_since > 60_000_000_000 {
                    return Err(NodeError::Timeout(format!(
                        "no command for tick {global} from robots {:?} within 60 s",
                        (0..n).filter(|&i| !got[i]).collect::<Vec<_>>()
                    )));
                }
                let timeout = if lockstep {
                    Duration::from_millis(100)
                } else {
                    Duration::from_nanos(deadline - now)
                };
                wait_once(&ws, timeout);
                ctx.beat(global);
                for (i, (sub, l)) in commands_in.iter().enumerate() {
                    drain(l);
                    while let Some(s) = sub.receive().map_err(|e| ipc("commands", &e))? {
                        let now = monotonic_ns();
                        if let Some(id) = s_hop {
                            rec.record(id, s.header.age_ns(now));
                        }
                        if s.header.tick != global {
                            totals.late_commands += 1;
                            continue;
                        }
                        match s.to_parts() {
                            Ok((c, o)) if !got[i] => {
                                (cmd[i], outcome[i], got[i]) = (c, Some(o), true);
                                totals.degraded_ticks += u64::from(s.degraded > 0);
                                docking[i] = s.docking;
                                if let Some(id) = s_e2e {
                                    rec.record(id, now.saturating_sub(stamp));
                                }
                            }
                            Ok(_) => {}
                            Err(e) => tracing::warn!("command of robot {i} refused: {e}"),
                        }
                    }
                }
            }
            if !ctx.running() {
                break 'episodes;
            }
            totals.missed_commands += got.iter().filter(|g| !**g).count() as u64;
            if !lockstep {
                for i in (0..n).filter(|&i| !world.is_done(i)) {
                    cmd[i] = watchdog
                        .resolve(i, global, got[i].then_some(cmd[i]))
                        .command();
                }
            }
            stepper.step(&cmd, &outcome);
            global += 1;
            totals.ticks += 1;
            ctx.beat(global);
            if out_of_time(global) {
                break;
            }
        }
        let (record, _) = stepper.finish();
        let line = serde_json::to_string(&record).unwrap_or_default();
        writeln!(records, "{line}")
            .map_err(|e| NodeError::Usage(format!("{}: {e}", records_path.display())))?;
        totals.episodes += 1;
        settle(&mut totals, &watchdog, &docking);
        totals.save(&args.node.run_dir)?;
        if out_of_time(global) || !ctx.running() {
            break;
        }
    }
    settle(&mut totals, &watchdog, &docking);
    totals.save(&args.node.run_dir)?;
    Ok(totals)
}
