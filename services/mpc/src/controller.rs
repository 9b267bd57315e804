//! The per-robot MPC behind the `Controller` trait: sequential convex programming on Clarabel,
//! warm-started from the shifted previous plan, under a hard deadline on a monotonic clock, with
//! the fallback chain best iterate → shifted previous plan → brake.

use crate::dynamics::{rollout, state_of, State};
use crate::params::MpcParams;
use crate::problem::{build_qp, merit, Layout, TickProblem};
use crate::qp::Qp;
use crate::reference::LocalReference;
use clarabel::solver::SolverStatus;
use fonav_shared_types::reference::Progress;
use fonav_shared_types::{
    Command, ControlOutput, Controller, Observation, Outcome, Plan, Polygon, Pose, ReferenceSample, RobotTask, StaticMap,
};
use std::time::{Duration, Instant};

/// Time kept back from the deadline for rolling out and publishing the plan.
const FINISH_RESERVE: Duration = Duration::from_micros(500);
/// Clarabel's time limit is checked per interior-point iteration; leave room for one.
const QP_OVERSHOOT: Duration = Duration::from_micros(300);
/// Converged when no input moves more than this between iterates (m/s or rad/s).
const STEP_TOLERANCE: f64 = 1e-3;

/// One robot's MPC.
pub struct Mpc {
    p: MpcParams,
    robot_id: u32,
    reference: Vec<ReferenceSample>,
    route_len: usize,
    goal: Pose,
    progress: Progress,
    local: LocalReference,
    statics_all: Vec<Polygon>,
    collision: StaticMap,
    statics: Vec<Polygon>,
    previous: Option<Vec<Command>>,
    warned_inside: bool,
    qp: Qp,
    ubar: Vec<Command>,
    xbar: Vec<State>,
    best_u: Vec<Command>,
    best_x: Vec<State>,
    trial_x: Vec<State>,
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
            statics_all: Vec::new(),
            collision: StaticMap {
                name: String::new(),
                boundary: Polygon::rectangle(glam::DVec2::splat(-1e6), glam::DVec2::splat(1e6)).expect("a valid box"),
                obstacles: Vec::new(),
            },
            statics: Vec::new(),
            previous: None,
            warned_inside: false,
            qp: Qp::default(),
            ubar: Vec::new(),
            xbar: Vec::new(),
            best_u: Vec::new(),
            best_x: Vec::new(),
            trial_x: Vec::new(),
        }
    }

    /// The parameters.
    pub fn params(&self) -> &MpcParams {
        &self.p
    }

    /// Feasible inputs nearest to `u`: each step within the rate limits of the one before.
    fn clamp_inputs(&self, last: Command, u: &mut [Command]) {
        let (p, ts) = (&self.p, self.p.ts);
        let mut prev = last;
        for c in u.iter_mut() {
            c.v = c.v.clamp(prev.v + p.acc_min * ts, prev.v + p.acc_max * ts).clamp(p.v_min, p.v_max);
            c.omega = c.omega.clamp(prev.omega - p.alpha_max * ts, prev.omega + p.alpha_max * ts).clamp(-p.omega_max, p.omega_max);
            prev = *c;
        }
    }

    fn brake(&self, last: Command) -> Command {
        let mut u = [Command::default()];
        self.clamp_inputs(last, &mut u);
        u[0]
    }

    fn plan_of(&self, x: &[State]) -> Plan {
        Plan { robot_id: self.robot_id, states: x.iter().map(|s| Pose::new(s[0], s[1], s[2])).collect() }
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
        self.statics_all = map.obstacles.iter().map(|o| o.inflated(self.p.static_margin)).collect();
        self.collision = map.inflated(self.p.radius);
        self.previous = None;
        self.warned_inside = false;
    }

    fn control(&mut self, obs: &Observation<'_>) -> ControlOutput {
        let started = Instant::now();
        let deadline = started + Duration::from_secs_f64(self.p.deadline);
        let n = self.p.n;
        let pos = obs.pose.position();
        if self.collision.in_obstacle(pos) {
            if !self.warned_inside {
                tracing::warn!(robot = self.robot_id, x = pos.x, y = pos.y, "robot is inside a static obstacle; braking");
                self.warned_inside = true;
            }
            self.previous = None;
            return ControlOutput { command: self.brake(obs.last_command), plan: None, outcome: Outcome::Brake };
        }
        self.progress.update(&self.reference, pos);
        self.local.update(
            &self.reference,
            &self.progress,
            self.route_len,
            pos,
            self.goal.position(),
            self.p.base_speed,
            n,
            self.p.ts,
        );
        // The nearest polygons, recomputed every tick ([EBM2]; [EBM] froze the start's 10).
        self.statics.clear();
        if self.p.static_constraints {
            let mut by_distance: Vec<(f64, usize)> =
                self.statics_all.iter().enumerate().map(|(i, o)| (o.distance(pos), i)).collect();
            by_distance.sort_by(|a, b| a.0.total_cmp(&b.0));
            self.statics.extend(by_distance.iter().take(self.p.max_static).map(|&(_, i)| self.statics_all[i].clone()));
        }
        let fleet: Vec<&Plan> = obs.fleet.iter().filter(|p| p.robot_id != self.robot_id).collect();
        let tp = TickProblem {
            s0: state_of(obs.pose),
            last: obs.last_command,
            local: &self.local,
            forecast: obs.obstacles,
            statics: &self.statics,
            fleet: &fleet,
        };

        // Warm start: the previous solution shifted by one tick, or cruise at v_ref.
        let had_previous = self.previous.is_some();
        self.ubar.clear();
        match &self.previous {
            Some(prev) => {
                self.ubar.extend_from_slice(&prev[1..]);
                self.ubar.push(prev[prev.len() - 1]);
            }
            None => self.ubar.resize(n, Command::new(self.local.v_ref, 0.0)),
        }
        let mut ubar = std::mem::take(&mut self.ubar);
        self.clamp_inputs(obs.last_command, &mut ubar);
        rollout(tp.s0, &ubar, self.p.ts, &mut self.xbar);
        let mut best_merit = merit(&self.p, &tp, &ubar, &self.xbar);
        self.best_u.clone_from(&ubar);
        self.best_x.clone_from(&self.xbar);
        let (mut from_qp, mut converged, mut out_of_time) = (false, false, false);
        let layout = Layout::new(n);
        for _ in 0..self.p.max_iterations {
            let now = Instant::now();
            let Some(left) = deadline.checked_duration_since(now + FINISH_RESERVE + QP_OVERSHOOT) else {
                out_of_time = true;
                break;
            };
            build_qp(&self.p, &tp, &ubar, &self.xbar, &mut self.qp);
            let Some(res) = self.qp.solve(left.as_secs_f64(), self.p.tolerance) else { break };
            if res.status == SolverStatus::MaxTime {
                out_of_time = true;
            }
            if !matches!(res.status, SolverStatus::Solved | SolverStatus::AlmostSolved | SolverStatus::MaxTime | SolverStatus::MaxIterations) {
                break;
            }
            let mut step = 0.0f64;
            for (k, u) in ubar.iter_mut().enumerate() {
                let (v, w) = (res.z[layout.v(k)], res.z[layout.w(k)]);
                step = step.max((v - u.v).abs()).max((w - u.omega).abs());
                *u = Command::new(v, w);
            }
            self.clamp_inputs(obs.last_command, &mut ubar);
            rollout(tp.s0, &ubar, self.p.ts, &mut self.trial_x);
            let m = merit(&self.p, &tp, &ubar, &self.trial_x);
            std::mem::swap(&mut self.xbar, &mut self.trial_x);
            if m <= best_merit {
                best_merit = m;
                self.best_u.clone_from(&ubar);
                self.best_x.clone_from(&self.xbar);
                from_qp = true;
            }
            if out_of_time {
                break;
            }
            if step < STEP_TOLERANCE {
                converged = true;
                break;
            }
        }
        self.ubar = ubar;
        let outcome = match (from_qp, converged, out_of_time) {
            (true, true, _) => Outcome::Solved,
            (true, false, true) => Outcome::DeadlineBestIterate,
            (true, false, false) => Outcome::IterationLimit,
            (false, _, _) if had_previous => Outcome::ShiftedPlan,
            (false, _, _) => Outcome::Brake,
        };
        if outcome == Outcome::Brake {
            self.previous = None;
            return ControlOutput { command: self.brake(obs.last_command), plan: None, outcome };
        }
        let plan = self.plan_of(&self.best_x);
        self.previous = Some(self.best_u.clone());
        ControlOutput { command: self.best_u[0], plan: Some(plan), outcome }
    }
}
