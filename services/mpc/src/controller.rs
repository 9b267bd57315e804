//! The per-robot MPC behind the `Controller` trait: builds each tick's problem, warm-starts SCP
//! from the shifted previous plan under the hard deadline, and falls back best iterate →
//! shifted previous plan → brake.

use crate::crossing;
use crate::decisions::{self, Candidate, Decision};
use crate::detour;
use crate::instance::{Instance, Recorder};
use crate::lane::Lane;
use crate::neighbours::{self, Lean, Neighbours};
use crate::params::MpcParams;
use crate::parked::ParkedFleet;
use crate::problem::{Fleet, TickProblem};
use crate::reference::LocalReference;
use crate::scp::{Workspace, clamp_inputs, scp, solve};
use crate::stall::Stall;
use crate::turn::TurnAround;
use fonav_shared_types::reference::Progress;
use fonav_shared_types::{
    Command, ControlOutput, Controller, Observation, Outcome, Plan, Polygon, Pose, ReferenceSample,
    RobotTask, StaticMap,
};
use std::time::{Duration, Instant};

mod decide;
mod turning;

/// One robot's MPC.
pub struct Mpc {
    p: MpcParams,
    robot_id: u32,
    reference: Vec<ReferenceSample>,
    route_len: usize,
    goal: Pose,
    progress: Progress,
    local: LocalReference,
    /// The map's inflated polygons, the `near` nearest first (reordered in place each tick:
    /// copying the chosen ones out allocated every tick).
    statics: Vec<Polygon>,
    /// Each polygon's distance to the robot, in `statics`' order.
    statics_distance: Vec<f64>,
    near: usize,
    collision: Option<StaticMap>,
    /// The map with obstacles grown by the static margin: where the robot's centre may plan.
    free: Option<StaticMap>,
    previous: Option<Vec<Command>>,
    warned_inside: bool,
    warm: Vec<Command>,
    work: Workspace,
    recorder: Option<Recorder>,
    /// This tick's people with velocities, parked robots and lean.
    neighbours: Neighbours,
    /// The keep-aside lane (the side it took last tick is kept while it has room).
    lane: Lane,
    /// Other robots' last positions, for those that stop planning.
    fleet_memory: ParkedFleet,
    /// Near people: one candidate per decision (go, pass right, pass left, yield).
    candidates: [Candidate; 4],
    /// The decision followed last tick (`None` away from people).
    chosen: Option<Decision>,
    /// A second solve from a fresh warm start, when nearly standing.
    fresh: Candidate,
    /// Where the robot has stood, and for how long (`mpc.stall_decisions_s`).
    stall: Stall,
    /// Whether it is turning in place towards its route (`mpc.turn_around_deg`).
    turn: TurnAround,
}

/// Slower than this, each tick is also solved from a fresh warm start, m/s.
const RESEED_SPEED: f64 = 0.2;

/// The result of re-solving a recorded instance.
#[derive(Debug, Clone, PartialEq)]
pub struct InstanceSolution {
    /// How it was obtained.
    pub outcome: Outcome,
    /// The best inputs.
    pub u: Vec<Command>,
    /// Their merit (the true cost).
    pub merit: f64,
    /// QPs solved.
    pub qps: usize,
    /// Clarabel solvers built (the other QPs updated the kept one).
    pub builds: usize,
}

impl Mpc {
    /// An MPC with these parameters (see [`MpcParams::from_config`]).
    pub fn new(p: MpcParams) -> Self {
        Self {
            p,
            robot_id: 0,
            reference: Vec::new(),
            route_len: 0,
            goal: Pose::default(),
            progress: Progress::new(),
            local: LocalReference::default(),
            statics: Vec::new(),
            statics_distance: Vec::new(),
            near: 0,
            collision: None,
            free: None,
            previous: None,
            warned_inside: false,
            warm: Vec::new(),
            work: Workspace::default(),
            recorder: None,
            neighbours: Neighbours::default(),
            lane: Lane::default(),
            fleet_memory: ParkedFleet::default(),
            candidates: Default::default(),
            chosen: None,
            fresh: Candidate::default(),
            stall: Stall::default(),
            turn: TurnAround::default(),
        }
    }

