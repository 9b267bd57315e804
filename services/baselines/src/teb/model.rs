//! The band's objective and constraints: every soft residual with its Jacobian, every obstacle
//! row, the true merit of a band, and the Levenberg–Marquardt QP around one.

use super::band::{Band, dt_var, theta_var, x_var, y_var};
use super::people;
use super::socp::Socp;
use super::{TebInput, TebParams};
use fonav_shared_types::Pose;
use fonav_shared_types::geometry::{Ends, closest_on_polyline};
use glam::DVec2;

/// Price of violating a hard constraint in the merit (only an iterate that did not come from a
/// QP can: the first, whose ΔT_k may sit at ΔT_max).
const HARD_PRICE: f64 = 1e4;

/// Scratch buffers and the polygons near this plan's reference.
#[derive(Debug, Default)]
pub(super) struct Model {
    /// Indices into `TebInput::statics` of the polygons the band can reach this plan.
    near: Vec<usize>,
    jac: Vec<(usize, f64)>,
    jac2: Vec<(usize, f64)>,
    /// Per pose: (signed distance, polygon index) of the polygons within reach.
    closest: Vec<(f64, usize)>,
    zbar: Vec<f64>,
}

/// A term of a Jacobian row for `var`, if it is a variable (pose 0 is fixed).
fn push(j: &mut Vec<(usize, f64)>, var: Option<usize>, c: f64) {
    if let Some(i) = var {
        j.push((i, c));
    }
}

/// Adds up the terms of `j` that name the same variable.
fn merge(j: &mut Vec<(usize, f64)>) {
    j.sort_unstable_by_key(|t| t.0);
    j.dedup_by(|b, a| {
        let same = a.0 == b.0;
        if same {
            a.1 += b.1;
        }
        same
    });
}

/// v_k = ‖p_{k+1} − p_k‖ / ΔT_k and its gradient, appended to `j` with factor `f`.
fn speed(band: &Band, k: usize, f: f64, j: &mut Vec<(usize, f64)>) -> f64 {
    let m = band.intervals();
    let (a, b) = (band.poses[k], band.poses[k + 1]);
    let d = b.position() - a.position();
    let dt = band.dt[k];
    let v = d.length() / dt;
    // At a standstill the direction is the heading's (any unit vector is a subgradient).
    let u = d
        .try_normalize()
        .unwrap_or(DVec2::new(a.theta.cos(), a.theta.sin()));
    push(j, x_var(k + 1), f * u.x / dt);
    push(j, y_var(k + 1), f * u.y / dt);
    push(j, x_var(k), -f * u.x / dt);
    push(j, y_var(k), -f * u.y / dt);
    j.push((dt_var(m, k), -f * v / dt));
    v
}

impl Model {
    /// Picks the polygons within reach of the reference (its bounding box grown by the
    /// clearance, the cutoff and 1.5 m of swerve).
    pub fn select(&mut self, input: &TebInput<'_>, p: &TebParams) {
        self.near.clear();
        let pts = input.reference.iter().copied();
        let start = input.start.position();
        let (lo, hi) = pts.fold((start, start), |(lo, hi), q| (lo.min(q), hi.max(q)));
        let grow = DVec2::splat(p.static_clearance_m + p.cutoff_m + 1.5);
        let (lo, hi) = (lo - grow, hi + grow);
        for (i, poly) in input.statics.iter().enumerate() {
            let (a, b) = poly.bounds();
            if a.x <= hi.x && b.x >= lo.x && a.y <= hi.y && b.y >= lo.y {
                self.near.push(i);
            }
        }
    }

