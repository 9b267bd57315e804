//! fonav's tick cost in the form OpEn needs: a smooth cost f(u) over u = [v_0, ω_0, …] ∈ R^{2N},
//! the rate limits as an ALM mapping F1(u) ∈ C and the "hard" obstacle and fleet constraints as a
//! penalty-method mapping F2(u) = max(0, −gap), all with hand-written adjoint gradients.
//!
//! f(u) + Σ_j w_j·(F2_j + F2_j²) ([`TickCost::hard_prices`]) is exactly the MPC's merit
//! ([`crate::cost::merit`], checked in the tests): merit's hinge has a linear part, which is not
//! smooth, so PANOC sees the squared violations through OpEn's penalty c/2·‖F2‖² instead, and
//! the result is priced with `merit`.

use crate::constraints::{fleet_at, hard_discs, now_ellipses};
use crate::cost::alpha;
use crate::dynamics::{jacobians, rollout};
use crate::obstacles::{ellipse as ellipse_half_plane, polygon as polygon_half_plane};
use crate::params::MpcParams;
use crate::problem::TickProblem;
use crate::sweep::{self, Sweep};
use fonav_shared_types::geometry::closest_on_segment;
use fonav_shared_types::kinematics::wrap_angle_diff;
use fonav_shared_types::{Command, Ellipse, Polygon, Pose};
use glam::DVec2;
use std::cell::RefCell;

/// A hard constraint on the position at one step; its gap is ≥ 0 when satisfied.
#[derive(Debug, Clone)]
enum Hard {
    /// A person now (slot 0), grown by `extra_hard`: the tangent-plane gap of
    /// [`ellipse_half_plane`].
    Ellipse(Ellipse),
    /// An inflated static polygon (index into `statics`): its signed distance.
    Polygon(usize),
    /// The same polygon where the robot's body nearly touches its wall (`contact_relief`).
    Contact(usize),
    /// Another robot's planned position: distance minus the critical distance.
    Fleet(DVec2),
    /// A walker's constant-velocity position over N_crit, or a parked robot: distance minus
    /// the radius ([`hard_discs`]).
    Disc(DVec2, f64),
}

/// One tick's problem, prepared once so that cost and gradient calls only loop; it borrows the
/// parameters, the reference and the polygons from the tick's problem instead of copying them.
#[derive(Debug)]
pub(crate) struct TickCost<'a> {
    p: &'a MpcParams,
    s0: Pose,
    last: Command,
    points: &'a [DVec2],
    final_heading: f64,
    v_ref: f64,
    /// Per step k (position p_{k+1}): ellipses of the squared-penetration terms, with weights.
    soft: Vec<Vec<(Ellipse, f64)>>,
    /// Per step k: other robots' positions of the soft fleet term.
    fleet_soft: Vec<Vec<DVec2>>,
    /// Per step k: hard constraints, in F2 order.
    hard: Vec<Vec<Hard>>,
    statics: &'a [Polygon],
    /// The walkers' paths the plan's end keeps off (`mpc.q_sweep`).
    sweeps: Vec<Sweep>,
    n2: usize,
    scratch: RefCell<Scratch>,
}

/// Buffers reused by every call (OpEn's callbacks are `Fn`, hence the `RefCell`).
#[derive(Debug, Default)]
struct Scratch {
    cmds: Vec<Command>,
    xs: Vec<Pose>,
    /// ∂ψ/∂p_k, k = 0..=N.
    gq: Vec<DVec2>,
    f1: Vec<f64>,
}