    /// Clarabel solvers built and QPs solved so far, by every problem it solves (a QP of a new
    /// pattern builds a solver; the others update a kept one).
    pub fn qp_counts(&self) -> (usize, usize) {
        let works = [&self.work, &self.fresh.work]
            .into_iter()
            .chain(self.candidates.iter().map(|c| &c.work));
        works
            .map(Workspace::qp_counts)
            .fold((0, 0), |a, b| (a.0 + b.0, a.1 + b.1))
    }

    /// Records every tick's problem into `recorder` (for benchmarks).
    pub fn with_recorder(mut self, recorder: Recorder) -> Self {
        self.recorder = Some(recorder);
        self
    }

    /// The parameters.
    pub fn params(&self) -> &MpcParams {
        &self.p
    }

    /// Where the robot is docked on its reference path (the index of the closest sample).
    pub fn docking(&self) -> usize {
        self.progress.docking()
    }

    /// Resumes at docking index `docking` of the task given to the last `reset` — what a
    /// restarted MPC service does with the index its robot's base kept, so that on a looping
    /// route it picks up the right lap instead of the first.
    pub fn resume_at(&mut self, docking: usize) {
        self.progress = Progress::at(docking.min(self.reference.len().saturating_sub(1)));
    }

    /// Solves a recorded instance with SCP as `control` would have (same deadline), whatever
    /// `mpc.solver` says: the benches time PANOC with [`Instance::solve_panoc`].
    pub fn solve_instance(&mut self, inst: &Instance) -> InstanceSolution {
        let deadline = Instant::now() + Duration::from_secs_f64(self.p.cfg.deadline_s.get());
        self.warm.clone_from(&inst.warm);
        let (p, warm, work) = (&self.p, &mut self.warm, &mut self.work);
        let outcome = inst.with_problem(|tp| scp(p, tp, deadline, inst.had_previous, warm, work));
        InstanceSolution {
            outcome,
            u: self.work.best_u.clone(),
            merit: self.work.best_merit,
            qps: self.work.qps,
            builds: self.work.builds,
        }
    }

    fn brake(&self, last: Command) -> ControlOutput {
        let mut u = [Command::default()];
        clamp_inputs(&self.p, last, &mut u);
        ControlOutput::new(u[0], None, Outcome::Brake)
    }

    /// The gap-acceptance parameters.
    fn crossing(&self) -> crossing::Crossing {
        crossing::Crossing {
            contact: self.p.contact,
            gap: self.p.cfg.yield_gap_m.get(),
            margin_s: self.p.cfg.yield_margin_s.get(),
            horizon_s: self.p.n as f64 * self.p.ts,
            braking: -self.p.limits.acc_min,
        }
    }

    /// The people standing on the reference and the parked robots, for the standing detour
    /// (none when it is off or there are no static constraints).
    fn standing(&self, obs: &Observation<'_>) -> Vec<detour::Standing> {
        if !self.p.cfg.standing_detour || self.free.is_none() {
            return Vec::new();
        }
        // Who stands was found once this tick, in `observe`.
        let mut standing = detour::standing_people(
            &self.neighbours.standing,
            obs.obstacles,
            self.p.detour_clearance,
        );
        // A parked robot is passed like a person standing: its disc plus the soft margin.
        standing.extend(
            self.neighbours
                .parked
                .iter()
                .map(|&centre| detour::Standing {
                    centre,
                    clearance: self.p.radius + self.p.detour_clearance,
                }),
        );
        standing
    }

    fn select_statics(&mut self, pos: glam::DVec2) {
        // The nearest polygons, recomputed every tick ([EBM2]; [EBM] froze the start's 10).
        self.near = 0;
        if !self.p.cfg.static_constraints {
            return;
        }
        let (polys, dist) = (&mut self.statics, &mut self.statics_distance);
        dist.clear();
        dist.extend(polys.iter().map(|o| o.distance(pos)));
        self.near = self.p.cfg.max_static_obstacles.min(polys.len());
        // A selection sort of the first `near`: a few dozen comparisons per polygon kept.
        for i in 0..self.near {
            let j = (i..dist.len())
                .min_by(|&a, &b| dist[a].total_cmp(&dist[b]))
                .unwrap_or(i);
            polys.swap(i, j);
            dist.swap(i, j);
        }
    }
}

