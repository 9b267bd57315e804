//! The per-tick decisions of one robot's MPC service, with no iceoryx2 in them: decoded inputs
//! in (a state, the tracks, an ellipse set, another robot's plan), what to send out. Time is an
//! argument (the pending state's arrival and `now`, monotonic ns), so tests need no sleeping.

use super::fallback::{Fallback, Freshness};
use super::fleet::FleetMemory;
use fonav_ipc::ByTick;
use fonav_mpc::Mpc;
use fonav_safety::Guarded;
use fonav_shared_types::reference::{route_goal, sample_route};
use fonav_shared_types::{
    Command, Controller, Intervention, Observation, ObstacleForecast, Outcome, Plan, Pose,
    Prediction, RobotTask, StaticMap, Track,
};
use glam::DVec2;

/// A controller the MPC service can drive: the [`Controller`] contract, plus the route progress
/// that the robot's base keeps so that a restarted service resumes where its predecessor was.
pub trait Resumable: Controller {
    /// The docking index on the reference path (what the command reports to the base).
    fn docking(&self) -> usize;
    /// Resumes at docking index `docking` of the task given to the last `reset`.
    fn resume_at(&mut self, docking: usize);
}

impl Resumable for Mpc {
    fn docking(&self) -> usize {
        Mpc::docking(self)
    }

    fn resume_at(&mut self, docking: usize) {
        Mpc::resume_at(self, docking);
    }
}

impl<C: Resumable> Resumable for Guarded<C> {
    fn docking(&self) -> usize {
        self.inner().docking()
    }

    fn resume_at(&mut self, docking: usize) {
        self.inner_mut().resume_at(docking);
    }
}

/// A robot's state, decoded.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StateIn {
    /// The world's tick (counts across episodes).
    pub tick: u64,
    /// The episode number within the run.
    pub episode: u32,
    /// The tick within the episode (what the controller is told).
    pub episode_tick: u64,
    /// Measured pose.
    pub pose: Pose,
    /// The command applied over the previous tick (measured speeds).
    pub last: Command,
    /// The robot reached its goal or was taken out of the episode.
    pub done: bool,
    /// The docking index the base kept (0 at an episode's start).
    pub docking: u32,
    /// When the world published it (a restarted world publishes its first tick again).
    pub stamp_ns: u64,
    /// Bit j: robot j's plan of the previous tick is in this tick's fleet (lockstep waits
    /// for those).
    pub fleet: u32,
    /// Bit j: robot j is done with the episode (no stand-in for its missing plans).
    pub finished: u32,
}

/// What is sent for a tick: the plan first (to the other robots), then the command (to the
/// base), so that once the world has every command of tick k, every plan of tick k is queued.
#[derive(Debug, Clone, PartialEq)]
pub struct Answer {
    /// The tick answered.
    pub tick: u64,
    /// The plan, if the controller made one.
    pub plan: Option<Plan>,
    /// The command.
    pub command: Command,
    /// How the command was obtained.
    pub outcome: Outcome,
    /// People planned around with constant velocity (0 unless the prediction is stale).
    pub degraded: usize,
    /// The docking index after this tick.
    pub docking: usize,
    /// What the safety filter did to the command.
    pub safety: Intervention,
    /// Other robots planned around from a stand-in (their plans stopped coming).
    pub stand_ins: usize,
}

/// What a [`Machine::step`] decided.
#[derive(Debug, Clone, PartialEq)]
pub enum Step {
    /// No state waits for an answer; the last tick answered (0 before the first).
    Idle(u64),
    /// A state waits for the ellipses of its tick.
    Waiting,
    /// Send this.
    Send(Answer),
}

/// The state waiting for an answer.
#[derive(Debug, Clone, Copy)]
struct Pending {
    tick: u64,
    episode_tick: u64,
    /// The world's tick at which the episode began.
    start: u64,
    pose: Pose,
    last: Command,
    arrived_ns: u64,
    stamp_ns: u64,
    fleet: u32,
    finished: u32,
}

/// One robot's MPC service logic (see the module docs).
pub struct Machine<C> {
    controller: C,
    task: RobotTask,
    map: StaticMap,
    lockstep: bool,
    ellipse_wait_ns: u64,
    fallback: Fallback,
    forecast: ObstacleForecast,
    forecast_tick: Option<u64>,
    // What this tick plans around: the latest set, or its shifted or constant-velocity stand-in.
    planned: ObstacleForecast,
    // The two latest plans per robot: another robot may already have planned tick k when this
    // one reads the fleet of tick k−1.
    plans: Vec<ByTick<Plan>>,
    // Each robot's latest plan, for a stand-in when its plans stop coming (real time).
    memory: FleetMemory,
    stand_ins: u64,
    fleet: Vec<Plan>,
    // The people of the last two ticks (the world publishes tick k's tracks before its states,
    // so they are here when the state is); the detour around standing people reads them.
    tracks: ByTick<Vec<Track>>,
    no_people: Vec<Track>,
    prediction: Prediction,
    pending: Option<Pending>,
    answered: Option<u64>,
    // The stamp of the state answered last: the same tick stamped anew comes from a world that
    // resumed the episode after its death.
    answered_stamp: u64,
    episode: Option<u32>,
    // A route from a bridge and the episode from which it is the task.
    next_route: Option<(u32, RobotTask)>,
    warned_degraded: bool,
}

