//! `fonav-ros2`: the ROS 2 bridge. On a real robot it takes the world process's place: the
//! tracker's people and the base's odometry come in over DDS, become the tracks and the robot
//! state the predictor and the MPC read over iceoryx2, and the MPC's command goes back out as
//! `cmd_vel` every tick — the command when it comes, else the base watchdog's hold, then zero.
//! The plan and the predicted ellipses go out for RViz/Foxglove, and a route on the route
//! topic replaces the mission's. Topics, QoS and frame come from `[ros2]`.
//!
//! - **Real time** (default): a tick every `timing.tick_s` of wall-clock time.
//! - **Lockstep** (`--lockstep`, for tests): each new odometry message opens a tick, and the
//!   bridge waits for its command; a simulator driving the robot then sets the pace.
//!
//! The per-tick logic is [`BridgeMachine`] (no DDS, no iceoryx2); [`msg`] holds the ROS 2
//! message definitions and [`PeopleAdapter`] turns a tracker's message into people.

#![deny(missing_docs)]

mod convert;
mod dds;
mod error;
mod machine;
pub mod msg;
mod people;
mod ports;

pub use convert::{ellipse_markers, plan_path, route_nodes, twist};
pub use error::Ros2Error;
pub use machine::{Arrived, BridgeCounts, BridgeMachine, PeopleSample};
pub use people::{PeopleAdapter, PeopleMsgAdapter, PeopleTracks, PersonIn, Sampled};

use dds::{Dds, Latest};
use fonav_ipc::{
    BaseLatency, NodeArgs, NodeContext, attach, drain, ipc, wait_for_peers, wait_once, waitset,
};
use fonav_shared_types::wire::{ProcessKind, monotonic_ns};
use fonav_shared_types::{ObstacleForecast, Plan};
use iceoryx2::prelude::WaitSet;
use ports::Ports;
use std::time::Duration;

/// How often the loop looks at DDS while it waits (DDS has no iceoryx2 event to wake it).
const DDS_POLL: Duration = Duration::from_millis(2);

/// Route nodes are kept this far apart at least, m (the MPC resamples the route anyway).
const ROUTE_SPACING_M: f64 = 0.25;

/// Arguments of the bridge.
#[derive(Debug, Clone, clap::Args)]
pub struct Ros2Args {
    /// Stop after this much wall-clock time (lockstep: simulated time, ticks × `timing.tick_s`),
    /// seconds (default: until SIGTERM).
    #[arg(long)]
    pub duration_s: Option<f64>,
    /// How long to wait for every service's first heartbeat, seconds.
    #[arg(long, default_value_t = 60.0)]
    pub ready_timeout_s: f64,
    /// Common service arguments.
    #[command(flatten)]
    pub node: NodeArgs,
}

/// The file the bridge's counts go to, in the run directory.
pub const COUNTS_FILE: &str = "ros2.json";

/// Runs the bridge for `people_msgs/msg/People` until SIGTERM or `--duration-s`.
pub fn run(args: &Ros2Args) -> Result<BridgeCounts, Ros2Error> {
    run_with(args, PeopleMsgAdapter)
}

/// Runs the bridge with another tracker's message type.
pub fn run_with<A: PeopleAdapter>(args: &Ros2Args, adapter: A) -> Result<BridgeCounts, Ros2Error> {
    let mut ctx = NodeContext::start(ProcessKind::World, 0, &args.node)?;
    if ctx.mission.tasks.len() != 1 {
        return Err(Ros2Error::Usage(format!(
            "{}: the ROS 2 bridge drives one robot; the mission has {}",
            args.node.run_dir.join("mission.json").display(),
            ctx.mission.tasks.len()
        )));
    }
    let dds = Dds::<A>::open(&ctx.config.ros2)?;
    let ports = Ports::open(&ctx)?;
    let latency = BaseLatency::spawn(&ctx, "ros2")?;
    wait_for_peers(&mut ctx, &ports.heartbeats, 1, args.ready_timeout_s)?;
    let ws = waitset()?;
    let _guard = attach(&ws, &ports.command_listener)?;
    let mut b = Bridge {
        machine: BridgeMachine::new(0, &ctx.config),
        latency,
        ctx,
        ports: &ports,
        ws: &ws,
        dds,
        adapter,
        latest: Latest::default(),
        plan: Plan::default(),
        forecast: ObstacleForecast::default(),
        route: Vec::new(),
        opened_ns: 0,
    };
    if args.node.lockstep {
        b.lockstep(args.duration_s);
    } else {
        b.real_time(args.duration_s);
    }
    let counts = b.machine.counts();
    let path = args.node.run_dir.join(COUNTS_FILE);
    let text = serde_json::to_string_pretty(&counts).unwrap_or_default();
    std::fs::write(&path, text).map_err(|source| Ros2Error::Io { path, source })?;
    Ok(counts)
}

/// Everything the loop drives.
struct Bridge<'a, A: PeopleAdapter> {
    ctx: NodeContext,
    ports: &'a Ports,
    ws: &'a WaitSet<fonav_ipc::Ipc>,
    dds: Dds<A>,
    adapter: A,
    latest: Latest<A::Message>,
    machine: BridgeMachine,
    latency: BaseLatency,
    plan: Plan,
    forecast: ObstacleForecast,
    route: Vec<glam::DVec2>,
    /// When the open tick's tracks went out.
    opened_ns: u64,
}