    /// Every soft residual e_i at `band`: `sink(w, ∂e/∂z, e)` (only active hinge terms).
    fn residuals(
        &mut self,
        band: &Band,
        input: &TebInput<'_>,
        p: &TebParams,
        mut sink: impl FnMut(f64, &[(usize, f64)], f64),
    ) {
        let m = band.intervals();
        let j = &mut self.jac;
        for k in 0..m {
            let (a, b) = (band.poses[k], band.poses[k + 1]);
            let d = b.position() - a.position();
            let (sa, ca) = a.theta.sin_cos();
            let (sb, cb) = b.theta.sin_cos();
            // Time optimality: e = ΔT_k.
            sink(p.w_time, &[(dt_var(m, k), 1.0)], band.dt[k]);
            // Non-holonomic edge: e = (cθ_k + cθ_{k+1})·d_y − (sθ_k + sθ_{k+1})·d_x.
            j.clear();
            push(j, x_var(k + 1), -(sa + sb));
            push(j, x_var(k), sa + sb);
            push(j, y_var(k + 1), ca + cb);
            push(j, y_var(k), -(ca + cb));
            push(j, theta_var(k), -sa * d.y - ca * d.x);
            push(j, theta_var(k + 1), -sb * d.y - cb * d.x);
            sink(p.w_kinematics, j, (ca + cb) * d.y - (sa + sb) * d.x);
            // Forward driving: e = min(0, cθ_k·d_x + sθ_k·d_y).
            let ahead = ca * d.x + sa * d.y;
            if ahead < 0.0 {
                j.clear();
                push(j, x_var(k + 1), ca);
                push(j, x_var(k), -ca);
                push(j, y_var(k + 1), sa);
                push(j, y_var(k), -sa);
                push(j, theta_var(k), -sa * d.x + ca * d.y);
                sink(p.w_forward, j, ahead);
            }
            // Acceleration: a_0 = (v_0 − v_start)/ΔT_0, a_k = 2(v_k − v_{k−1})/(ΔT_{k−1} + ΔT_k);
            // e = a − a_max above, a − a_min below.
            j.clear();
            let acc = if k == 0 {
                let dt = band.dt[0];
                let v = speed(band, 0, 1.0 / dt, j);
                let acc = (v - input.start_speed) / dt;
                j.push((dt_var(m, 0), -acc / dt));
                acc
            } else {
                let s = band.dt[k - 1] + band.dt[k];
                let v = speed(band, k, 2.0 / s, j);
                let v_prev = speed(band, k - 1, -2.0 / s, j);
                let acc = 2.0 * (v - v_prev) / s;
                j.push((dt_var(m, k - 1), -acc / s));
                j.push((dt_var(m, k), -acc / s));
                acc
            };
            let over = if acc > p.acc_max {
                acc - p.acc_max
            } else if acc < p.acc_min {
                acc - p.acc_min
            } else {
                0.0
            };
            if over != 0.0 {
                merge(j);
                sink(p.w_acceleration, j, over);
            }
        }
        // The reference path: e = n·(p_k − foot) across the nearest segment.
        for k in 1..m {
            let q = band.poses[k].position();
            if let Some(f) = closest_on_polyline(input.reference, q, Ends::Clamped) {
                let n = f.tangent.perp();
                let jp = [(3 * (k - 1), n.x), (3 * (k - 1) + 1, n.y)];
                sink(p.w_path, &jp, n.dot(q - f.at));
            }
        }
        // The band's end at the reference's end.
        if let Some(&goal) = input.reference.last() {
            let q = band.poses[m].position();
            sink(p.w_goal, &[(3 * (m - 1), 1.0)], q.x - goal.x);
            sink(p.w_goal, &[(3 * (m - 1) + 1, 1.0)], q.y - goal.y);
        }
    }

    /// Every obstacle row at `band`: `sink(∂g/∂z, g, clearance)` for a gap g that must be at
    /// least the clearance.
    fn obstacles(
        &mut self,
        band: &Band,
        input: &TebInput<'_>,
        p: &TebParams,
        mut sink: impl FnMut(&[(usize, f64)], f64, f64),
    ) {
        let m = band.intervals();
        for k in 1..=m {
            let q = band.poses[k].position();
            // The map: the nearest polygons, each a half-plane through its closest point.
            self.closest.clear();
            for &i in &self.near {
                let sd = input.statics[i].signed_distance(q);
                if sd < p.static_clearance_m + p.cutoff_m {
                    self.closest.push((sd, i));
                }
            }
            self.closest.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
            for &(sd, i) in self.closest.iter().take(p.polygons_per_pose) {
                let poly = &input.statics[i];
                let foot = poly.closest_boundary_point(q);
                let out = if sd >= 0.0 { q - foot } else { foot - q };
                let n = out.try_normalize().unwrap_or_else(|| {
                    let c = poly.vertices().iter().sum::<DVec2>() / poly.vertices().len() as f64;
                    (q - c).try_normalize().unwrap_or(DVec2::X)
                });
                let jp = [(3 * (k - 1), n.x), (3 * (k - 1) + 1, n.y)];
                sink(&jp, sd, p.static_clearance_m);
            }
        }
        people::rows(band, input.people, p, &mut self.jac2, &mut sink);
    }

    /// The true cost of `band`: soft residuals, obstacle penalties and any hard violation.
    pub fn merit(&mut self, band: &Band, input: &TebInput<'_>, p: &TebParams) -> f64 {
        let mut j = 0.0;
        self.residuals(band, input, p, |w, _, e| j += w * e * e);
        self.obstacles(band, input, p, |_, g, r| {
            let v = (r - g).max(0.0);
            j += p.w_obstacle * v * v + p.w_obstacle_linear * v;
        });
        let priced = |v: f64| {
            let v = v.max(0.0);
            HARD_PRICE * (v + v * v)
        };
        for k in 0..band.intervals() {
            let (a, b, dt) = (band.poses[k], band.poses[k + 1], band.dt[k]);
            let step = a.position().distance(b.position());
            j += priced(step - input.speed_limit * dt) + priced(step - p.max_step_m);
            j += priced((b.theta - a.theta).abs() - p.omega_max * dt);
            j += priced(p.dt_min_s - dt) + priced(dt - p.dt_max_s);
        }
        j
    }