impl<C: Resumable> Machine<C> {
    /// A machine for `task` on `map` in a fleet of `robots`, its controller reset for the task.
    /// In real time (`lockstep` false) a state whose ellipses are late is answered
    /// `ellipse_wait_ms` after it arrived, with the latest set the fallback makes fit.
    pub fn new(
        mut controller: C,
        task: RobotTask,
        map: StaticMap,
        robots: u32,
        fallback: Fallback,
        lockstep: bool,
        ellipse_wait_ms: u64,
    ) -> Self {
        controller.reset(&task, &map);
        Self {
            controller,
            task,
            map,
            lockstep,
            ellipse_wait_ns: ellipse_wait_ms.saturating_mul(1_000_000),
            fallback,
            forecast: ObstacleForecast::default(),
            forecast_tick: None,
            planned: ObstacleForecast::default(),
            plans: (0..robots).map(|_| ByTick::default()).collect(),
            memory: FleetMemory::new(robots as usize),
            stand_ins: 0,
            fleet: Vec::with_capacity(robots as usize),
            tracks: ByTick::default(),
            no_people: Vec::new(),
            prediction: Prediction::default(),
            pending: None,
            answered: None,
            answered_stamp: 0,
            episode: None,
            next_route: None,
            warned_degraded: false,
        }
    }

    /// The controller (for inspection).
    pub fn controller(&self) -> &C {
        &self.controller
    }

    /// A state arrived at `arrived_ns`. A new episode, or a tick older than the last answered
    /// or the same one stamped anew (a restarted world), resets the controller and resumes at
    /// the base's docking index; a done robot, or a tick already answered, is not planned.
    pub fn on_state(&mut self, s: &StateIn, arrived_ns: u64) {
        let tick = s.tick;
        let replayed = self
            .answered
            .is_some_and(|a| tick < a || (tick == a && s.stamp_ns != self.answered_stamp));
        if self.episode != Some(s.episode) || replayed {
            // A new task, no plans from the last one, and the progress the base kept (0 at
            // the episode's start). A restarted world goes on from an earlier tick.
            self.episode = Some(s.episode);
            if let Some((_, task)) = self.next_route.take_if(|(e, _)| *e <= s.episode) {
                self.task = task;
            }
            self.answered = None;
            self.controller.reset(&self.task, &self.map);
            self.controller.resume_at(s.docking as usize);
        }
        let start = tick - s.episode_tick.min(tick);
        if !s.done && self.answered.is_none_or(|a| tick > a) {
            self.pending = Some(Pending {
                tick,
                episode_tick: s.episode_tick,
                start,
                pose: s.pose,
                last: s.last,
                arrived_ns,
                stamp_ns: s.stamp_ns,
                fleet: s.fleet,
                finished: s.finished,
            });
        }
    }

    /// A route from outside (the ROS 2 bridge) for the episode `episode` and later: the task
    /// from that episode's first state on, its reference sampled `spacing` apart
    /// (`robot.reference_spacing_m`, as the mission's).
    pub fn on_route(&mut self, episode: u32, route: Vec<DVec2>, spacing: f64) {
        self.next_route = Some((
            episode,
            RobotTask {
                robot_id: self.task.robot_id,
                reference: sample_route(&route, spacing),
                goal: route_goal(&route),
                route,
            },
        ));
    }

    /// The tracks of `tick`, decoded by `fill` into the machine's buffer (refused: not held).
    pub fn on_tracks<E>(
        &mut self,
        tick: u64,
        fill: impl FnOnce(&mut Vec<Track>) -> Result<(), E>,
    ) -> Result<(), E> {
        self.tracks.fill(tick, fill)
    }

    /// The ellipses of `tick`, decoded by `fill`; they count as this tick's only if it succeeds.
    pub fn on_ellipses<E>(
        &mut self,
        tick: u64,
        fill: impl FnOnce(&mut ObstacleForecast) -> Result<(), E>,
    ) -> Result<(), E> {
        fill(&mut self.forecast)?;
        self.forecast_tick = Some(tick);
        Ok(())
    }

