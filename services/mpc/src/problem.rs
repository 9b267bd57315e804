//! One tick's optimal-control problem (§5.3): what is fixed during the solve, where each
//! variable sits in z, and its convex model around an iterate (a QP for Clarabel). The true
//! cost is in [`crate::cost`], the obstacle half-planes in [`crate::constraints`].
//!
//! Variables z = [x_1 … x_N (3 each), u_0 … u_{N−1} (2 each), slacks]. "Hard" constraints are
//! exact penalties (a slack with a large linear price), so the QP is always feasible and the
//! robot still gets a command when a person steps into its critical zone.

use crate::constraints::for_each_constraint;
use crate::dynamics::jacobians;
use crate::neighbours::Neighbours;
use crate::params::MpcParams;
use crate::qp::Qp;
use crate::reference::LocalReference;
use crate::slots::Slots;
use fonav_shared_types::geometry::closest_on_segment;
use fonav_shared_types::kinematics::wrap_angle_diff;
use fonav_shared_types::{Command, ObstacleForecast, Plan, Polygon, Pose};
use glam::DVec2;

/// Everything fixed during one tick's solve.
pub struct TickProblem<'a> {
    /// Current state x_0.
    pub s0: Pose,
    /// Command applied over the last tick, u_{−1}.
    pub last: Command,
    /// Local reference r_0 … r_N and v_ref.
    pub local: &'a LocalReference,
    /// Predicted obstacles: slot 0 now, slot k at step k.
    pub forecast: &'a ObstacleForecast,
    /// Inflated static polygons in play this tick.
    pub statics: &'a [Polygon],
    /// Other robots' plans.
    pub fleet: Fleet<'a>,
    /// People with velocities, parked robots, the side to pass people on.
    pub neighbours: &'a Neighbours,
}

/// The fleet's plans but our own, read in place (a filtered copy would allocate every tick).
#[derive(Debug, Clone, Copy)]
pub struct Fleet<'a> {
    plans: &'a [Plan],
    own: u32,
}

impl<'a> Fleet<'a> {
    /// The plans in `plans` of robots other than `own`.
    pub fn new(plans: &'a [Plan], own: u32) -> Self {
        Self { plans, own }
    }

    /// The other robots' plans.
    pub fn iter(self) -> impl Iterator<Item = &'a Plan> {
        self.plans.iter().filter(move |p| p.robot_id != self.own)
    }
}

/// Indices of x_k (k = 1..=N) and u_k (k = 0..N−1) in z.
#[derive(Debug, Clone, Copy)]
pub struct Layout {
    n: usize,
}

impl Layout {
    /// Layout for horizon n.
    pub fn new(n: usize) -> Self {
        Self { n }
    }
    /// First index of state x_k, k ≥ 1.
    pub fn x(&self, k: usize) -> usize {
        3 * (k - 1)
    }
    /// Index of v_k.
    pub fn v(&self, k: usize) -> usize {
        3 * self.n + 2 * k
    }
    /// Index of ω_k.
    pub fn w(&self, k: usize) -> usize {
        3 * self.n + 2 * k + 1
    }
    /// Variables before any slack.
    pub fn base(&self) -> usize {
        5 * self.n
    }
}

/// The Jacobians' structural nonzeros (see [`jacobians`]): A_k = I plus the θ column of x and y.
const A_PATTERN: [[bool; 3]; 3] = [
    [true, false, true],
    [false, true, true],
    [false, false, true],
];
/// B_k: v and ω move x and y, ω alone moves θ.
const B_PATTERN: [[bool; 2]; 3] = [[true, true], [true, true], [false, true]];

