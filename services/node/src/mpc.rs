//! One robot's MPC service: its state and the grouper's ellipses in, its command (to the base)
//! and its plan (to the other robots) out. The plan goes out before the command, so that once
//! the world has every command of tick k, every plan of tick k is in the other MPCs' queues —
//! the fleet they see at tick k+1 is exactly the in-process one.

use crate::error::{NodeError, Result, ipc};
use fonav_grouper::{Fallback, Freshness};
use fonav_ipc::ByTick;
use fonav_ipc::ports;
use fonav_ipc::{NodeArgs, NodeContext, attach, drain, read_tracks, wait_once, waitset};
use fonav_latency::LatencyRecorder;
use fonav_mpc::{Mpc, MpcParams};
use fonav_shared_types::wire::{CommandMsg, PlanMsg, ProcessKind, monotonic_ns};
use fonav_shared_types::{Controller, Observation, ObstacleForecast, Plan, Prediction, Track};
use std::time::{Duration, Instant};

/// Arguments of an MPC service.
#[derive(Debug, Clone, clap::Args)]
pub struct MpcArgs {
    /// Which robot of the mission this MPC drives.
    #[arg(long)]
    pub robot_id: u32,
    /// Real-time mode only: how long after its state arrives the MPC waits for the ellipses of
    /// the same tick before it plans with the latest it has, ms.
    #[arg(long, default_value_t = 40)]
    pub ellipse_wait_ms: u64,
    /// Common service arguments.
    #[command(flatten)]
    pub node: NodeArgs,
}