    /// The Levenberg–Marquardt QP around `band`: Σ w(e + JΔz)² + λ‖Δz‖² + obstacle slacks,
    /// under the exact speed and step cones, turn-rate rows and ΔT bounds.
    pub fn assemble(
        &mut self,
        band: &Band,
        input: &TebInput<'_>,
        p: &TebParams,
        lambda: f64,
        qp: &mut Socp,
    ) {
        let m = band.intervals();
        let mut zbar = std::mem::take(&mut self.zbar);
        variables(band, &mut zbar);
        qp.reset(4 * m);
        let at = |j: &[(usize, f64)]| j.iter().map(|&(i, a)| a * zbar[i]).sum::<f64>();
        // w(e + J(z − z̄))² = w(Jz − (Jz̄ − e))².
        self.residuals(band, input, p, |w, j, e| qp.square(w, j, at(j) - e));
        for (i, &z) in zbar.iter().enumerate() {
            qp.square(lambda, &[(i, 1.0)], z);
        }
        // g(z̄) + J(z − z̄) + s ≥ R, s ≥ 0, priced w_q·s² + w_l·s.
        let mut row = std::mem::take(&mut self.jac);
        self.obstacles(band, input, p, |j, g, r| {
            let s = qp.new_var();
            row.clear();
            row.extend(j.iter().map(|&(i, a)| (i, -a)));
            row.push((s, -1.0));
            qp.at_most(&row, g - at(j) - r);
            qp.at_most(&[(s, -1.0)], 0.0);
            qp.square(p.w_obstacle, &[(s, 1.0)], 0.0);
            qp.linear(s, p.w_obstacle_linear);
        });
        self.jac = row;
        let start = band.poses[0];
        for k in 0..m {
            let dt = dt_var(m, k);
            // ‖p_{k+1} − p_k‖ ≤ v_lim·ΔT_k.
            let (ex, ey) = (coord(start, k, 0), coord(start, k, 1));
            let (nx, ny) = (coord(start, k + 1, 0), coord(start, k + 1, 1));
            let dx = diff(nx, ex);
            let dy = diff(ny, ey);
            qp.cone3([
                (&[(dt, input.speed_limit.max(0.0))], 0.0),
                (&dx.0[..dx.1], dx.2),
                (&dy.0[..dy.1], dy.2),
            ]);
            // ‖p_{k+1} − p_k‖ ≤ L_max.
            qp.cone3([
                (&[], p.max_step_m),
                (&dx.0[..dx.1], dx.2),
                (&dy.0[..dy.1], dy.2),
            ]);
            // |θ_{k+1} − θ_k| ≤ ω_max·ΔT_k.
            let (th, n, c) = diff(coord(start, k + 1, 2), coord(start, k, 2));
            for sign in [1.0, -1.0] {
                let mut row = [(dt, -p.omega_max); 3];
                for (r, &(i, a)) in row.iter_mut().zip(&th[..n]) {
                    *r = (i, sign * a);
                }
                // ±(θ_{k+1} − θ_k) − ω_max·ΔT_k ≤ 0: the θ terms, then the ΔT_k term after them.
                qp.at_most(&row[..n + 1], -sign * c);
            }
            // ΔT_min ≤ ΔT_k ≤ ΔT_max.
            qp.at_most(&[(dt, 1.0)], p.dt_max_s);
            qp.at_most(&[(dt, -1.0)], -p.dt_min_s);
        }
        self.zbar = zbar;
    }
}

/// One coordinate (0: x, 1: y, 2: θ) of pose k: a variable, or pose 0's fixed value.
#[derive(Debug, Clone, Copy)]
enum Coord {
    Var(usize),
    Fixed(f64),
}

fn coord(start: Pose, k: usize, axis: usize) -> Coord {
    let var = match axis {
        0 => x_var(k),
        1 => y_var(k),
        _ => theta_var(k),
    };
    var.map_or_else(
        || Coord::Fixed([start.x, start.y, start.theta][axis]),
        Coord::Var,
    )
}

/// a − b as an affine expression: (terms, how many, constant).
fn diff(a: Coord, b: Coord) -> ([(usize, f64); 2], usize, f64) {
    let mut t = [(0, 0.0); 2];
    let (mut n, mut c) = (0, 0.0);
    for (x, sign) in [(a, 1.0), (b, -1.0)] {
        match x {
            Coord::Var(i) => {
                t[n] = (i, sign);
                n += 1;
            }
            Coord::Fixed(v) => c += sign * v,
        }
    }
    (t, n, c)
}

/// The band's variables z (layout of `band::x_var`).
fn variables(band: &Band, z: &mut Vec<f64>) {
    z.clear();
    for s in &band.poses[1..] {
        z.extend([s.x, s.y, s.theta]);
    }
    z.extend_from_slice(&band.dt);
}