/// The previous solution shifted by one tick, or steering along the reference without one.
fn warm_start(
    prev: Option<&[Command]>,
    tp: &TickProblem<'_>,
    p: &MpcParams,
    out: &mut Vec<Command>,
) {
    out.clear();
    match prev {
        Some(prev) if !prev.is_empty() => {
            out.extend_from_slice(&prev[1..]);
            out.push(prev[prev.len() - 1]);
        }
        _ => tp.local.steer_along(tp.s0, tp.last, p, out),
    }
}

/// Records the problem `tp` (warm start `warm`) for the benchmarks.
fn record(
    rec: &Recorder,
    robot_id: u32,
    obs: &Observation<'_>,
    tp: &TickProblem<'_>,
    warm: &[Command],
    had_previous: bool,
) {
    let inst = Instance {
        robot_id,
        tick: obs.tick,
        s0: tp.s0,
        last: tp.last,
        local: tp.local.clone(),
        forecast: obs.obstacles.clone(),
        statics: tp
            .statics
            .iter()
            .map(|p| p.vertices().iter().map(|v| v.to_array()).collect())
            .collect(),
        fleet: tp.fleet.iter().cloned().collect(),
        warm: warm.to_vec(),
        had_previous,
        neighbours: tp.neighbours.clone(),
    };
    if let Ok(mut r) = rec.lock() {
        r.push(inst);
    }
}

impl Controller for Mpc {
    fn name(&self) -> &str {
        "mpc"
    }

    fn reset(&mut self, task: &RobotTask, map: &StaticMap) {
        self.robot_id = task.robot_id;
        self.reference = task.reference.clone();
        self.route_len = task.route.len();
        self.goal = task.goal;
        self.progress = Progress::new();
        let free = map.inflated(self.p.cfg.static_margin_m.get());
        self.statics = free.obstacles.clone();
        self.free = Some(free);
        self.collision = Some(map.inflated(self.p.radius));
        self.previous = None;
        self.warned_inside = false;
        self.lane.reset();
        self.fleet_memory.clear();
        self.chosen = None;
        for c in &mut self.candidates {
            c.previous = None;
        }
        self.stall = Stall::default();
        self.turn = TurnAround::default();
    }

    fn control(&mut self, obs: &Observation<'_>) -> ControlOutput {
        let deadline = Instant::now() + Duration::from_secs_f64(self.p.cfg.deadline_s.get());
        if let Some(out) = self.inside_obstacle(obs) {
            return out;
        }
        self.local_reference(obs.pose.position());
        self.observe(obs);
        if let Some(out) = self.turn_around(obs) {
            return out;
        }
        let pos = obs.pose.position();
        let standing = self.standing(obs);
        self.select_statics(pos);
        let fleet = Fleet::new(obs.fleet, self.robot_id);
        let stalled = self.stall.update(pos, self.p.stall_ticks);
        if (self.p.cfg.decisions || stalled)
            && self.free.is_some()
            && decisions::people_near(
                &self.local.points,
                &self.neighbours.walkers,
                self.p.keep_aside.far,
            )
        {
            return self.decide(obs, deadline, &standing, fleet);
        }
        self.chosen = None;
        for c in &mut self.candidates {
            c.previous = None;
        }
        let nb = &mut self.neighbours;
        let aside = self.free.as_ref().and_then(|free| {
            self.lane.keep_aside(
                &mut self.local.points,
                &nb.walkers,
                &self.p.keep_aside,
                free,
            )
        });
        // A lane that moved the reference already says where to pass; only without one (nobody
        // near, or no room on either side) do the predicted tangents lean to the right.
        nb.lean = if aside.is_some() {
            Lean::None
        } else {
            Lean::Right
        };
        if let Some(free) = &self.free {
            detour::around_standing(&mut self.local.points, pos, &standing, free);
        }
        if self.p.cfg.gap_acceptance {
            let c = self.crossing();
            if let Some(at) = crossing::yield_point(
                &self.local,
                &self.neighbours.walkers,
                obs.last_command.v,
                &c,
            ) {
                self.local.stop_at(at, c.horizon_s);
            }
        }
        self.solve(obs, deadline, fleet)
    }
}

impl Mpc {
    /// The local reference [`Controller::control`] tracks from `position` this tick (the
    /// docking point moves on first): N + 1 points v_ref·ts apart along the task's reference.
    pub fn local_reference(&mut self, position: glam::DVec2) -> &LocalReference {
        self.progress.update(&self.reference, position);
        self.local.update(
            &self.reference,
            &self.progress,
            self.route_len,
            position,
            self.goal.position(),
            &self.p,
        );
        &self.local
    }

