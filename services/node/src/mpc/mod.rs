//! One robot's MPC service: its state and the grouper's ellipses in, its command (to the base)
//! and its plan (to the other robots) out. The plan goes out before the command, so that once
//! the world has every command of tick k, every plan of tick k is in the other MPCs' queues —
//! the fleet they see at tick k+1 is exactly the in-process one.
//!
//! The decisions are the [`Machine`]'s; this module is the iceoryx2 loop around it.

mod fallback;
mod fleet;
mod machine;

pub use fallback::{Fallback, Freshness};
pub use machine::{Answer, Machine, Resumable, StateIn, Step};

use crate::error::{NodeError, Result, ipc};
use fonav_ipc::{
    Ipc, NodeArgs, NodeContext, attach, drain, ports, read_tracks, wait_once, waitset,
};
use fonav_latency::{LatencyRecorder, StageId};
use fonav_mpc::{Mpc, MpcParams};
use fonav_safety::{Guarded, SafetyFilter};
use fonav_shared_types::wire::{
    CommandMsg, EllipseSet, PlanMsg, ProcessKind, RobotState, RouteMsg, Tracks, WireError,
    monotonic_ns,
};
use iceoryx2::port::{
    listener::Listener, notifier::Notifier, publisher::Publisher, subscriber::Subscriber,
};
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
    let mpc = Mpc::new(MpcParams::from_config(&ctx.config));
    let mpc = Guarded::new(mpc, SafetyFilter::from_config(&ctx.config));
    let filtered = ctx.config.safety.enabled;
    let fallback = Fallback::from_config(&ctx.config);
    let (lockstep, wait_ms) = (args.node.lockstep, args.ellipse_wait_ms);
    let map = ctx.map.clone();
    let spacing = ctx.config.robot.reference_spacing_m.get();
    let mut machine = Machine::new(mpc, task, map, robots, fallback, lockstep, wait_ms);
    let ports = Ports::open(&ctx, me, robots)?;
    let lat = Latency::spawn(&ctx, &args.node, &format!("mpc-{me}"))?;
    let ws = waitset()?;
    let _g1 = attach(&ws, &ports.state_l)?;
    let _g2 = attach(&ws, &ports.ell_l)?;
    ctx.beat(0);
    let mut warned_stand_ins = 0;
    while ctx.running() {
        wait_once(&ws, Duration::from_millis(20));
        drain(&ports.state_l);
        drain(&ports.ell_l);
        ports.receive(&mut machine, &lat, spacing)?;
        let t0 = Instant::now();
        match machine.step(monotonic_ns()) {
            Step::Idle(answered) => ctx.beat(answered),
            // No heartbeat while a state waits, as before the split.
            Step::Waiting => {}
            Step::Send(a) => {
                ports.send(&ctx, me, &a)?;
                let n = machine.stand_ins();
                if n > warned_stand_ins && (n == 1 || n.is_power_of_two()) {
                    tracing::warn!(
                        tick = a.tick,
                        "{n} fleet plans stood in for so far: another robot's plans stopped coming"
                    );
                    warned_stand_ins = n;
                }
                lat.rec.record_since_opt(lat.mpc, t0);
                if filtered && let Some(stage) = lat.safety {
                    lat.rec
                        .record_duration(stage, machine.controller().last_filter_time());
                }
                ctx.beat(a.tick);
            }
        }
    }
    tracing::info!(stand_ins = machine.stand_ins(), "MPC stopped");
    Ok(())
}

/// Budget of the safety filter, ms: a small share of the tick's 0.1 s solve deadline (it runs
/// after the solve, inside the same tick).
const SAFETY_BUDGET_MS: f64 = 1.0;

/// The latency stages this service reports, their budgets from the config.
struct Latency {
    rec: LatencyRecorder,
    mpc: Option<StageId>,
    /// The safety filter's share of the tick.
    safety: Option<StageId>,
    hop_state: Option<StageId>,
    hop_ellipses: Option<StageId>,
}

impl Latency {
    fn spawn(ctx: &NodeContext, args: &NodeArgs, process: &str) -> Result<Self> {
        let (tick_ms, hop_ms) = (
            ctx.config.mpc.deadline_s.ms(),
            ctx.config.deadlines.hop_s.ms(),
        );
        let rec = LatencyRecorder::builder()
            .stage("mpc_tick", tick_ms)
            .stage("safety_filter", SAFETY_BUDGET_MS)
            .stage("hop_state", hop_ms)
            .stage("hop_ellipses", hop_ms)
            .spawn(&args.run_dir, process)?;
        Ok(Self {
            mpc: rec.stage_id("mpc_tick"),
            safety: rec.stage_id("safety_filter"),
            hop_state: rec.stage_id("hop_state"),
            hop_ellipses: rec.stage_id("hop_ellipses"),
            rec,
        })
    }
}

/// One robot's MPC ports.
struct Ports {
    state_sub: Subscriber<Ipc, RobotState, ()>,
    state_l: Listener<Ipc>,
    tracks_sub: Subscriber<Ipc, Tracks, ()>,
    ell_sub: Subscriber<Ipc, EllipseSet, ()>,
    ell_l: Listener<Ipc>,
    cmd_pub: Publisher<Ipc, CommandMsg, ()>,
    cmd_n: Notifier<Ipc>,
    plan_pub: Publisher<Ipc, PlanMsg, ()>,
    /// Every robot's plans, this one's included (the controller skips its own by id).
    plan_subs: Vec<Subscriber<Ipc, PlanMsg, ()>>,
    /// Routes from a bridge (none in a simulated run).
    route_sub: Subscriber<Ipc, RouteMsg, ()>,
}

