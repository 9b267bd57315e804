//! Per-robot messages: `RobotState` (world → MPC), `PlanMsg` (MPC → fleet) and `CommandMsg`
//! (MPC → world).
//!
//! `PlanMsg` and `CommandMsg` carry a `Msg` suffix because the domain types they mirror are
//! called `Plan` and `Command`, and a service uses both side by side.

use super::{Header, SLOTS, WireError, check_capacity, check_finite, decode_flag};
use crate::domain::{Command, Plan, Pose};
use crate::traits::{Intervention, MpcSolver, Outcome};
use bytemuck::{Pod, Zeroable};
use iceoryx2::prelude::ZeroCopySend;

/// A pose on the wire (the `#[repr(C)]` twin of [`Pose`]).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend, Pod, Zeroable)]
#[type_name("fonav::wire::Pose")]
pub struct WirePose {
    /// x, world metres.
    pub x: f64,
    /// y, world metres.
    pub y: f64,
    /// Heading, radians counter-clockwise from +x.
    pub theta: f64,
}

impl From<Pose> for WirePose {
    fn from(p: Pose) -> Self {
        Self {
            x: p.x,
            y: p.y,
            theta: p.theta,
        }
    }
}

impl From<WirePose> for Pose {
    fn from(p: WirePose) -> Self {
        Pose::new(p.x, p.y, p.theta)
    }
}

impl WirePose {
    fn as_array(&self) -> [f64; 3] {
        [self.x, self.y, self.theta]
    }
}

/// A robot's measured state at a tick (world → that robot's MPC).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend, Pod, Zeroable)]
#[type_name("fonav::wire::RobotState")]
pub struct RobotState {
    /// Tick, stamp, schema, source.
    pub header: Header,
    /// Which robot.
    pub robot_id: u32,
    /// 1 once the robot has reached its goal (or was taken out of the episode), else 0.
    pub done: u32,
    /// Measured pose.
    pub pose: WirePose,
    /// Measured linear speed, m/s.
    pub v: f64,
    /// Measured angular speed, rad/s.
    pub omega: f64,
    /// Episode number within the run (a long run chains episodes; a new number means "new
    /// task: reset"). The header's tick counts across episodes.
    pub episode: u32,
    /// The docking index on the reference path that this robot's MPC last reported (0 at an
    /// episode's start): the base keeps it so that a restarted MPC resumes there rather than
    /// at the start of a route that may loop through the same aisle.
    pub docking: u32,
    /// Tick within the episode (what an in-process controller is told).
    pub episode_tick: u64,
    /// Bit j set: robot j answered the previous tick with a plan, so that plan belongs in this
    /// tick's fleet. An MPC in lockstep waits for exactly these (a plan from another host may
    /// arrive after the state); in real time it plans with what it has.
    pub fleet: u32,
    /// Bit j: robot j is done with the episode, so no plan of it is coming (a robot that
    /// stops sending plans otherwise gets a constant-velocity stand-in).
    pub finished: u32,
}

impl RobotState {
    const MESSAGE: &str = "RobotState";

    /// A state message from domain values.
    pub fn new(header: Header, robot_id: u32, pose: Pose, velocity: Command, done: bool) -> Self {
        Self {
            header,
            robot_id,
            done: u32::from(done),
            pose: pose.into(),
            v: velocity.v,
            omega: velocity.omega,
            episode: 0,
            docking: 0,
            episode_tick: header.tick,
            fleet: 0,
            finished: 0,
        }
    }

    /// The same state, naming the robots whose plans of the previous tick make this tick's
    /// fleet and those done with the episode (bit j = robot j).
    pub fn with_fleet(mut self, fleet: u32, finished: u32) -> Self {
        self.fleet = fleet;
        self.finished = finished;
        self
    }

    /// The same state, carrying the docking index its MPC last reported.
    pub fn with_docking(mut self, docking: u32) -> Self {
        self.docking = docking;
        self
    }

    /// The same state, placed in episode `episode` at its tick `tick`.
    pub fn in_episode(mut self, episode: u32, tick: u64) -> Self {
        self.episode = episode;
        self.episode_tick = tick;
        self
    }

    /// Checks schema, the done flag and finiteness.
    pub fn validate(&self) -> Result<(), WireError> {
        self.header.validate(Self::MESSAGE)?;
        decode_flag(Self::MESSAGE, "done", 0, self.done)?;
        check_finite(Self::MESSAGE, "pose", 0, &self.pose.as_array())?;
        check_finite(Self::MESSAGE, "v/omega", 0, &[self.v, self.omega])
    }

    /// Validates, then returns (pose, measured velocity, done).
    pub fn to_parts(&self) -> Result<(Pose, Command, bool), WireError> {
        self.validate()?;
        Ok((
            self.pose.into(),
            Command::new(self.v, self.omega),
            self.done == 1,
        ))
    }
}