impl<'a> TickCost<'a> {
    /// The problem `tp` under parameters `p`.
    pub fn new(p: &'a MpcParams, tp: &TickProblem<'a>) -> Self {
        let n = p.n;
        let statics = tp.statics;
        let alpha = |e: &Ellipse| alpha(p, e);
        let (mut soft, mut fleet_soft, mut hard) = (Vec::new(), Vec::new(), Vec::new());
        for k in 0..n {
            let kk = k + 1;
            let beta = p.cfg.beta.get(k).copied().unwrap_or(0.0);
            let mut s: Vec<(Ellipse, f64)> = Vec::new();
            if let Some(slot) = tp.forecast.slots.get(kk) {
                s.extend(slot.iter().map(|e| (*e, beta * alpha(e))));
            }
            let mut h = Vec::new();
            for e in now_ellipses(p, tp, kk) {
                s.push((*e, p.cfg.q_crit_dyn * alpha(e)));
                h.push(Hard::Ellipse(*e));
            }
            h.extend(hard_discs(p, tp, kk).map(|(c, r)| Hard::Disc(c, r)));
            h.extend((0..statics.len()).map(Hard::Polygon));
            if p.contact_relief.is_some() {
                h.extend((0..statics.len()).map(Hard::Contact));
            }
            let at: Vec<DVec2> = tp.fleet.iter().filter_map(|pl| fleet_at(pl, kk)).collect();
            if kk <= p.n_crit {
                h.extend(at.iter().map(|c| Hard::Fleet(*c)));
            }
            soft.push(s);
            fleet_soft.push(at);
            hard.push(h);
        }
        let n2 = hard.iter().map(Vec::len).sum();
        Self {
            p,
            s0: tp.s0,
            last: tp.last,
            points: &tp.local.points,
            final_heading: tp.local.final_heading,
            v_ref: tp.local.v_ref,
            soft,
            fleet_soft,
            hard,
            statics,
            sweeps: sweep::sweeps(p, &tp.neighbours.walkers).collect(),
            n2,
            scratch: RefCell::new(Scratch::default()),
        }
    }

    /// Number of inputs, 2N.
    pub fn nu(&self) -> usize {
        2 * self.p.n
    }

    /// Length of F1 (the rate limits, one per input).
    pub fn n1(&self) -> usize {
        2 * self.p.n
    }

    /// Length of F2 (the hard constraints).
    pub fn n2(&self) -> usize {
        self.n2
    }

    /// The box C of F1: accelerations (Δv/ts, Δω/ts) within the robot's limits.
    pub fn rate_box(&self) -> (Vec<f64>, Vec<f64>) {
        let l = &self.p.limits;
        self.per_step([l.acc_min, -l.alpha_max], [l.acc_max, l.alpha_max])
    }

    /// The input box U: v ∈ [v_min, v_max], |ω| ≤ ω_max.
    pub fn input_box(&self) -> (Vec<f64>, Vec<f64>) {
        let l = &self.p.limits;
        self.per_step([l.v_min, -l.omega_max], [l.v_max, l.omega_max])
    }

    /// The bounds (lo, hi) on one step's (v, ω) pair, repeated over the N steps.
    fn per_step(&self, lo: [f64; 2], hi: [f64; 2]) -> (Vec<f64>, Vec<f64>) {
        let n = self.p.n;
        (lo.repeat(n), hi.repeat(n))
    }

    /// F1(u): (u_k − u_{k−1})/ts with u_{−1} the last applied command.
    pub fn f1(&self, u: &[f64], out: &mut [f64]) {
        let ts = self.p.ts;
        let (mut pv, mut pw) = (self.last.v, self.last.omega);
        for k in 0..self.p.n {
            out[2 * k] = (u[2 * k] - pv) / ts;
            out[2 * k + 1] = (u[2 * k + 1] - pw) / ts;
            (pv, pw) = (u[2 * k], u[2 * k + 1]);
        }
    }

    /// F2(u): the violation max(0, −gap) of every hard constraint.
    pub fn f2(&self, u: &[f64], out: &mut [f64]) {
        let mut sc = self.scratch.borrow_mut();
        self.rollout(u, &mut sc);
        let xs = &sc.xs;
        let mut j = 0;
        for (k, hs) in self.hard.iter().enumerate() {
            let q = xs[k + 1].position();
            for h in hs {
                out[j] = (-self.gap(h, q).0).max(0.0);
                j += 1;
            }
        }
    }

