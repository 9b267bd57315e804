//! The bridge's per-tick logic, free of DDS and iceoryx2 (time is an argument): ROS 2 inputs
//! in, the world's messages (tracks, robot state) out; the MPC's command in, the velocity for
//! `cmd_vel` out, with the base watchdog's semantics when the MPC is silent.

use crate::msg::Odometry;
use crate::people::{PeopleTracks, PersonIn};
use fonav_rt_config::Config;
use fonav_shared_types::watchdog::{BaseAction, CommandWatchdog};
use fonav_shared_types::wire::{CommandMsg, Header, RobotState};
use fonav_shared_types::{Command, Pose, Track};
use glam::DVec2;
use serde::{Deserialize, Serialize};

/// Counts over a run (`ros2.json`), each also warned about as it grows.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct BridgeCounts {
    /// Ticks opened.
    pub ticks: u64,
    /// Ticks whose command came from the MPC.
    pub fresh_commands: u64,
    /// Ticks that held the last command (the MPC was silent, within the timeout).
    pub held: u64,
    /// Ticks that sent a zero command on the timeout.
    pub braked: u64,
    /// Commands for a tick already answered or closed.
    pub late_commands: u64,
    /// Commands refused (bad schema, non-finite, another robot's).
    pub refused_commands: u64,
    /// Ticks without odometry younger than `ros2.max_input_age_s` (no state: the MPC waits).
    pub stale_odom: u64,
    /// Ticks without people younger than `ros2.max_input_age_s` (planned with nobody).
    pub stale_people: u64,
    /// Messages dropped for a frame other than `ros2.frame_id`.
    pub wrong_frame: u64,
    /// Odometry messages and people dropped for a non-finite value.
    pub non_finite: u64,
    /// People left out beyond the wire's capacity (the farthest first).
    pub over_capacity: u64,
    /// People left out for a key repeated within one message.
    pub duplicate_people: u64,
    /// Routes taken from the route topic.
    pub routes: u64,
}

/// Adds `n` to a drop counter, warning when it first passes 1, 10, 100, … (so a broken input
/// is reported without flooding the log at 5 Hz).
fn count(counter: &mut u64, n: u64, what: &str) {
    if n == 0 {
        return;
    }
    let before = *counter;
    *counter += n;
    let decade = |c: u64| if c == 0 { 0 } else { c.ilog10() + 1 };
    if decade(*counter) > decade(before) {
        tracing::warn!("ROS 2 bridge: {what} ({} so far)", *counter);
    }
}

/// An input and when it arrived (monotonic ns).
#[derive(Debug, Clone, Copy)]
pub struct Arrived<T> {
    /// The message.
    pub msg: T,
    /// Arrival time.
    pub at_ns: u64,
}

/// People as a tick sees them: the message's frame and its people.
pub struct PeopleSample<'m, I: IntoIterator<Item = PersonIn<'m>>> {
    /// The message's frame.
    pub frame: &'m str,
    /// Everyone in it.
    pub people: I,
}

/// The bridge's state machine for one robot.
pub struct BridgeMachine {
    robot_id: u32,
    tick_s: f64,
    max_age_ns: u64,
    frame: String,
    people: PeopleTracks,
    watchdog: CommandWatchdog,
    tick: u64,
    answered: bool,
    pose: Option<Pose>,
    docking: u32,
    episode: u32,
    episode_start: u64,
    counts: BridgeCounts,
}

impl BridgeMachine {
    /// A machine for robot `robot_id` with `[timing]`, `[deadlines]` and `[ros2]` of `config`.
    pub fn new(robot_id: u32, config: &Config) -> Self {
        let tick_s = config.timing.tick_s.get();
        Self {
            robot_id,
            tick_s,
            max_age_ns: (config.ros2.max_input_age_s.get() * 1e9) as u64,
            frame: config.ros2.frame_id.clone(),
            people: PeopleTracks::new(),
            watchdog: CommandWatchdog::new(1, tick_s, config.deadlines.command_timeout_s.get()),
            tick: 0,
            answered: true,
            pose: None,
            docking: 0,
            episode: 0,
            episode_start: 0,
            counts: BridgeCounts::default(),
        }
    }

    /// The open (or next) tick.
    pub fn tick(&self) -> u64 {
        self.tick
    }

    /// Whether the open tick's command has gone out.
    pub fn answered(&self) -> bool {
        self.answered
    }

    /// The episode the robot states carry (a new route starts the next).
    pub fn episode(&self) -> u32 {
        self.episode
    }

    /// The counts so far (watchdog counts included).
    pub fn counts(&self) -> BridgeCounts {
        let w = self.watchdog.counts();
        BridgeCounts {
            held: w.held,
            braked: w.braked,
            ..self.counts
        }
    }