/// A robot's planned poses over the horizon (MPC → the other robots' MPCs).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend, Pod, Zeroable)]
#[type_name("fonav::wire::Plan")]
pub struct PlanMsg {
    /// Tick, stamp, schema, source.
    pub header: Header,
    /// Which robot made it.
    pub robot_id: u32,
    /// Poses used in `states` (N + 1 = [`SLOTS`] for a full plan; fewer for a shorter horizon).
    pub n_states: u32,
    /// `states[..n_states]`, state 0 = now; the rest are zero.
    pub states: [WirePose; SLOTS],
}

impl PlanMsg {
    const MESSAGE: &str = "Plan";

    /// Builds the message from a plan; see [`fill_from_plan`](Self::fill_from_plan).
    pub fn from_plan(header: Header, plan: &Plan) -> Result<Self, WireError> {
        let mut msg = Self::default();
        msg.fill_from_plan(header, plan)?;
        Ok(msg)
    }

    /// Overwrites `self` with `plan`; fails (unchanged) when it has more than [`SLOTS`] states.
    pub fn fill_from_plan(&mut self, header: Header, plan: &Plan) -> Result<(), WireError> {
        check_capacity(Self::MESSAGE, "number of states", plan.states.len(), SLOTS)?;
        self.header = header;
        self.robot_id = plan.robot_id;
        self.n_states = plan.states.len() as u32;
        for (i, dst) in self.states.iter_mut().enumerate() {
            *dst = plan
                .states
                .get(i)
                .copied()
                .map(WirePose::from)
                .unwrap_or_default();
        }
        Ok(())
    }

    /// The used poses (clamped; call [`validate`](Self::validate) first).
    pub fn used_states(&self) -> &[WirePose] {
        &self.states[..(self.n_states as usize).min(SLOTS)]
    }

    /// Checks schema, the state count and finiteness.
    pub fn validate(&self) -> Result<(), WireError> {
        self.header.validate(Self::MESSAGE)?;
        check_capacity(
            Self::MESSAGE,
            "number of states",
            self.n_states as usize,
            SLOTS,
        )?;
        for (i, s) in self.used_states().iter().enumerate() {
            check_finite(Self::MESSAGE, "states", i, &s.as_array())?;
        }
        Ok(())
    }

    /// Validates, then writes the plan into `out`, reusing its state vector. On error `out` is
    /// left untouched.
    pub fn to_plan(&self, out: &mut Plan) -> Result<(), WireError> {
        self.validate()?;
        out.robot_id = self.robot_id;
        out.margin_m = 0.0;
        out.states.clear();
        out.states
            .extend(self.used_states().iter().copied().map(Pose::from));
        Ok(())
    }
}

/// Wire code of a command's [`Outcome`]. Codes are part of the schema: append, never renumber.
pub const fn outcome_code(outcome: Outcome) -> u32 {
    match outcome {
        Outcome::Solved => 0,
        Outcome::IterationLimit => 1,
        Outcome::DeadlineBestIterate => 2,
        Outcome::ShiftedPlan => 3,
        Outcome::Brake => 4,
        Outcome::TurnInPlace => 5,
    }
}

/// The [`Outcome`] of a wire code, or `None` for a code this build does not know.
pub const fn outcome_from_code(code: u32) -> Option<Outcome> {
    Some(match code {
        0 => Outcome::Solved,
        1 => Outcome::IterationLimit,
        2 => Outcome::DeadlineBestIterate,
        3 => Outcome::ShiftedPlan,
        4 => Outcome::Brake,
        5 => Outcome::TurnInPlace,
        _ => return None,
    })
}

/// Wire code of a command's [`Intervention`]. Codes are part of the schema: append, never
/// renumber.
pub const fn intervention_code(safety: Intervention) -> u32 {
    match safety {
        Intervention::None => 0,
        Intervention::Replaced => 1,
        Intervention::Unavoidable => 2,
        Intervention::Evaded => 3,
    }
}

/// The [`Intervention`] of a wire code, or `None` for a code this build does not know.
pub const fn intervention_from_code(code: u32) -> Option<Intervention> {
    Some(match code {
        0 => Intervention::None,
        1 => Intervention::Replaced,
        2 => Intervention::Unavoidable,
        3 => Intervention::Evaded,
        _ => return None,
    })
}

/// Wire code of the [`MpcSolver`] that computed a command. Codes are part of the schema:
/// append, never renumber.
pub const fn solver_code(solver: MpcSolver) -> u32 {
    match solver {
        MpcSolver::ScpClarabel => 0,
        MpcSolver::Panoc => 1,
    }
}