    #[cfg(test)]
    /// Σ_j w_j·(F2_j + F2_j²) of the violations `f2` (as [`TickCost::f2`] writes them): the
    /// exact penalties merit adds to f(u), the fleet's critical distance at `mpc.q_fleet_crit`,
    /// walls at `STATIC_PRICE` (`CONTACT_PRICE` nearly touching), people at `HARD_PRICE`.
    pub fn hard_prices(&self, f2: &[f64]) -> f64 {
        let weights = self.hard.iter().flatten().map(|h| match h {
            Hard::Fleet(_) => self.p.cfg.q_fleet_crit,
            Hard::Ellipse(_) | Hard::Disc(..) => crate::cost::HARD_PRICE,
            Hard::Polygon(_) => crate::cost::STATIC_PRICE,
            Hard::Contact(_) => crate::cost::CONTACT_PRICE,
        });
        weights.zip(f2).map(|(w, v)| w * (v + v * v)).sum()
    }

    #[cfg(test)]
    /// The smooth cost f(u): `merit` without its hard-constraint prices.
    pub fn cost(&self, u: &[f64]) -> f64 {
        self.psi(u, &[], None)
    }

    /// OpEn's ψ(u; ξ) = f(u) + c/2·dist²(F1(u) + y/c, C) + c/2·‖F2(u)‖², ξ = (c, y); its gradient
    /// into `grad` when given. With c = 0 (OpEn's cost at the solution) ψ = f.
    pub fn psi(&self, u: &[f64], xi: &[f64], mut grad: Option<&mut [f64]>) -> f64 {
        let p = self.p;
        let (n, ts) = (p.n, p.ts);
        let c = xi.first().copied().unwrap_or(0.0);
        let mut guard = self.scratch.borrow_mut();
        let sc = &mut *guard;
        self.rollout(u, sc);
        if let Some(g) = grad.as_deref_mut() {
            g.fill(0.0);
        }
        // Only positions (and θ_N) enter the cost directly; the rest flows back by adjoint.
        let (xs, gq) = (&sc.xs, &mut sc.gq);
        gq.clear();
        gq.resize(n + 1, DVec2::ZERO);
        let mut j = 0.0;
        for k in 0..n {
            let q = xs[k + 1].position();
            let mut g = DVec2::ZERO;
            let (ra, rb) = (
                self.points[k],
                self.points[(k + 1).min(self.points.len() - 1)],
            );
            let d = q - closest_on_segment(q, ra, rb);
            j += p.cfg.q_rpd * d.length_squared();
            g += 2.0 * p.cfg.q_rpd * d;
            for (e, w) in &self.soft[k] {
                let (i, di) = inside_measure(e, p.cfg.obstacle_extra_m.get(), q);
                if i > 0.0 {
                    j += w * i * i;
                    g += 2.0 * w * i * di;
                }
            }
            // The soft part of the static margin (beyond the hard one, `static_relief` inside).
            if p.static_relief > 0.0 {
                for poly in self.statics {
                    let hp = polygon_half_plane(poly, q);
                    let depth = (-hp.gap).max(0.0);
                    if depth > 0.0 {
                        j += p.cfg.q_static * depth * depth;
                        g -= 2.0 * p.cfg.q_static * depth * hp.n;
                    }
                }
            }
            for c in &self.fleet_soft[k] {
                let r = q - c;
                let dist = r.length();
                let v = p.cfg.fleet_safe_distance_m.get() - dist;
                if v > 0.0 {
                    j += p.cfg.q_fleet * v * v;
                    if dist > 0.0 {
                        g -= 2.0 * p.cfg.q_fleet * v * r / dist;
                    }
                }
            }
            if c > 0.0 {
                for h in &self.hard[k] {
                    let (gap, dgap) = self.gap(h, q);
                    if gap < 0.0 {
                        j += 0.5 * c * gap * gap;
                        g += c * gap * dgap;
                    }
                }
            }
            gq[k + 1] = g;
            // Inputs: speed reference and accelerations (eq. 4).
            let (pv, pw) = if k == 0 {
                (self.last.v, self.last.omega)
            } else {
                (u[2 * k - 2], u[2 * k - 1])
            };
            let (v, w) = (u[2 * k], u[2 * k + 1]);
            let (av, aw) = ((v - pv) / ts, (w - pw) / ts);
            let back = v.min(0.0);
            j += p.cfg.q_vel * (v - self.v_ref).powi(2)
                + p.cfg.q_reverse * back * back
                + p.cfg.q_acc_lin * av * av
                + p.cfg.q_acc_ang * aw * aw;
            if let Some(g) = grad.as_deref_mut() {
                g[2 * k] += 2.0 * p.cfg.q_vel * (v - self.v_ref)
                    + 2.0 * p.cfg.q_reverse * back
                    + 2.0 * p.cfg.q_acc_lin * av / ts;
                g[2 * k + 1] += 2.0 * p.cfg.q_acc_ang * aw / ts;
                if k > 0 {
                    g[2 * k - 2] -= 2.0 * p.cfg.q_acc_lin * av / ts;
                    g[2 * k - 1] -= 2.0 * p.cfg.q_acc_ang * aw / ts;
                }
            }
        }
        if c > 0.0 && xi.len() > 1 {
            j += self.alm_term(u, c, &xi[1..], &mut sc.f1, grad.as_deref_mut());
        }
        let goal = self.points[self.points.len() - 1];
        let xn = xs[n];
        let dn = xn.position() - goal;
        let eh = wrap_angle_diff(self.final_heading - xn.theta);
        j += p.cfg.q_terminal_pos * dn.length_squared() + p.cfg.q_terminal_heading * eh * eh;
        // The plan's end off the walkers' paths: q_sweep·(r − dist)²₊.
        let mut g_sweep = DVec2::ZERO;
        for s in &self.sweeps {
            let (dist, dir) = distance(
                xn.position(),
                closest_on_segment(xn.position(), s.from, s.to),
            );
            let v = s.r - dist;
            if v > 0.0 {
                j += p.q_sweep * v * v;
                g_sweep -= 2.0 * p.q_sweep * v * dir;
            }
        }
        let Some(g) = grad else { return j };
        gq[n] += 2.0 * p.cfg.q_terminal_pos * dn + g_sweep;
        // Adjoint: λ_N = ∂ψ/∂x_N, ∂ψ/∂u_k += B_kᵀ λ_{k+1}, λ_k = ∂ψ/∂x_k + A_kᵀ λ_{k+1}.
        let mut lam = [gq[n].x, gq[n].y, -2.0 * p.cfg.q_terminal_heading * eh];
        for k in (0..n).rev() {
            let uk = Command::new(u[2 * k], u[2 * k + 1]);
            let (a, b) = jacobians(xs[k], uk, ts);
            for (i, gi) in [2 * k, 2 * k + 1].into_iter().enumerate() {
                g[gi] += (0..3).map(|r| b[r][i] * lam[r]).sum::<f64>();
            }
            let at: [f64; 3] = std::array::from_fn(|col| (0..3).map(|r| a[r][col] * lam[r]).sum());
            lam = [at[0] + gq[k].x, at[1] + gq[k].y, at[2]];
        }
        j
    }