impl Ports {
    fn open(ctx: &NodeContext, me: u32, robots: u32) -> Result<Self> {
        let (node, prefix) = (&ctx.node, &ctx.prefix);
        let state_ch = ports::robot_state(node, prefix, me)?;
        let ell_ch = ports::ellipses(node, prefix)?;
        let cmd_ch = ports::robot_command(node, prefix, me)?;
        Ok(Self {
            state_sub: state_ch.subscriber()?,
            state_l: state_ch.listener()?,
            tracks_sub: ports::tracks(node, prefix)?.subscriber()?,
            ell_sub: ell_ch.subscriber()?,
            ell_l: ell_ch.listener()?,
            cmd_pub: cmd_ch.publisher()?,
            cmd_n: cmd_ch.notifier()?,
            plan_pub: ports::robot_plan(node, prefix, me)?.publisher()?,
            plan_subs: (0..robots)
                .map(|j| ports::robot_plan(node, prefix, j).and_then(|c| c.subscriber()))
                .collect::<fonav_ipc::Result<Vec<_>>>()?,
            route_sub: ports::robot_route(node, prefix, me)?.subscriber()?,
        })
    }

    /// Hands everything queued to the machine: a route, states, tracks, ellipses, plans (the
    /// route first: it was sent before the first state of its episode).
    fn receive(&self, m: &mut Machine<Guarded<Mpc>>, lat: &Latency, spacing: f64) -> Result<()> {
        let now = monotonic_ns();
        while let Some(s) = self
            .route_sub
            .receive()
            .map_err(|e| ipc("receiving a route", &e))?
        {
            let mut route = Vec::new();
            match s.to_route(&mut route) {
                Ok(episode) => m.on_route(episode, route, spacing),
                Err(e) => tracing::warn!("route refused: {e}"),
            }
        }
        while let Some(s) = self
            .state_sub
            .receive()
            .map_err(|e| ipc("receiving state", &e))?
        {
            lat.rec.record_opt(lat.hop_state, s.header.age_ns(now));
            match decode_state(&s) {
                Ok(state) => m.on_state(&state, monotonic_ns()),
                Err(e) => tracing::warn!("state refused: {e}"),
            }
        }
        while let Some(s) = self
            .tracks_sub
            .receive()
            .map_err(|e| ipc("receiving tracks", &e))?
        {
            if let Err(e) = m.on_tracks(s.header.tick, |t| read_tracks(&s, t)) {
                tracing::warn!("tracks refused: {e}");
            }
        }
        while let Some(s) = self
            .ell_sub
            .receive()
            .map_err(|e| ipc("receiving ellipses", &e))?
        {
            lat.rec.record_opt(lat.hop_ellipses, s.header.age_ns(now));
            if let Err(e) = m.on_ellipses(s.header.tick, |f| s.to_forecast(f)) {
                tracing::warn!("ellipses refused: {e}");
            }
        }
        for (j, sub) in self.plan_subs.iter().enumerate() {
            while let Some(s) = sub.receive().map_err(|e| ipc("receiving plans", &e))? {
                if let Err(e) = m.on_plan(j, s.header.tick, |p| s.to_plan(p)) {
                    tracing::warn!("plan refused: {e}");
                }
            }
        }
        Ok(())
    }

    /// The plan first, then the command (see the module docs).
    fn send(&self, ctx: &NodeContext, me: u32, a: &Answer) -> Result<()> {
        let header = ctx.header(a.tick);
        if let Some(plan) = &a.plan {
            match PlanMsg::from_plan(header, plan) {
                Ok(msg) => {
                    if let Err(e) = self.plan_pub.send_copy(msg) {
                        tracing::warn!("plan not sent: {e}");
                    }
                }
                Err(e) => tracing::warn!("plan not sent: {e}"),
            }
        }
        let cmd = CommandMsg::new(header, me, a.command, a.outcome)
            .with_degraded(a.degraded)
            .with_docking(a.docking)
            .with_safety(a.safety)
            .with_plan_sent(a.plan.is_some())
            .with_stand_ins(a.stand_ins)
            .with_solver(ctx.config.mpc.solver);
        self.cmd_pub
            .send_copy(cmd)
            .map_err(|e| ipc("sending the command", &e))?;
        if let Err(e) = self.cmd_n.notify() {
            tracing::warn!("notifying the world: {e}");
        }
        Ok(())
    }
}

/// A state message as the machine takes it.
fn decode_state(s: &RobotState) -> Result<StateIn, WireError> {
    let (pose, last, done) = s.to_parts()?;
    Ok(StateIn {
        tick: s.header.tick,
        episode: s.episode,
        episode_tick: s.episode_tick,
        pose,
        last,
        done,
        docking: s.docking,
        stamp_ns: s.header.stamp_ns,
        fleet: s.fleet,
        finished: s.finished,
    })
}