/// The [`MpcSolver`] of a wire code, or `None` for a code this build does not know.
pub const fn solver_from_code(code: u32) -> Option<MpcSolver> {
    Some(match code {
        0 => MpcSolver::ScpClarabel,
        1 => MpcSolver::Panoc,
        _ => return None,
    })
}

/// A robot's command for tick `header.tick` (MPC → world / base controller).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend, Pod, Zeroable)]
#[type_name("fonav::wire::Command")]
pub struct CommandMsg {
    /// Tick k the command answers (the tick of the state it was computed from), stamp, schema,
    /// source.
    pub header: Header,
    /// Which robot it is for.
    pub robot_id: u32,
    /// How it was obtained: [`outcome_code`].
    pub outcome: u32,
    /// People the MPC planned around from a constant-velocity fallback because their
    /// prediction was stale or missing (0 = a fresh prediction for everyone).
    pub degraded: u32,
    /// The MPC's docking index on its reference path, which the base hands back in
    /// [`RobotState::docking`].
    pub docking: u32,
    /// What the safety filter did to the command: [`intervention_code`].
    pub safety: u32,
    /// 1 when this robot's plan of the same tick went out before the command, else 0.
    pub planned: u32,
    /// Other robots planned around from a stand-in because their plans stopped coming.
    pub stand_ins: u32,
    /// The solver that computed it: [`solver_code`] (`mpc.solver`).
    pub solver: u32,
    /// Linear speed, m/s.
    pub v: f64,
    /// Angular speed, rad/s.
    pub omega: f64,
}

impl CommandMsg {
    const MESSAGE: &str = "Command";

    /// A command message from domain values.
    pub fn new(header: Header, robot_id: u32, command: Command, outcome: Outcome) -> Self {
        Self {
            header,
            robot_id,
            outcome: outcome_code(outcome),
            degraded: 0,
            docking: 0,
            safety: intervention_code(Intervention::None),
            planned: 0,
            stand_ins: 0,
            solver: solver_code(MpcSolver::ScpClarabel),
            v: command.v,
            omega: command.omega,
        }
    }

    /// The same command, carrying the MPC's docking index.
    pub fn with_docking(mut self, docking: usize) -> Self {
        self.docking = u32::try_from(docking).unwrap_or(u32::MAX);
        self
    }

    /// The same command, marked as planned with `people` on the constant-velocity fallback.
    pub fn with_degraded(mut self, people: usize) -> Self {
        self.degraded = u32::try_from(people).unwrap_or(u32::MAX);
        self
    }

    /// The same command, marked with what the safety filter did to it.
    pub fn with_safety(mut self, safety: Intervention) -> Self {
        self.safety = intervention_code(safety);
        self
    }

    /// The same command, marked as planned with `robots` stand-ins in its fleet.
    pub fn with_stand_ins(mut self, robots: usize) -> Self {
        self.stand_ins = u32::try_from(robots).unwrap_or(u32::MAX);
        self
    }

    /// The same command, marked with the solver that computed it.
    pub fn with_solver(mut self, solver: MpcSolver) -> Self {
        self.solver = solver_code(solver);
        self
    }

    /// The solver that computed the command.
    pub fn solver(&self) -> Result<MpcSolver, WireError> {
        solver_from_code(self.solver).ok_or(WireError::UnknownCode {
            message: Self::MESSAGE,
            field: "solver",
            index: 0,
            code: self.solver,
        })
    }

    /// The same command, marked as sent after its tick's plan.
    pub fn with_plan_sent(mut self, planned: bool) -> Self {
        self.planned = u32::from(planned);
        self
    }

    /// Checks schema, the outcome, safety and solver codes, the planned flag and finiteness.
    pub fn validate(&self) -> Result<(), WireError> {
        self.to_parts().map(|_| ())
    }

    /// Validates, then returns the command, its outcome and the safety filter's intervention.
    pub fn to_parts(&self) -> Result<(Command, Outcome, Intervention), WireError> {
        self.header.validate(Self::MESSAGE)?;
        let unknown = |field, code| WireError::UnknownCode {
            message: Self::MESSAGE,
            field,
            index: 0,
            code,
        };
        let outcome = outcome_from_code(self.outcome).ok_or(unknown("outcome", self.outcome))?;
        let safety = intervention_from_code(self.safety).ok_or(unknown("safety", self.safety))?;
        solver_from_code(self.solver).ok_or(unknown("solver", self.solver))?;
        decode_flag(Self::MESSAGE, "planned", 0, self.planned)?;
        check_finite(Self::MESSAGE, "v/omega", 0, &[self.v, self.omega])?;
        Ok((Command::new(self.v, self.omega), outcome, safety))
    }
}

#[cfg(test)]
mod tests;