/// Builds the convex model of the problem around the iterate (ū, x̄), x̄ = rollout(ū), its
/// obstacle rows in `slots`.
pub fn build_qp(
    p: &MpcParams,
    tp: &TickProblem<'_>,
    ubar: &[Command],
    xbar: &[Pose],
    slots: &mut Slots,
    qp: &mut Qp,
) {
    let l = Layout::new(p.n);
    let ts = p.ts;
    qp.reset(l.base());
    // Linearised RK4: x_{k+1} = x̄_{k+1} + A_k (x_k − x̄_k) + B_k (u_k − ū_k); x_0 is fixed.
    // Every structural nonzero of A_k and B_k is kept, zero or not (A_k's θ column at v = 0),
    // so the pattern does not depend on the iterate.
    for k in 0..p.n {
        let (a, b) = jacobians(xbar[k], ubar[k], ts);
        let (xk, xk1) = (xbar[k].to_array(), xbar[k + 1].to_array());
        for i in 0..3 {
            let mut row: [(usize, f64); 6] = [(0, 0.0); 6];
            let mut len = 0;
            row[len] = (l.x(k + 1) + i, 1.0);
            len += 1;
            let mut rhs = xk1[i] - b[i][0] * ubar[k].v - b[i][1] * ubar[k].omega;
            if k > 0 {
                for j in 0..3 {
                    if A_PATTERN[i][j] {
                        row[len] = (l.x(k) + j, -a[i][j]);
                        len += 1;
                        rhs -= a[i][j] * xk[j];
                    }
                }
            }
            for (j, idx) in [l.v(k), l.w(k)].into_iter().enumerate() {
                if B_PATTERN[i][j] {
                    row[len] = (idx, -b[i][j]);
                    len += 1;
                }
            }
            qp.equal(&row[..len], rhs);
        }
    }
    let delta = p.cfg.trust_region_m.get();
    let prox = 1.0 / (delta * delta);
    for k in 0..p.n {
        let (xi, yi) = (l.x(k + 1), l.x(k + 1) + 1);
        let pb = xbar[k + 1].position();
        // Eq. (3), the authors' form: distance of p_{k+1} to the segment [r_k, r_{k+1}], convexified
        // at the iterate as the distance to its closest point's supporting line (or endpoint).
        let (ra, rb) = (
            tp.local.points[k],
            tp.local.points[(k + 1).min(tp.local.points.len() - 1)],
        );
        let c = closest_on_segment(pb, ra, rb);
        let ab = rb - ra;
        let t = if ab.length_squared() > 1e-16 {
            (pb - ra).dot(ab) / ab.length_squared()
        } else {
            0.0
        };
        // As w·(p − c)ᵀM(p − c): M = nnᵀ to the line, I to an endpoint (the same pattern).
        let (m, at) = if t > 0.0 && t < 1.0 {
            let nrm = DVec2::new(-ab.y, ab.x).normalize();
            let m = [
                [nrm.x * nrm.x, nrm.x * nrm.y],
                [nrm.x * nrm.y, nrm.y * nrm.y],
            ];
            (m, ra)
        } else {
            ([[1.0, 0.0], [0.0, 1.0]], c)
        };
        qp.quadratic2(p.cfg.q_rpd, (xi, yi), m, at);
        // Speed reference and acceleration penalties (eq. 4), Δ/ts as the authors.
        qp.square(p.cfg.q_vel, &[(l.v(k), 1.0)], tp.local.v_ref);
        // Reverse speed, priced on its slack r ≥ max(0, −v_k): a robot that turned round
        // otherwise backs along its route at v_min rather than spend seconds turning, and backs
        // into the people it cannot see coming.
        if p.cfg.q_reverse > 0.0 {
            let r = qp.new_var();
            qp.at_most(&[(r, -1.0)], 0.0);
            qp.at_most(&[(l.v(k), -1.0), (r, -1.0)], 0.0);
            qp.square(p.cfg.q_reverse, &[(r, 1.0)], 0.0);
        }
        let (wl, wa) = (p.cfg.q_acc_lin / (ts * ts), p.cfg.q_acc_ang / (ts * ts));
        if k == 0 {
            qp.square(wl, &[(l.v(0), 1.0)], tp.last.v);
            qp.square(wa, &[(l.w(0), 1.0)], tp.last.omega);
        } else {
            qp.square(wl, &[(l.v(k), 1.0), (l.v(k - 1), -1.0)], 0.0);
            qp.square(wa, &[(l.w(k), 1.0), (l.w(k - 1), -1.0)], 0.0);
        }
        // Trust region as a proximal term: keeps the half-planes' linearisation honest.
        qp.square(prox, &[(xi, 1.0)], pb.x);
        qp.square(prox, &[(yi, 1.0)], pb.y);
        // Box and rate limits on u_k.
        let (v, w) = (l.v(k), l.w(k));
        qp.at_most(&[(v, 1.0)], p.limits.v_max);
        qp.at_most(&[(v, -1.0)], -p.limits.v_min);
        qp.at_most(&[(w, 1.0)], p.limits.omega_max);
        qp.at_most(&[(w, -1.0)], p.limits.omega_max);
        if k == 0 {
            qp.at_most(&[(v, 1.0)], tp.last.v + p.limits.acc_max * ts);
            qp.at_most(&[(v, -1.0)], -(tp.last.v + p.limits.acc_min * ts));
            qp.at_most(&[(w, 1.0)], tp.last.omega + p.limits.alpha_max * ts);
            qp.at_most(&[(w, -1.0)], -(tp.last.omega - p.limits.alpha_max * ts));
        } else {
            let (vp, wp) = (l.v(k - 1), l.w(k - 1));
            qp.at_most(&[(v, 1.0), (vp, -1.0)], p.limits.acc_max * ts);
            qp.at_most(&[(v, -1.0), (vp, 1.0)], -p.limits.acc_min * ts);
            qp.at_most(&[(w, 1.0), (wp, -1.0)], p.limits.alpha_max * ts);
            qp.at_most(&[(w, -1.0), (wp, 1.0)], p.limits.alpha_max * ts);
        }
    }
    // Terminal term (eq. 6).
    let xn = l.x(p.n);
    let goal = tp.local.points[tp.local.points.len() - 1];
    qp.square(p.cfg.q_terminal_pos, &[(xn, 1.0)], goal.x);
    qp.square(p.cfg.q_terminal_pos, &[(xn + 1, 1.0)], goal.y);
    let th = xbar[p.n].theta;
    let target = th + wrap_angle_diff(tp.local.final_heading - th);
    qp.square(p.cfg.q_terminal_heading, &[(xn + 2, 1.0)], target);
    // Obstacles: n·p_k + s ≥ d, s ≥ 0, priced w_q·s² + w_l·s, in each step's slots: counted
    // first, so that the slots fit before any row is laid out.
    slots.new_qp();
    for_each_constraint(p, tp, xbar, |k, _, _, _| slots.take(k));
    slots.fit();
    let mut open = 1;
    let mut close_until = |qp: &mut Qp, k: usize| {
        while open < k {
            // An empty slot: 0·p_k + s ≥ −1 always holds, and s² keeps its slack at 0.
            for _ in 0..slots.empty(open) {
                obstacle_row(qp, l, open, DVec2::ZERO, -1.0, 1.0, 0.0);
            }
            open += 1;
        }
    };
    for_each_constraint(p, tp, xbar, |k, h, wq, wl| {
        close_until(qp, k);
        obstacle_row(qp, l, k, h.n, h.d, wq, wl);
    });
    close_until(qp, p.n + 1);
}