    /// c/2·dist²(F1(u) + y/c, C) and c·JF1ᵀ(t − Π_C t) into `grad`.
    fn alm_term(
        &self,
        u: &[f64],
        c: f64,
        y: &[f64],
        f1: &mut Vec<f64>,
        mut grad: Option<&mut [f64]>,
    ) -> f64 {
        let p = self.p;
        let ts = p.ts;
        // OpEn's psi divides y by max(c, 1) so that c → 0 recovers f; the same here, in both.
        let scale = c.max(1.0);
        f1.resize(self.n1(), 0.0);
        self.f1(u, f1);
        let mut j = 0.0;
        for (i, f) in f1.iter().enumerate() {
            let t = f + y[i] / scale;
            let (lo, hi) = if i % 2 == 0 {
                (p.limits.acc_min, p.limits.acc_max)
            } else {
                (-p.limits.alpha_max, p.limits.alpha_max)
            };
            let d = t - t.clamp(lo, hi);
            j += 0.5 * c * d * d;
            if let Some(g) = grad.as_deref_mut() {
                g[i] += c * d / ts;
                if i >= 2 {
                    g[i - 2] -= c * d / ts;
                }
            }
        }
        j
    }

    /// gap and ∂gap/∂q of a hard constraint at position q.
    fn gap(&self, h: &Hard, q: DVec2) -> (f64, DVec2) {
        match h {
            Hard::Ellipse(e) => ellipse_gap(e, self.p.extra_hard, q),
            Hard::Polygon(i) => {
                let hp = polygon_half_plane(&self.statics[*i], q);
                (hp.gap + self.p.static_relief, hp.n)
            }
            Hard::Contact(i) => {
                let hp = polygon_half_plane(&self.statics[*i], q);
                (hp.gap + self.p.contact_relief.unwrap_or(0.0), hp.n)
            }
            Hard::Fleet(c) => {
                let (d, dir) = distance(q, *c);
                (d - self.p.cfg.fleet_crit_distance_m.get(), dir)
            }
            Hard::Disc(c, r) => {
                let (d, dir) = distance(q, *c);
                (d - r, dir)
            }
        }
    }