impl<A: PeopleAdapter> Bridge<'_, A> {
    fn real_time(&mut self, duration_s: Option<f64>) {
        let tick_ns = (self.ctx.config.timing.tick_s.get() * 1e9) as u64;
        let t0 = monotonic_ns();
        let end = duration_s.map(|d| t0 + (d * 1e9) as u64);
        let mut tick = 0u64;
        while self.ctx.running() {
            let scheduled = t0 + tick * tick_ns;
            if end.is_some_and(|e| scheduled >= e) {
                break;
            }
            while monotonic_ns() < scheduled && self.ctx.running() {
                let left = Duration::from_nanos(scheduled.saturating_sub(monotonic_ns()));
                self.wait(left.min(DDS_POLL), tick);
            }
            let late = monotonic_ns().saturating_sub(scheduled);
            self.latency.rec.record_opt(self.latency.tick_jitter, late);
            self.close_tick();
            self.open_tick(tick);
            tick += 1;
        }
        self.close_tick();
    }

    /// Each odometry opens a tick; `duration_s` counts simulated time (ticks × `tick_s`).
    fn lockstep(&mut self, duration_s: Option<f64>) {
        let tick_s = self.ctx.config.timing.tick_s.get();
        let mut seen = 0;
        let mut tick = 0u64;
        while self.ctx.running() && duration_s.is_none_or(|d| (tick as f64) * tick_s < d - 1e-9) {
            while self.latest.odom_count == seen && self.ctx.running() {
                self.wait(DDS_POLL, tick);
            }
            if !self.ctx.running() {
                return;
            }
            seen = self.latest.odom_count;
            self.open_tick(tick);
            while !self.machine.answered() && self.ctx.running() {
                self.wait(DDS_POLL, tick);
            }
            tick += 1;
        }
    }

    /// Waits up to `timeout` for a command, then takes in what DDS has.
    fn wait(&mut self, timeout: Duration, tick: u64) {
        wait_once(self.ws, timeout);
        self.ctx.beat(tick);
        self.dds.poll(&mut self.latest);
        self.receive_commands();
    }

    /// Sends the command of the open tick if the MPC did not (held, or zero).
    fn close_tick(&mut self) {
        if let Some(c) = self.machine.close_tick() {
            self.dds
                .send_cmd_vel(twist(c), monotonic_ns(), &self.ctx.config.ros2.frame_id);
            self.send_plan_and_markers();
        }
    }

    /// Opens `tick`: a new route first, then this tick's tracks and state to the pipeline.
    fn open_tick(&mut self, tick: u64) {
        if let Some(path) = self.latest.route.take() {
            route_nodes(&path, ROUTE_SPACING_M, &mut self.route);
            self.take_route();
        }
        let header = self.ctx.header(tick);
        let now = monotonic_ns();
        let odom = self.latest.odom.as_ref().map(|o| Arrived {
            msg: &o.msg,
            at_ns: o.at_ns,
        });
        let mut people = Vec::new();
        let sample = self.latest.people.as_ref().map(|p| {
            self.adapter
                .for_each_person(&p.msg, &mut |person| people.push(person));
            Arrived {
                msg: PeopleSample {
                    frame: self.adapter.frame(&p.msg),
                    people,
                },
                at_ns: p.at_ns,
            }
        });
        let (state, tracks) = self.machine.open_tick(header, now, odom, sample);
        if let Err(e) = self.ports.publish(header, tracks, state.as_ref()) {
            tracing::warn!("tick {tick} not published: {e}");
        }
        self.opened_ns = monotonic_ns();
    }

    /// Hands the thinned route to the MPC as a new episode's task.
    fn take_route(&mut self) {
        if self.route.len() < 2 {
            tracing::warn!("a route with fewer than two distinct points was ignored");
            return;
        }
        // The MPC samples the reference itself (`robot.reference_spacing_m`), as for a mission.
        self.machine.new_route();
        let header = self.ctx.header(self.machine.tick());
        if let Err(e) = self
            .ports
            .send_route(header, self.machine.episode(), &self.route)
        {
            tracing::warn!("route not handed to the MPC: {e}");
        }
    }

    /// Once the tick's command is out (a large MarkerArray takes milliseconds to publish, and
    /// must not hold up the command), every `ros2.markers_every_ticks`.
    fn send_plan_and_markers(&mut self) {
        let every = self.ctx.config.ros2.markers_every_ticks as u64;
        if !self.machine.tick().is_multiple_of(every) {
            return;
        }
        self.ports.latest_plan(&mut self.plan);
        self.ports.latest_forecast(&mut self.forecast);
        let frame = &self.ctx.config.ros2.frame_id;
        let h = convert::header(monotonic_ns(), frame);
        self.dds.send_plan(
            plan_path(&self.plan, &h),
            ellipse_markers(&self.forecast, &h),
        );
    }

    /// Forwards every command that answers the open tick as it arrives.
    fn receive_commands(&mut self) {
        drain(&self.ports.command_listener);
        loop {
            let msg = match self.ports.command.receive() {
                Ok(Some(s)) => *s,
                Ok(None) => return,
                Err(e) => {
                    tracing::warn!("{}", ipc("receiving commands", &e));
                    return;
                }
            };
            let now = monotonic_ns();
            let lat = &self.latency;
            lat.rec.record_opt(lat.hop_command, msg.header.age_ns(now));
            if let Some(c) = self.machine.on_command(&msg) {
                self.dds
                    .send_cmd_vel(twist(c), now, &self.ctx.config.ros2.frame_id);
                let lat = &self.latency;
                lat.rec
                    .record_opt(lat.tracks_to_command, now.saturating_sub(self.opened_ns));
                self.send_plan_and_markers();
            }
        }
    }
}
