//! One tick's optimal-control problem: the cost of eqs. (2)–(6) as the authors implement it
//! (§5.3), its convex model around an iterate (a QP for Clarabel), and its true merit.
//!
//! Variables z = [x_1 … x_N (3 each), u_0 … u_{N−1} (2 each), slacks]. "Hard" constraints are
//! exact penalties (a slack with a large linear price), so the QP is always feasible and the
//! robot still gets a command when a person steps into its critical zone.

use crate::dynamics::jacobians;
use crate::neighbours::{Lean, Neighbours, Walker};
use crate::obstacles::{self, HalfPlane};
use crate::params::MpcParams;
use crate::qp::Qp;
use crate::reference::LocalReference;
use fonav_shared_types::geometry::closest_on_segment;
use fonav_shared_types::kinematics::wrap_angle_diff;
use fonav_shared_types::{Command, Ellipse, ObstacleForecast, Plan, Polygon, Pose};
use glam::DVec2;

/// Price of a unit of violation of a "hard" constraint (per metre, linear and quadratic).
pub const HARD_PRICE: f64 = 1e3;
/// Half-planes farther than this from the iterate (beyond the trust region) are left out.
const PRUNE_BEYOND_M: f64 = 1.0;
/// How far a half-plane's normal leans to the robot's right when another robot or a moving
/// person is ahead (the keep-right passing rule).
const KEEP_RIGHT: f64 = 0.5;
/// A predicted ellipse this close to someone's current position is taken as a person standing.
const STANDING_M: f64 = 0.2;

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
    /// Other robots' plans (own plan already removed).
    pub fleet: &'a [&'a Plan],
    /// People with velocities, parked robots, the side to pass people on.
    pub neighbours: &'a Neighbours,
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

fn alpha(p: &MpcParams, e: &Ellipse) -> f64 {
    if p.use_mode_weights { e.weight } else { 1.0 }
}

/// The authors' ellipse penetration I = 1 − (d_x'/a)² − (d_y'/b)² (positive inside).
fn inside_measure(e: &Ellipse, extra: f64, q: DVec2) -> f64 {
    let (s, c) = e.angle.sin_cos();
    let d = q - e.centre;
    let (a, b) = (e.semi_axes.x + extra + 1e-6, e.semi_axes.y + extra + 1e-6);
    1.0 - ((c * d.x + s * d.y) / a).powi(2) - ((-s * d.x + c * d.y) / b).powi(2)
}

/// Fleet position of `plan` at our step k (their plan is one tick older than ours).
pub fn fleet_at(plan: &Plan, k: usize) -> Option<DVec2> {
    let s = plan
        .states
        .get((k + 1).min(plan.states.len().saturating_sub(1)))?;
    Some(s.position())
}

/// The hard discs (centre, radius) that hold position p_k off people and parked robots beyond
/// the slot-0 ellipses. The paper's critical constraint is p_{t_k} ∉ D_{t_k} for
/// t_k ≤ k + N_crit (last row of its MPC problem; eq. 1 is the sufficient condition behind it):
/// the people *at t_k*. The authors hold p_k off where people stand now, which lets a robot stop
/// exactly where a walker will be a second later; each person's constant-velocity position at
/// t = k·ts is added. Parked robots stand still, so they hold over the whole horizon.
fn hard_discs<'a>(
    p: &'a MpcParams,
    tp: &'a TickProblem<'_>,
    k: usize,
) -> impl Iterator<Item = (DVec2, f64)> + 'a {
    let nb = tp.neighbours;
    let walking: &[Walker] = if p.cvm_critical && k <= p.n_crit {
        &nb.walkers
    } else {
        &[]
    };
    let t = k as f64 * p.ts;
    walking
        .iter()
        .map(move |w| (w.at(t), p.person_radius + p.extra_hard))
        .chain(nb.parked.iter().map(|&c| (c, p.parked_distance)))
}