    fn rollout(&self, u: &[f64], sc: &mut Scratch) {
        sc.cmds.clear();
        sc.cmds
            .extend(u.chunks_exact(2).map(|c| Command::new(c[0], c[1])));
        rollout(self.s0, &sc.cmds, self.p.ts, &mut sc.xs);
    }
}

/// |q − c| and the unit direction from c to q (0 where they coincide).
fn distance(q: DVec2, c: DVec2) -> (f64, DVec2) {
    let r = q - c;
    let d = r.length();
    (d, if d > 0.0 { r / d } else { DVec2::ZERO })
}

/// u as commands.
pub fn to_commands(u: &[f64]) -> Vec<Command> {
    u.chunks_exact(2)
        .map(|c| Command::new(c[0], c[1]))
        .collect()
}

/// Commands as u.
pub fn from_commands(c: &[Command]) -> Vec<f64> {
    c.iter().flat_map(|c| [c.v, c.omega]).collect()
}

/// `problem::inside_measure` (I = 1 − (l_x/a)² − (l_y/b)²) and its gradient in q.
fn inside_measure(e: &Ellipse, extra: f64, q: DVec2) -> (f64, DVec2) {
    let (s, c) = e.angle.sin_cos();
    let d = q - e.centre;
    let (a, b) = (e.semi_axes.x + extra + 1e-6, e.semi_axes.y + extra + 1e-6);
    let (lx, ly) = ((c * d.x + s * d.y) / a, (-s * d.x + c * d.y) / b);
    let i = 1.0 - lx * lx - ly * ly;
    let (gx, gy) = (-2.0 * lx / a, -2.0 * ly / b);
    (i, DVec2::new(c * gx - s * gy, s * gx + c * gy))
}

/// The gap of [`ellipse_half_plane`] in closed form: with l the point in the ellipse frame,
/// ρ² = (l_x/a)² + (l_y/b)² and m = (l_x/a², l_y/b²), the tangent plane at l/ρ gives
/// gap = ρ(ρ − 1)/|m|. Returns it with its gradient in q.
fn ellipse_gap(e: &Ellipse, extra: f64, q: DVec2) -> (f64, DVec2) {
    let (a, b) = (e.semi_axes.x + extra, e.semi_axes.y + extra);
    let (s, c) = e.angle.sin_cos();
    let r = q - e.centre;
    let l = DVec2::new(c * r.x + s * r.y, -s * r.x + c * r.y);
    let rho = ((l.x / a).powi(2) + (l.y / b).powi(2)).sqrt();
    if rho < 1e-9 {
        // At the centre the gap depends on the fallback direction; no useful gradient there.
        return (ellipse_half_plane(e, extra, q, DVec2::X).gap, DVec2::ZERO);
    }
    let m = DVec2::new(l.x / (a * a), l.y / (b * b));
    let mn = m.length();
    let gap = rho * (rho - 1.0) / mn;
    let drho = m / rho;
    let dmn = DVec2::new(l.x / a.powi(4), l.y / b.powi(4)) / mn;
    let gl = ((2.0 * rho - 1.0) * drho * mn - rho * (rho - 1.0) * dmn) / (mn * mn);
    (gap, DVec2::new(c * gl.x - s * gl.y, s * gl.x + c * gl.y))
}

#[cfg(test)]
mod tests;