    /// [`Controller::control`], tracking `reference` (N + 1 points and a speed reference) as
    /// given instead of its own: no decisions, keep-aside lane, standing detour or gap
    /// acceptance rewrite it. TEB-MPC's MPC: the band is the reference.
    pub fn control_along(
        &mut self,
        obs: &Observation<'_>,
        reference: &LocalReference,
    ) -> ControlOutput {
        let deadline = Instant::now() + Duration::from_secs_f64(self.p.cfg.deadline_s.get());
        if let Some(out) = self.inside_obstacle(obs) {
            return out;
        }
        self.progress.update(&self.reference, obs.pose.position());
        self.local.clone_from(reference);
        self.observe(obs);
        self.select_statics(obs.pose.position());
        self.chosen = None;
        self.neighbours.lean = Lean::None;
        let fleet = Fleet::new(obs.fleet, self.robot_id);
        self.solve(obs, deadline, fleet)
    }

    /// Brakes (and warns once) when the robot is inside an inflated static obstacle.
    fn inside_obstacle(&mut self, obs: &Observation<'_>) -> Option<ControlOutput> {
        let pos = obs.pose.position();
        if !self.collision.as_ref().is_some_and(|m| m.in_obstacle(pos)) {
            return None;
        }
        if !self.warned_inside {
            tracing::warn!(
                robot = self.robot_id,
                x = pos.x,
                y = pos.y,
                "robot is inside a static obstacle; braking"
            );
            self.warned_inside = true;
        }
        self.previous = None;
        Some(self.brake(obs.last_command))
    }

    /// This tick's people (with velocities, and who stands) and parked robots.
    fn observe(&mut self, obs: &Observation<'_>) {
        let nb = &mut self.neighbours;
        neighbours::from_tracks(obs.people, self.p.ts, &mut nb.walkers);
        neighbours::standing_from_tracks(obs.people, self.p.standing_step, &mut nb.standing);
        self.fleet_memory
            .update(obs.fleet, self.robot_id, &mut nb.parked);
    }

    /// Solves this tick's problem around `self.local` from the shifted previous plan (and,
    /// nearly standing, from a fresh start too), falling back to braking.
    fn solve(
        &mut self,
        obs: &Observation<'_>,
        deadline: Instant,
        fleet: Fleet<'_>,
    ) -> ControlOutput {
        let tp = TickProblem {
            s0: obs.pose,
            last: obs.last_command,
            local: &self.local,
            forecast: obs.obstacles,
            statics: &self.statics[..self.near],
            fleet,
            neighbours: &self.neighbours,
        };
        // Warm start: the previous solution shifted by one tick, or steer along the reference.
        let had_previous = self.previous.is_some();
        warm_start(self.previous.as_deref(), &tp, &self.p, &mut self.warm);
        if let Some(rec) = &self.recorder {
            record(rec, self.robot_id, obs, &tp, &self.warm, had_previous);
        }
        let mut outcome = solve(
            &self.p,
            &tp,
            deadline,
            had_previous,
            &mut self.warm,
            &mut self.work,
        );
        // Nearly standing, the shifted plan may be a local minimum it never leaves (a robot
        // that arrived at a doorway at an angle): solve from a fresh start too, keep the better.
        if had_previous && obs.last_command.v.abs() < RESEED_SPEED {
            let f = &mut self.fresh;
            tp.local.steer_along(tp.s0, tp.last, &self.p, &mut f.warm);
            let o = solve(&self.p, &tp, deadline, false, &mut f.warm, &mut f.work);
            if o != Outcome::Brake
                && (outcome == Outcome::Brake || f.work.best_merit < self.work.best_merit)
            {
                std::mem::swap(&mut self.work, &mut f.work);
                outcome = o;
            }
        }
        if outcome == Outcome::Brake {
            self.previous = None;
            return self.brake(obs.last_command);
        }
        let plan = Plan {
            robot_id: self.robot_id,
            states: self.work.best_x.clone(),
            margin_m: 0.0,
        };
        // Kept in last tick's buffer: a fresh copy would allocate every tick.
        self.previous
            .get_or_insert_with(Vec::new)
            .clone_from(&self.work.best_u);
        ControlOutput::new(self.work.best_u[0], Some(plan), outcome)
    }
}