/// Calls `f(k, half-plane, weight_quadratic, weight_linear)` for every obstacle constraint that
/// the iterate x̄ makes relevant: soft ellipses, hard ellipses, static polygons, the fleet.
fn for_each_constraint(
    p: &MpcParams,
    tp: &TickProblem<'_>,
    xbar: &[Pose],
    mut f: impl FnMut(usize, HalfPlane, f64, f64),
) {
    let near = p.trust_region + PRUNE_BEYOND_M;
    for (k, xk) in xbar.iter().enumerate().take(p.n + 1).skip(1) {
        let pb = xk.position();
        let heading = DVec2::new(xk.theta.cos(), xk.theta.sin());
        let beta = p.beta.get(k - 1).copied().unwrap_or(0.0);
        // Eq. (5): predicted ellipses at the same time as x_k, weighted β_k·α_m.
        // Keep right of people ahead too: lean the predicted tangents' normals to the right, so a
        // person met head-on is passed on the right instead of pushing the robot straight back
        // (Lean::None where the keep-aside lane already moved the reference to a side). The
        // people's current positions (the N_crit terms) are not leaned: leaning those too pinned
        // a robot between a standing person and a shelf on its right.
        let right = DVec2::new(heading.y, -heading.x);
        let lean = |h: HalfPlane, e: &Ellipse, extra: f64| {
            if tp.neighbours.lean == Lean::None {
                return h;
            }
            // Only people who move: a predicted ellipse where somebody stands now is someone
            // standing, who may be passed on either side.
            let standing =
                tp.forecast.slots.first().is_some_and(|now| {
                    now.iter().any(|c| c.centre.distance(e.centre) < STANDING_M)
                });
            if !standing && (e.centre - pb).dot(heading) > 0.0 {
                obstacles::ellipse_with_normal(e, extra, (h.n + KEEP_RIGHT * right).normalize(), pb)
            } else {
                h
            }
        };
        if let Some(slot) = tp.forecast.slots.get(k) {
            for e in slot {
                let h = lean(
                    obstacles::ellipse(e, p.extra_soft, pb, -heading),
                    e,
                    p.extra_soft,
                );
                if h.gap < near {
                    let r2 = (e.semi_axes.x + p.extra_soft) * (e.semi_axes.y + p.extra_soft);
                    // I ≈ 2·depth/r near the boundary, so β·α·I² ≈ β·α·4/r²·depth².
                    f(k, h, beta * alpha(p, e) * 4.0 / r2.max(1e-6), 0.0);
                }
            }
        }
        if k <= p.n_crit
            && let Some(now) = tp.forecast.slots.first()
        {
            for e in now {
                let h = obstacles::ellipse(e, p.extra_soft, pb, -heading);
                if h.gap < near {
                    let r2 = (e.semi_axes.x + p.extra_soft) * (e.semi_axes.y + p.extra_soft);
                    f(k, h, p.q_crit_dyn * alpha(p, e) * 4.0 / r2.max(1e-6), 0.0);
                }
                let h = obstacles::ellipse(e, p.extra_hard, pb, -heading);
                if h.gap < near {
                    f(k, h, HARD_PRICE, HARD_PRICE);
                }
            }
        }
        for (c, r) in hard_discs(p, tp, k) {
            let h = obstacles::disc(c, r, pb, -heading);
            if h.gap < near {
                f(k, h, HARD_PRICE, HARD_PRICE);
            }
        }
        for poly in tp.statics {
            let h = obstacles::polygon(poly, pb);
            if h.gap < near {
                f(k, h, HARD_PRICE, HARD_PRICE);
            }
        }
        for plan in tp.fleet {
            let Some(c) = fleet_at(plan, k) else { continue };
            // Keep right: tilt the separating normal towards this robot's right when the other
            // is ahead, so two robots meeting head-on both yield to their right instead of
            // pushing each other straight back into a deadlock.
            let ahead = (c - pb).dot(heading) > 0.0;
            let away = (pb - c).normalize_or(-heading);
            let dir = if ahead {
                (away + KEEP_RIGHT * right).normalize()
            } else {
                away
            };
            let h = obstacles::disc(c, p.fleet_safe, c + dir, dir);
            let h = HalfPlane {
                gap: h.n.dot(pb) - h.d,
                ..h
            };
            if h.gap < near {
                f(k, h, p.q_fleet, 0.0);
            }
            if k <= p.n_crit {
                let h = obstacles::disc(c, p.fleet_crit, c + dir, dir);
                let h = HalfPlane {
                    gap: h.n.dot(pb) - h.d,
                    ..h
                };
                if h.gap < near {
                    f(k, h, HARD_PRICE, HARD_PRICE);
                }
            }
        }
    }
}