    /// A new route was taken: a new task for the MPC (a new episode from the route's start).
    pub fn new_route(&mut self) {
        self.episode += 1;
        self.episode_start = self.tick;
        self.docking = 0;
        self.counts.routes += 1;
    }

    /// Opens tick `header.tick` at `now_ns` with the latest inputs: returns the robot's state
    /// (none without fresh odometry in the right frame) and this tick's tracks (none without
    /// fresh people).
    pub fn open_tick<'m, I: IntoIterator<Item = PersonIn<'m>>>(
        &mut self,
        header: Header,
        now_ns: u64,
        odom: Option<Arrived<&Odometry>>,
        people: Option<Arrived<PeopleSample<'m, I>>>,
    ) -> (Option<RobotState>, &[Track]) {
        self.tick = header.tick;
        self.answered = false;
        self.counts.ticks += 1;
        let max_age = self.max_age_ns;
        let fresh = |at_ns: u64| now_ns.saturating_sub(at_ns) <= max_age;
        let state = match odom {
            Some(o) if fresh(o.at_ns) => self.state(header, o.msg),
            _ => {
                count(
                    &mut self.counts.stale_odom,
                    1,
                    "a tick without fresh odometry",
                );
                None
            }
        };
        if let Some(s) = &state {
            self.pose = Some(s.pose.into());
        }
        let robot = self.pose.map_or(DVec2::ZERO, |p| p.position());
        match people {
            Some(p) if fresh(p.at_ns) && p.msg.frame == self.frame => {
                let s = self.people.sample(p.msg.people, robot, self.tick_s);
                count(
                    &mut self.counts.non_finite,
                    s.non_finite as u64,
                    "people with a non-finite value dropped",
                );
                count(
                    &mut self.counts.duplicate_people,
                    s.duplicate as u64,
                    "people with a key repeated in one message dropped",
                );
                count(
                    &mut self.counts.over_capacity,
                    s.over_capacity as u64,
                    "people beyond the wire's capacity left out",
                );
            }
            p => {
                if p.is_some_and(|p| fresh(p.at_ns)) {
                    count(
                        &mut self.counts.wrong_frame,
                        1,
                        "people in a frame other than ros2.frame_id dropped",
                    );
                } else {
                    count(
                        &mut self.counts.stale_people,
                        1,
                        "a tick without fresh people",
                    );
                }
                self.people.clear();
            }
        }
        (state, self.people.tracks())
    }

    fn state(&mut self, header: Header, o: &Odometry) -> Option<RobotState> {
        if o.header.frame_id != self.frame {
            count(
                &mut self.counts.wrong_frame,
                1,
                "odometry in a frame other than ros2.frame_id dropped",
            );
            return None;
        }
        let p = &o.pose.pose;
        let pose = Pose::new(p.position.x, p.position.y, p.orientation.yaw());
        // The twist is in the body frame (child_frame_id): x forward, z counter-clockwise.
        let vel = Command::new(o.twist.twist.linear.x, o.twist.twist.angular.z);
        if ![pose.x, pose.y, pose.theta, vel.v, vel.omega]
            .iter()
            .all(|v| v.is_finite())
        {
            count(
                &mut self.counts.non_finite,
                1,
                "odometry with a non-finite value dropped",
            );
            return None;
        }
        let episode_tick = header.tick - self.episode_start.min(header.tick);
        Some(
            RobotState::new(header, self.robot_id, pose, vel, false)
                .with_docking(self.docking)
                .in_episode(self.episode, episode_tick),
        )
    }

    /// The MPC's command: the velocity to send now, if it answers the open tick.
    pub fn on_command(&mut self, msg: &CommandMsg) -> Option<Command> {
        let cmd = match msg.to_parts() {
            Ok((cmd, _, _)) if msg.robot_id == self.robot_id => cmd,
            _ => {
                count(&mut self.counts.refused_commands, 1, "a command refused");
                return None;
            }
        };
        if msg.header.tick != self.tick || self.answered {
            count(
                &mut self.counts.late_commands,
                1,
                "a command for a closed tick ignored",
            );
            return None;
        }
        self.answered = true;
        self.docking = msg.docking;
        self.counts.fresh_commands += 1;
        Some(self.watchdog.resolve(0, self.tick, Some(cmd)).command())
    }

    /// Closes the open tick: the velocity to send when the MPC did not answer it (the last
    /// command while younger than `deadlines.command_timeout_s`, then zero).
    pub fn close_tick(&mut self) -> Option<Command> {
        if std::mem::replace(&mut self.answered, true) {
            return None;
        }
        Some(match self.watchdog.resolve(0, self.tick, None) {
            a @ (BaseAction::Held(_) | BaseAction::Brake) => a.command(),
            BaseAction::Fresh(c) => c,
        })
    }
}

#[cfg(test)]
mod tests;
