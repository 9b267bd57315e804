//! The SCP loop: QPs from the warm start until convergence, the iteration limit or the deadline,
//! keeping the best iterate by its true merit.

use crate::cost::merit;
use crate::dynamics::rollout;
use crate::params::MpcParams;
use crate::problem::{Layout, TickProblem, build_qp};
use crate::qp::Qp;
use crate::slots::Slots;
use clarabel::solver::SolverStatus;
use fonav_rt_config::MpcSolver;
use fonav_shared_types::{Command, Outcome, Pose};
use std::time::{Duration, Instant};

/// Time kept back from the deadline for rolling out and publishing the plan.
const FINISH_RESERVE: Duration = Duration::from_micros(500);
/// Clarabel checks its time limit once per interior-point iteration; leave room for one.
const QP_OVERSHOOT: Duration = Duration::from_micros(300);
/// Converged when no input moves more than this between iterates (m/s or rad/s).
const STEP_TOLERANCE: f64 = 1e-3;

/// Buffers the SCP loop reuses between ticks, and its results.
#[derive(Debug, Default)]
pub struct Workspace {
    qp: Qp,
    slots: Slots,
    xbar: Vec<Pose>,
    trial_x: Vec<Pose>,
    /// The best inputs found.
    pub best_u: Vec<Command>,
    /// Their roll-out, x_0 … x_N.
    pub best_x: Vec<Pose>,
    /// Merit of the best iterate.
    pub best_merit: f64,
    /// QPs solved in the last call.
    pub qps: usize,
    /// Clarabel solvers built in the last call (a QP whose pattern is new builds one).
    pub builds: usize,
}

impl Workspace {
    /// Starts a solve from the (clamped) warm start `u`: it is the best iterate so far.
    pub(crate) fn keep_warm(&mut self, p: &MpcParams, tp: &TickProblem<'_>, u: &[Command]) {
        self.qps = 0;
        self.builds = 0;
        rollout(tp.s0, u, p.ts, &mut self.xbar);
        self.best_merit = merit(p, tp, u, &self.xbar);
        store(&mut self.best_u, &mut self.best_x, u, &self.xbar);
    }

    /// Keeps `u` as the best iterate if its merit is no worse; whether it was kept.
    pub(crate) fn offer(&mut self, p: &MpcParams, tp: &TickProblem<'_>, u: &[Command]) -> bool {
        rollout(tp.s0, u, p.ts, &mut self.trial_x);
        let m = merit(p, tp, u, &self.trial_x);
        if m > self.best_merit {
            return false;
        }
        self.best_merit = m;
        store(&mut self.best_u, &mut self.best_x, u, &self.trial_x);
        true
    }

    /// Clarabel solvers built and QPs solved so far.
    pub fn qp_counts(&self) -> (usize, usize) {
        (self.qp.builds(), self.qp.solves())
    }
}

/// Copies `u` and its roll-out `x` into the best-iterate buffers (no allocation once warm).
fn store(best_u: &mut Vec<Command>, best_x: &mut Vec<Pose>, u: &[Command], x: &[Pose]) {
    best_u.clear();
    best_u.extend_from_slice(u);
    best_x.clear();
    best_x.extend_from_slice(x);
}

/// Feasible inputs nearest to `u`: each step within the rate limits of the one before.
pub fn clamp_inputs(p: &MpcParams, last: Command, u: &mut [Command]) {
    let mut prev = last;
    for c in u.iter_mut() {
        *c = p.limits.clamp(*c, prev, p.ts);
        prev = *c;
    }
}

/// Solves the tick with the configured `mpc.solver` (see [`scp`] and [`crate::panoc`]).
pub(crate) fn solve(
    p: &MpcParams,
    tp: &TickProblem<'_>,
    deadline: Instant,
    had_previous: bool,
    ubar: &mut [Command],
    w: &mut Workspace,
) -> Outcome {
    match p.cfg.solver {
        MpcSolver::ScpClarabel => scp(p, tp, deadline, had_previous, ubar, w),
        MpcSolver::Panoc => crate::panoc::panoc(p, tp, deadline, had_previous, ubar, w),
    }
}

/// Runs SCP from the warm start `ubar` (overwritten with the last iterate); the best iterate
/// ends in `w.best_u` / `w.best_x`. `had_previous` says whether the warm start is a real
/// (shifted) plan, which decides the fallback when no QP helps.
pub fn scp(
    p: &MpcParams,
    tp: &TickProblem<'_>,
    deadline: Instant,
    had_previous: bool,
    ubar: &mut [Command],
    w: &mut Workspace,
) -> Outcome {
    w.qps = 0;
    let built = w.qp.builds();
    w.slots.new_tick(p.n, p.n_crit);
    clamp_inputs(p, tp.last, ubar);
    w.keep_warm(p, tp, ubar);
    let (mut from_qp, mut converged, mut out_of_time) = (false, false, false);
    let layout = Layout::new(p.n);
    for _ in 0..p.cfg.max_sqp_iterations {
        let Some(left) =
            deadline.checked_duration_since(Instant::now() + FINISH_RESERVE + QP_OVERSHOOT)
        else {
            out_of_time = true;
            break;
        };
        build_qp(p, tp, ubar, &w.xbar, &mut w.slots, &mut w.qp);
        let Some(res) = w.qp.solve(left.as_secs_f64(), p.cfg.solver_tolerance) else {
            break;
        };
        w.qps += 1;
        out_of_time |= res.status == SolverStatus::MaxTime;
        if !matches!(
            res.status,
            SolverStatus::Solved | SolverStatus::AlmostSolved
        ) {
            tracing::debug!(status = ?res.status, qps = w.qps, "QP not solved");
        }
        if !matches!(
            res.status,
            SolverStatus::Solved
                | SolverStatus::AlmostSolved
                | SolverStatus::MaxTime
                | SolverStatus::MaxIterations
        ) {
            break;
        }
        let mut step = 0.0f64;
        for (k, u) in ubar.iter_mut().enumerate() {
            let (v, om) = (res.z[layout.v(k)], res.z[layout.w(k)]);
            step = step.max((v - u.v).abs()).max((om - u.omega).abs());
            *u = Command::new(v, om);
        }
        clamp_inputs(p, tp.last, ubar);
        // Kept if no worse by the merit; either way the next QP linearises around it.
        from_qp |= w.offer(p, tp, ubar);
        std::mem::swap(&mut w.xbar, &mut w.trial_x);
        if out_of_time {
            break;
        }
        if step < STEP_TOLERANCE {
            converged = true;
            break;
        }
    }
    w.builds = w.qp.builds() - built;
    match (from_qp, converged, out_of_time) {
        (true, true, _) => Outcome::Solved,
        (true, false, true) => Outcome::DeadlineBestIterate,
        (true, false, false) => Outcome::IterationLimit,
        (false, _, _) => unimproved(had_previous),
    }
}

/// The outcome when no solve improved on the warm start: the shifted plan if there was one to
/// shift, else a brake.
pub(crate) fn unimproved(had_previous: bool) -> Outcome {
    if had_previous {
        Outcome::ShiftedPlan
    } else {
        Outcome::Brake
    }
}