/// Builds the convex model of the problem around the iterate (ū, x̄), x̄ = rollout(ū).
pub fn build_qp(p: &MpcParams, tp: &TickProblem<'_>, ubar: &[Command], xbar: &[Pose], qp: &mut Qp) {
    let l = Layout::new(p.n);
    let ts = p.ts;
    qp.reset(l.base());
    // Linearised RK4: x_{k+1} = x̄_{k+1} + A_k (x_k − x̄_k) + B_k (u_k − ū_k); x_0 is fixed.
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
                    if a[i][j] != 0.0 {
                        row[len] = (l.x(k) + j, -a[i][j]);
                        len += 1;
                        rhs -= a[i][j] * xk[j];
                    }
                }
            }
            for (j, idx) in [l.v(k), l.w(k)].into_iter().enumerate() {
                if b[i][j] != 0.0 {
                    row[len] = (idx, -b[i][j]);
                    len += 1;
                }
            }
            qp.equal(&row[..len], rhs);
        }
    }
    let prox = 1.0 / (p.trust_region * p.trust_region);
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
        if t > 0.0 && t < 1.0 {
            let nrm = DVec2::new(-ab.y, ab.x).normalize();
            qp.square(p.q_rpd, &[(xi, nrm.x), (yi, nrm.y)], nrm.dot(ra));
        } else {
            qp.square(p.q_rpd, &[(xi, 1.0)], c.x);
            qp.square(p.q_rpd, &[(yi, 1.0)], c.y);
        }
        // Speed reference and acceleration penalties (eq. 4), Δ/ts as the authors.
        qp.square(p.q_vel, &[(l.v(k), 1.0)], tp.local.v_ref);
        // Reverse speed, priced on its slack r ≥ max(0, −v_k): a robot that turned round
        // otherwise backs along its route at v_min rather than spend seconds turning, and backs
        // into the people it cannot see coming.
        if p.q_reverse > 0.0 {
            let r = qp.new_var();
            qp.at_most(&[(r, -1.0)], 0.0);
            qp.at_most(&[(l.v(k), -1.0), (r, -1.0)], 0.0);
            qp.square(p.q_reverse, &[(r, 1.0)], 0.0);
        }
        let (wl, wa) = (p.q_acc_lin / (ts * ts), p.q_acc_ang / (ts * ts));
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
    qp.square(p.q_terminal_pos, &[(xn, 1.0)], goal.x);
    qp.square(p.q_terminal_pos, &[(xn + 1, 1.0)], goal.y);
    let th = xbar[p.n].theta;
    let target = th + wrap_angle_diff(tp.local.final_heading - th);
    qp.square(p.q_terminal_heading, &[(xn + 2, 1.0)], target);
    // Obstacles: n·p_k + s ≥ d, s ≥ 0, priced w_q·s² + w_l·s.
    for_each_constraint(p, tp, xbar, |k, h, wq, wl| {
        let s = qp.new_var();
        let (xi, yi) = (l.x(k), l.x(k) + 1);
        qp.at_most(&[(xi, -h.n.x), (yi, -h.n.y), (s, -1.0)], -h.d);
        qp.at_most(&[(s, -1.0)], 0.0);
        qp.square(wq, &[(s, 1.0)], 0.0);
        qp.linear(s, wl);
    });
}

/// The true (non-convexified) cost of a rolled-out plan, with hard constraints priced as in the
/// QP; used to keep the best iterate.
pub fn merit(p: &MpcParams, tp: &TickProblem<'_>, u: &[Command], x: &[Pose]) -> f64 {
    let ts = p.ts;
    let mut j = 0.0;
    for k in 0..p.n {
        let q = x[k + 1].position();
        let (ra, rb) = (
            tp.local.points[k],
            tp.local.points[(k + 1).min(tp.local.points.len() - 1)],
        );
        j += p.q_rpd * q.distance_squared(closest_on_segment(q, ra, rb));
        j += p.q_vel * (u[k].v - tp.local.v_ref).powi(2);
        j += p.q_reverse * u[k].v.min(0.0).powi(2);
        let prev = if k == 0 { tp.last } else { u[k - 1] };
        j += p.q_acc_lin * ((u[k].v - prev.v) / ts).powi(2)
            + p.q_acc_ang * ((u[k].omega - prev.omega) / ts).powi(2);
        let kk = k + 1;
        let beta = p.beta.get(k).copied().unwrap_or(0.0);
        if let Some(slot) = tp.forecast.slots.get(kk) {
            j += slot
                .iter()
                .map(|e| beta * alpha(p, e) * inside_measure(e, p.extra_soft, q).max(0.0).powi(2))
                .sum::<f64>();
        }
        if kk <= p.n_crit
            && let Some(now) = tp.forecast.slots.first()
        {
            for e in now {
                j += p.q_crit_dyn
                    * alpha(p, e)
                    * inside_measure(e, p.extra_soft, q).max(0.0).powi(2);
                let h = obstacles::ellipse(e, p.extra_hard, q, DVec2::X);
                j += hard_price(h.gap);
            }
        }
        j += hard_discs(p, tp, kk)
            .map(|(c, r)| hard_price(q.distance(c) - r))
            .sum::<f64>();
        for poly in tp.statics {
            j += hard_price(obstacles::polygon(poly, q).gap);
        }
        for plan in tp.fleet {
            let Some(c) = fleet_at(plan, kk) else {
                continue;
            };
            let d = q.distance(c);
            j += p.q_fleet * (p.fleet_safe - d).max(0.0).powi(2);
            if kk <= p.n_crit {
                j += hard_price(d - p.fleet_crit);
            }
        }
    }
    let g = tp.local.points[tp.local.points.len() - 1];
    let xn = x[p.n];
    j += p.q_terminal_pos * xn.position().distance_squared(g);
    j + p.q_terminal_heading * wrap_angle_diff(tp.local.final_heading - xn.theta).powi(2)
}

fn hard_price(gap: f64) -> f64 {
    let v = (-gap).max(0.0);
    HARD_PRICE * (v + v * v)
}
