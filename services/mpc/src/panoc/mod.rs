//! `mpc.solver = "panoc"`: the tick problem solved as the authors do (AUTHORS_IMPLEMENTATION
//! §5): OpEn's PANOC inside its augmented-Lagrangian / penalty outer loop, u ∈ R^{2N} in a
//! Rectangle, the rate limits as the ALM set (F1 ∈ C) and the hard obstacle/fleet constraints
//! by the penalty method (F2 = 0, priced c/2·‖F2‖², c from 10, ×5 per outer iteration).

mod cost;

use crate::params::MpcParams;
use crate::problem::TickProblem;
use crate::scp::{Workspace, clamp_inputs, unimproved};
use cost::{TickCost, from_commands, to_commands};
use fonav_shared_types::{Command, Outcome};
use optimization_engine::FunctionCallResult;
use optimization_engine::alm::{AlmCache, AlmOptimizer, AlmProblem};
use optimization_engine::constraints::{BallInf, Rectangle};
use optimization_engine::core::ExitStatus;
use optimization_engine::panoc::PANOCCache;
use std::time::{Duration, Instant};

/// OpEn's solver settings; [`Default`] is opengen's defaults with the authors' initial penalty.
#[derive(Debug, Clone, PartialEq)]
pub struct PanocSettings {
    /// Target inner (AKKT) tolerance ε.
    pub tolerance: f64,
    /// Initial inner tolerance.
    pub initial_tolerance: f64,
    /// Constraint tolerance δ on ‖F2‖ and ‖Δy‖/c.
    pub delta_tolerance: f64,
    /// L-BFGS memory.
    pub lbfgs_memory: usize,
    /// PANOC iterations per outer iteration.
    pub max_inner: usize,
    /// Outer (penalty) iterations.
    pub max_outer: usize,
    /// Initial penalty c₀.
    pub initial_penalty: f64,
    /// Penalty growth per outer iteration.
    pub penalty_factor: f64,
    /// Inner-tolerance shrink per outer iteration.
    pub tolerance_factor: f64,
    /// Sufficient decrease of the infeasibility that keeps c unchanged.
    pub sufficient_decrease: f64,
    /// OpEn's `max_duration`; `None` takes the MPC's deadline.
    pub max_duration: Option<Duration>,
}

impl Default for PanocSettings {
    fn default() -> Self {
        Self {
            tolerance: 1e-4,
            initial_tolerance: 1e-4,
            delta_tolerance: 1e-4,
            lbfgs_memory: 10,
            max_inner: 500,
            max_outer: 10,
            initial_penalty: 10.0,
            penalty_factor: 5.0,
            tolerance_factor: 0.1,
            sufficient_decrease: 0.1,
            max_duration: None,
        }
    }
}

/// How a PANOC solve ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize)]
pub enum PanocExit {
    /// ε/δ-AKKT point found.
    Converged,
    /// Outer or inner iteration limit.
    NotConvergedIterations,
    /// `max_duration` reached.
    NotConvergedOutOfTime,
    /// OpEn returned an error (non-finite cost or gradient); the warm start is kept.
    Error,
}

/// The result of one PANOC solve.
#[derive(Debug, Clone, PartialEq)]
pub struct PanocSolution {
    /// Inputs as a controller would apply them (PANOC's u, clamped to the rate limits).
    pub u: Vec<Command>,
    /// How it ended.
    pub exit: PanocExit,
    /// Outer iterations.
    pub outer: usize,
    /// PANOC iterations over all outer iterations.
    pub inner: usize,
    /// ‖F2(u)‖ at the end (hard-constraint violation, m).
    pub f2_norm: f64,
    /// Final penalty c.
    pub penalty: f64,
    /// Wall time from the problem to `u` (cost set-up, caches, solve, clamp).
    pub time: Duration,
}

/// Time kept back from the deadline for rolling out and publishing the plan.
const FINISH_RESERVE: Duration = Duration::from_micros(500);

