//! The bridge's iceoryx2 side: what the world publishes (tracks, robot 0's state), what it
//! reads (robot 0's commands, heartbeats), plus the plan and ellipses it shows to ROS 2 and the
//! route it hands to the MPC.

use crate::error::Ros2Error;
use fonav_ipc::ports::{self, Channel, Ipc};
use fonav_ipc::{NodeContext, ipc};
use fonav_shared_types::wire::{
    CommandMsg, EllipseSet, Header, Heartbeat, PlanMsg, RobotState, RouteMsg, Tracks,
};
use fonav_shared_types::{ObstacleForecast, Plan, Track};
use glam::DVec2;
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;

/// The bridge's ports (robot 0).
pub struct Ports {
    /// Kept open for the whole run, as its publisher's service.
    _tracks: Channel<Tracks>,
    tracks: Publisher<Ipc, Tracks, ()>,
    tracks_notifier: Notifier<Ipc>,
    state: Publisher<Ipc, RobotState, ()>,
    state_notifier: Notifier<Ipc>,
    route: Publisher<Ipc, RouteMsg, ()>,
    /// The MPC's commands.
    pub command: Subscriber<Ipc, CommandMsg, ()>,
    /// Their wake-up.
    pub command_listener: Listener<Ipc>,
    plan: Subscriber<Ipc, PlanMsg, ()>,
    ellipses: Subscriber<Ipc, EllipseSet, ()>,
    /// Every process's heartbeat (the start barrier).
    pub heartbeats: Subscriber<Ipc, Heartbeat, ()>,
}

impl Ports {
    /// Opens every port.
    pub fn open(ctx: &NodeContext) -> Result<Self, Ros2Error> {
        let (node, prefix) = (&ctx.node, &ctx.prefix);
        let tracks = ports::tracks(node, prefix)?;
        let state = ports::robot_state(node, prefix, 0)?;
        let command = ports::robot_command(node, prefix, 0)?;
        Ok(Self {
            tracks: tracks.publisher()?,
            tracks_notifier: tracks.notifier()?,
            _tracks: tracks,
            state: state.publisher()?,
            state_notifier: state.notifier()?,
            route: ports::robot_route(node, prefix, 0)?.publisher()?,
            command: command.subscriber()?,
            command_listener: command.listener()?,
            plan: ports::robot_plan(node, prefix, 0)?.subscriber()?,
            ellipses: ports::ellipses(node, prefix)?.subscriber()?,
            heartbeats: ports::heartbeat(node, prefix)?.subscriber()?,
        })
    }

    /// Publishes a tick's tracks, then its state (as the world does: tracks first, so the MPC
    /// has them when the state wakes it).
    pub fn publish(
        &self,
        header: Header,
        tracks: &[Track],
        state: Option<&RobotState>,
    ) -> Result<(), Ros2Error> {
        let mut msg = self.tracks.loan().map_err(|e| ipc("loaning tracks", &e))?;
        msg.payload_mut()
            .fill_from_tracks(header, tracks)
            .map_err(|e| Ros2Error::Usage(format!("tracks of tick {}: {e}", header.tick)))?;
        msg.send().map_err(|e| ipc("sending tracks", &e))?;
        let _ = self.tracks_notifier.notify();
        if let Some(s) = state {
            self.state
                .send_copy(*s)
                .map_err(|e| ipc("sending the state", &e))?;
            let _ = self.state_notifier.notify();
        }
        Ok(())
    }

    /// Hands `route` to the MPC for `episode`.
    pub fn send_route(
        &self,
        header: Header,
        episode: u32,
        route: &[DVec2],
    ) -> Result<(), Ros2Error> {
        let mut msg = self.route.loan().map_err(|e| ipc("loaning a route", &e))?;
        msg.payload_mut()
            .fill_from_route(header, 0, episode, route)
            .map_err(|e| Ros2Error::Usage(format!("route: {e}")))?;
        msg.send().map_err(|e| ipc("sending a route", &e))?;
        Ok(())
    }

    /// The MPC's latest plan into `out` (unchanged when none came or it was refused).
    pub fn latest_plan(&self, out: &mut Plan) {
        while let Ok(Some(s)) = self.plan.receive() {
            if let Err(e) = s.to_plan(out) {
                tracing::warn!("plan refused: {e}");
            }
        }
    }

    /// The grouper's latest ellipses into `out` (unchanged when none came or refused).
    pub fn latest_forecast(&self, out: &mut ObstacleForecast) {
        while let Ok(Some(s)) = self.ellipses.receive() {
            if let Err(e) = s.to_forecast(out) {
                tracing::warn!("ellipses refused: {e}");
            }
        }
    }
}