/// Runs one robot's MPC until SIGTERM.
pub fn run(args: &MpcArgs) -> Result<()> {
    let me = args.robot_id;
    let mut ctx = NodeContext::start(ProcessKind::Mpc, me as u16, &args.node)?;
    let robots = ctx.mission.tasks.len() as u32;
    let task = ctx.mission.tasks.get(me as usize).cloned().ok_or_else(|| {
        NodeError::Usage(format!(
            "--robot-id {me}: the mission has {robots} robots (ids 0..{robots})"
        ))
    })?;
    let mut mpc = Mpc::new(MpcParams::from_config(&ctx.config));
    mpc.reset(&task, &ctx.map);
    let (node, prefix) = (&ctx.node, &ctx.prefix);
    let state_ch = ports::robot_state(node, prefix, me)?;
    let state_sub = state_ch.subscriber()?;
    let state_l = state_ch.listener()?;
    let tracks_sub = ports::tracks(node, prefix)?.subscriber()?;
    let ell_ch = ports::ellipses(node, prefix)?;
    let ell_sub = ell_ch.subscriber()?;
    let ell_l = ell_ch.listener()?;
    let cmd_ch = ports::robot_command(node, prefix, me)?;
    let cmd_pub = cmd_ch.publisher()?;
    let cmd_n = cmd_ch.notifier()?;
    let plan_pub = ports::robot_plan(node, prefix, me)?.publisher()?;
    let plan_subs = (0..robots)
        .map(|j| ports::robot_plan(node, prefix, j).and_then(|c| c.subscriber()))
        .collect::<fonav_ipc::Result<Vec<_>>>()?;
    let process = format!("mpc-{me}");
    let rec = LatencyRecorder::builder()
        .stage("mpc_tick", 100.0)
        .stage("hop_state", 1.0)
        .stage("hop_ellipses", 1.0)
        .spawn(&args.node.run_dir, &process)?;
    let (s_mpc, s_hop_state, s_hop_ell) = (
        rec.stage_id("mpc_tick"),
        rec.stage_id("hop_state"),
        rec.stage_id("hop_ellipses"),
    );
    let ws = waitset()?;
    let _g1 = attach(&ws, &state_l)?;
    let _g2 = attach(&ws, &ell_l)?;

    let (mut forecast, mut forecast_tick) = (ObstacleForecast::default(), None::<u64>);
    // What this tick plans around: the latest set, or its shifted or constant-velocity stand-in.
    let mut planned = ObstacleForecast::default();
    let fallback = Fallback::from_config(&ctx.config);
    // The two latest plans per robot: another robot may already have planned tick k when this
    // one reads the fleet of tick k−1.
    let mut plans: Vec<ByTick<Plan>> = (0..robots).map(|_| ByTick::default()).collect();
    let mut fleet: Vec<Plan> = Vec::with_capacity(robots as usize);
    // The people of the last two ticks (the world publishes tick k's tracks before its states,
    // so they are here when the state is); the detour around standing people reads them.
    let mut tracks = ByTick::<Vec<Track>>::default();
    let no_people: Vec<Track> = Vec::new();
    let prediction = Prediction::default();
    // The state waiting for an answer: (tick, episode tick, the episode's first tick, pose,
    // last command, arrival).
    let mut todo = None;
    let mut answered = None::<u64>;
    let mut episode = None::<u32>;
    let mut warned_degraded = false;
    ctx.beat(0);
    while ctx.running() {
        wait_once(&ws, Duration::from_millis(20));
        drain(&state_l);
        drain(&ell_l);
        let now = monotonic_ns();
        while let Some(s) = state_sub
            .receive()
            .map_err(|e| ipc("receiving state", &e))?
        {
            if let Some(id) = s_hop_state {
                rec.record(id, s.header.age_ns(now));
            }
            match s.to_parts() {
                Ok((pose, last, done)) => {
                    let tick = s.header.tick;
                    // A state older than the last one answered: a restarted world replays
                    // the episode its predecessor was in.
                    let replayed = answered.is_some_and(|a| tick < a);
                    if episode != Some(s.episode) || replayed {
                        // A new episode (or this MPC was restarted in one): a new task, no
                        // plans from the last one, and the progress the base kept (0 at the
                        // episode's start).
                        episode = Some(s.episode);
                        // A restarted world goes on from an earlier tick than this MPC saw.
                        answered = None;
                        mpc.reset(&task, &ctx.map);
                        mpc.resume_at(s.docking as usize);
                    }
                    let start = tick - s.episode_tick.min(tick);
                    if !done && answered.is_none_or(|a| tick > a) {
                        todo = Some((tick, s.episode_tick, start, pose, last, Instant::now()));
                    }
                }
                Err(e) => tracing::warn!("state refused: {e}"),
            }
        }
        while let Some(s) = tracks_sub
            .receive()
            .map_err(|e| ipc("receiving tracks", &e))?
        {
            if let Err(e) = tracks.fill(s.header.tick, |t| read_tracks(&s, t)) {
                tracing::warn!("tracks refused: {e}");
            }
        }
        while let Some(s) = ell_sub
            .receive()
            .map_err(|e| ipc("receiving ellipses", &e))?
        {
            if let Some(id) = s_hop_ell {
                rec.record(id, s.header.age_ns(now));
            }
            match s.to_forecast(&mut forecast) {
                Ok(()) => forecast_tick = Some(s.header.tick),
                Err(e) => tracing::warn!("ellipses refused: {e}"),
            }
        }
        for (sub, slots) in plan_subs.iter().zip(plans.iter_mut()) {
            while let Some(s) = sub.receive().map_err(|e| ipc("receiving plans", &e))? {
                if let Err(e) = slots.fill(s.header.tick, |p| s.to_plan(p)) {
                    tracing::warn!("plan refused: {e}");
                }
            }
        }
        let Some((tick, episode_tick, start, pose, last, arrived)) = todo else {
            ctx.beat(answered.unwrap_or(0));
            continue;
        };
        let fresh = forecast_tick == Some(tick);
        let waited_out =
            !args.node.lockstep && arrived.elapsed() >= Duration::from_millis(args.ellipse_wait_ms);
        if !fresh && !waited_out {
            continue;
        }
        let t0 = Instant::now();
        // The fleet as in-process: every plan made at the previous tick, by robot id.
        // `clone_from` into last tick's entries keeps their allocations.
        let mut used = 0;
        let previous = plans
            .iter()
            .filter(|_| tick > start)
            .filter_map(|slots| slots.get(tick - 1));
        for p in previous {
            match fleet.get_mut(used) {
                Some(f) => f.clone_from(p),
                None => fleet.push(p.clone()),
            }
            used += 1;
        }
        fleet.truncate(used);
        let (people, tracks_tick) = match tracks.get(tick) {
            Some(t) => (t, tick),
            None => tracks
                .get(tick.saturating_sub(1))
                .map_or((&no_people, tick), |t| (t, tick - 1)),
        };
        planned.clone_from(&forecast);
        let freshness = fallback.apply(tick, forecast_tick, &mut planned, people, tracks_tick);
        let degraded = match freshness {
            Freshness::ConstantVelocity => people.len(),
            Freshness::Fresh | Freshness::Shifted(_) => 0,
        };
        if degraded > 0 && !warned_degraded {
            tracing::warn!(
                tick,
                "no prediction newer than {} ticks: constant velocity for {degraded} people",
                fallback.stale_ticks
            );
            warned_degraded = true;
        } else if degraded == 0 {
            warned_degraded = false;
        }
        let obs = Observation {
            tick: episode_tick,
            pose,
            last_command: last,
            people,
            obstacles: &planned,
            prediction: &prediction,
            fleet: &fleet,
        };
        let out = mpc.control(&obs);
        let header = ctx.header(tick);
        if let Some(plan) = &out.plan {
            match PlanMsg::from_plan(header, plan) {
                Ok(msg) => {
                    if let Err(e) = plan_pub.send_copy(msg) {
                        tracing::warn!("plan not sent: {e}");
                    }
                }
                Err(e) => tracing::warn!("plan not sent: {e}"),
            }
        }
        cmd_pub
            .send_copy(
                CommandMsg::new(header, me, out.command, out.outcome)
                    .with_degraded(degraded)
                    .with_docking(mpc.docking()),
            )
            .map_err(|e| ipc("sending the command", &e))?;
        if let Err(e) = cmd_n.notify() {
            tracing::warn!("notifying the world: {e}");
        }
        if let Some(id) = s_mpc {
            rec.record_since(id, t0);
        }
        answered = Some(tick);
        todo = None;
        ctx.beat(tick);
    }
    Ok(())
}