/// Solves `tp` with OpEn from the warm start `warm` (clamped as SCP clamps it), stopping at
/// `deadline` (or earlier, at `s.max_duration`).
pub(crate) fn solve(
    p: &MpcParams,
    tp: &TickProblem<'_>,
    warm: &[Command],
    s: &PanocSettings,
    deadline: Instant,
) -> PanocSolution {
    let t0 = Instant::now();
    let tc = TickCost::new(p, tp);
    let (nu, n1, n2) = (tc.nu(), tc.n1(), tc.n2());
    let mut warm = warm.to_vec();
    warm.resize(p.n, warm.last().copied().unwrap_or_default());
    clamp_inputs(p, tp.last, &mut warm);
    let mut u = from_commands(&warm);
    let (umin, umax) = tc.input_box();
    let (cmin, cmax) = tc.rate_box();
    let bounds = Rectangle::new(Some(&umin), Some(&umax));
    let set_c = Rectangle::new(Some(&cmin), Some(&cmax));
    // opengen's default set Y for the multipliers: a large box.
    let set_y = BallInf::new(None, 1e12);
    let psi = |u: &[f64], xi: &[f64], cost: &mut f64| -> FunctionCallResult {
        *cost = tc.psi(u, xi, None);
        Ok(())
    };
    let d_psi = |u: &[f64], xi: &[f64], grad: &mut [f64]| -> FunctionCallResult {
        tc.psi(u, xi, Some(grad));
        Ok(())
    };
    let f1 = |u: &[f64], out: &mut [f64]| -> FunctionCallResult {
        tc.f1(u, out);
        Ok(())
    };
    let f2 = |u: &[f64], out: &mut [f64]| -> FunctionCallResult {
        tc.f2(u, out);
        Ok(())
    };
    let problem = AlmProblem::new(
        bounds,
        Some(set_c),
        Some(set_y),
        psi,
        d_psi,
        Some(f1),
        (n2 > 0).then_some(f2),
        n1,
        n2,
    );
    // A fresh cache per tick: AlmCache::reset keeps the penalty and multipliers of the last
    // solve, and n2 changes from tick to tick; building it costs microseconds and is timed.
    let mut cache = AlmCache::new(PANOCCache::new(nu, s.tolerance, s.lbfgs_memory), n1, n2);
    let left = deadline.saturating_duration_since(Instant::now() + FINISH_RESERVE);
    let max_duration = s.max_duration.map_or(left, |m| m.min(left));
    let mut opt = AlmOptimizer::new(&mut cache, problem)
        .with_max_outer_iterations(s.max_outer)
        .with_max_inner_iterations(s.max_inner)
        .with_max_duration(max_duration)
        .with_delta_tolerance(s.delta_tolerance)
        .with_epsilon_tolerance(s.tolerance)
        .with_initial_inner_tolerance(s.initial_tolerance)
        .with_penalty_update_factor(s.penalty_factor)
        .with_inner_tolerance_update_factor(s.tolerance_factor)
        .with_sufficient_decrease_coefficient(s.sufficient_decrease)
        .with_initial_penalty(s.initial_penalty);
    let (exit, outer, inner, f2_norm, penalty) = match opt.solve(&mut u) {
        Ok(st) => (
            match st.exit_status() {
                ExitStatus::Converged => PanocExit::Converged,
                ExitStatus::NotConvergedIterations => PanocExit::NotConvergedIterations,
                ExitStatus::NotConvergedOutOfTime => PanocExit::NotConvergedOutOfTime,
            },
            st.num_outer_iterations(),
            st.num_inner_iterations(),
            st.f2_norm(),
            st.penalty(),
        ),
        Err(_) => {
            u = from_commands(&warm);
            (PanocExit::Error, 0, 0, f64::NAN, f64::NAN)
        }
    };
    // PANOC meets the rate limits only to δ; the robot gets them exactly, as SCP's inputs do.
    let mut cmds = to_commands(&u);
    clamp_inputs(p, tp.last, &mut cmds);
    PanocSolution {
        u: cmds,
        exit,
        outer,
        inner,
        f2_norm,
        penalty,
        time: t0.elapsed(),
    }
}

/// The controller's PANOC solve, in SCP's terms: from the warm start `ubar`, the better of it
/// and PANOC's inputs by the merit ends in `w.best_u` / `w.best_x`; the outcome as SCP's
/// (solved, deadline, iteration limit; the shifted plan, or brake, where PANOC did not help).
pub(crate) fn panoc(
    p: &MpcParams,
    tp: &TickProblem<'_>,
    deadline: Instant,
    had_previous: bool,
    ubar: &mut [Command],
    w: &mut Workspace,
) -> Outcome {
    clamp_inputs(p, tp.last, ubar);
    w.keep_warm(p, tp, ubar);
    let sol = solve(p, tp, ubar, &PanocSettings::default(), deadline);
    let len = ubar.len().min(sol.u.len());
    ubar[..len].copy_from_slice(&sol.u[..len]);
    if sol.exit == PanocExit::Error || !w.offer(p, tp, &sol.u) {
        return unimproved(had_previous);
    }
    match sol.exit {
        PanocExit::Converged => Outcome::Solved,
        PanocExit::NotConvergedOutOfTime => Outcome::DeadlineBestIterate,
        _ => Outcome::IterationLimit,
    }
}