    /// Robot `robot`'s plan of `tick`, decoded by `fill` (a robot outside the fleet is ignored).
    pub fn on_plan<E>(
        &mut self,
        robot: usize,
        tick: u64,
        fill: impl FnOnce(&mut Plan) -> Result<(), E>,
    ) -> Result<(), E> {
        let Some(slots) = self.plans.get_mut(robot) else {
            return Ok(());
        };
        slots.fill(tick, fill)?;
        if let Some(p) = slots.get(tick) {
            self.memory.remember(robot, tick, p);
        }
        Ok(())
    }

    /// Fleet stand-ins planned around so far (ticks × robots whose plan was missing).
    pub fn stand_ins(&self) -> u64 {
        self.stand_ins
    }

    /// Plans the pending state if it is due at `now_ns`: in lockstep only with the ellipses of
    /// its tick and every plan its state names; in real time also once `ellipse_wait_ms` have
    /// passed since it arrived, with the plans it holds.
    pub fn step(&mut self, now_ns: u64) -> Step {
        let Some(p) = self.pending else {
            return Step::Idle(self.answered.unwrap_or(0));
        };
        if self.lockstep && !self.fleet_complete(&p) {
            return Step::Waiting;
        }
        let fresh = self.forecast_tick == Some(p.tick);
        let waited_out =
            !self.lockstep && now_ns.saturating_sub(p.arrived_ns) >= self.ellipse_wait_ns;
        if !fresh && !waited_out {
            return Step::Waiting;
        }
        let answer = self.plan(&p);
        self.answered = Some(p.tick);
        self.answered_stamp = p.stamp_ns;
        self.pending = None;
        Step::Send(answer)
    }

    fn plan(&mut self, p: &Pending) -> Answer {
        let tick = p.tick;
        let stand_ins = self.fill_fleet(tick, p.start, p.finished);
        let (people, tracks_tick) = match self.tracks.get(tick) {
            Some(t) => (t, tick),
            None => self
                .tracks
                .get(tick.saturating_sub(1))
                .map_or((&self.no_people, tick), |t| (t, tick - 1)),
        };
        self.planned.clone_from(&self.forecast);
        let freshness = self.fallback.apply(
            tick,
            self.forecast_tick,
            &mut self.planned,
            people,
            tracks_tick,
        );
        let degraded = match freshness {
            Freshness::ConstantVelocity => people.len(),
            Freshness::Fresh | Freshness::Shifted(_) => 0,
        };
        // Once per outage, not once per tick.
        if degraded > 0 && !self.warned_degraded {
            tracing::warn!(
                tick,
                "no prediction newer than {} ticks: constant velocity for {degraded} people",
                self.fallback.stale_ticks
            );
            self.warned_degraded = true;
        } else if degraded == 0 {
            self.warned_degraded = false;
        }
        let obs = Observation {
            tick: p.episode_tick,
            pose: p.pose,
            last_command: p.last,
            people,
            obstacles: &self.planned,
            prediction: &self.prediction,
            fleet: &self.fleet,
            people_age_s: (tick - tracks_tick) as f64 * self.fallback.tick_s,
        };
        let out = self.controller.control(&obs);
        Answer {
            tick,
            plan: out.plan,
            command: out.command,
            outcome: out.outcome,
            safety: out.safety,
            degraded,
            docking: self.controller.docking(),
            stand_ins,
        }
    }

    /// Whether every plan of the previous tick that the state names has arrived (plans from
    /// another host may come after the state).
    fn fleet_complete(&self, p: &Pending) -> bool {
        p.tick <= p.start
            || self
                .plans
                .iter()
                .enumerate()
                .filter(|(j, _)| *j < 32 && p.fleet & (1 << j) != 0)
                .all(|(_, slots)| slots.get(p.tick - 1).is_some())
    }

    /// The fleet as in-process: every plan made at the previous tick, by robot id, none before
    /// the episode's first tick. In real time a robot whose plan of the previous tick is
    /// missing, and that is not `finished`, gets its [`FleetMemory`] stand-in. `clone_from` into
    /// last tick's entries keeps their allocations.
    /// Returns the number of stand-ins.
    fn fill_fleet(&mut self, tick: u64, start: u64, finished: u32) -> usize {
        let (mut used, mut stood_in) = (0, 0);
        for (j, slots) in self.plans.iter().enumerate() {
            if tick <= start {
                break;
            }
            if used == self.fleet.len() {
                self.fleet.push(Plan::default());
            }
            let f = &mut self.fleet[used];
            if let Some(p) = slots.get(tick - 1) {
                f.clone_from(p);
                used += 1;
            } else if !self.lockstep
                && (j >= 32 || finished & (1 << j) == 0)
                && self.memory.stand_in(&self.fallback, j, tick, start, f)
            {
                stood_in += 1;
                used += 1;
            }
        }
        self.fleet.truncate(used);
        self.stand_ins += stood_in as u64;
        stood_in
    }
}

#[cfg(test)]
mod tests;