/// The row n·p_k + s ≥ d with its slack s ≥ 0, priced w_q·s² + w_l·s.
fn obstacle_row(qp: &mut Qp, l: Layout, k: usize, n: DVec2, d: f64, wq: f64, wl: f64) {
    let s = qp.new_var();
    let (xi, yi) = (l.x(k), l.x(k) + 1);
    qp.at_most(&[(xi, -n.x), (yi, -n.y), (s, -1.0)], -d);
    qp.at_most(&[(s, -1.0)], 0.0);
    qp.square(wq, &[(s, 1.0)], 0.0);
    qp.linear(s, wl);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    #[allow(clippy::needless_range_loop)] // matrix indices read clearer than iterators here
    fn the_jacobians_vanish_outside_their_pattern() {
        for (s, u) in [
            (Pose::new(1.0, -2.0, 0.7), Command::new(1.1, 0.4)),
            (Pose::new(0.0, 0.0, -3.0), Command::new(-0.2, -1.0)),
        ] {
            let (a, b) = jacobians(s, u, 0.2);
            for i in 0..3 {
                assert!(
                    (0..3).all(|j| A_PATTERN[i][j] || a[i][j] == 0.0),
                    "A row {i}"
                );
                assert!(
                    (0..2).all(|j| B_PATTERN[i][j] || b[i][j] == 0.0),
                    "B row {i}"
                );
            }
        }
    }
}
