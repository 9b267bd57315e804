//! The band itself: M + 1 poses and M time intervals, its variable layout, its initialisation
//! (warm start) and its sampling in time.

use super::{TebInput, TebParams};
use fonav_shared_types::Pose;
use fonav_shared_types::geometry::{Ends, closest_on_polyline};
use fonav_shared_types::kinematics::wrap_angle_diff;
use glam::DVec2;

/// A timed elastic band: pose k is reached at t_k = Σ_{i<k} ΔT_i. Headings are unwrapped
/// along the band (θ_{k+1} − θ_k is the turn over interval k).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Band {
    /// Poses s_0 … s_M; s_0 is the robot.
    pub poses: Vec<Pose>,
    /// Time intervals ΔT_0 … ΔT_{M−1}, s.
    pub dt: Vec<f64>,
}

/// Where pose k's coordinates and interval k's ΔT sit in the variable vector z: poses 1…M as
/// (x, y, θ) triples, then the M intervals (pose 0 is fixed).
pub(super) fn x_var(k: usize) -> Option<usize> {
    (k > 0).then(|| 3 * (k - 1))
}
/// See [`x_var`].
pub(super) fn y_var(k: usize) -> Option<usize> {
    (k > 0).then(|| 3 * (k - 1) + 1)
}
/// See [`x_var`].
pub(super) fn theta_var(k: usize) -> Option<usize> {
    (k > 0).then(|| 3 * (k - 1) + 2)
}
/// See [`x_var`]: interval k of a band of `m` intervals.
pub(super) fn dt_var(m: usize, k: usize) -> usize {
    3 * m + k
}

impl Band {
    /// Intervals M.
    pub fn intervals(&self) -> usize {
        self.dt.len()
    }

    /// The time each pose is reached, s (t_0 = 0).
    pub fn times(&self) -> impl Iterator<Item = f64> + '_ {
        std::iter::once(0.0).chain(self.dt.iter().scan(0.0, |t, dt| {
            *t += dt;
            Some(*t)
        }))
    }

    /// The band's duration Σ ΔT_k, s.
    pub fn duration(&self) -> f64 {
        self.dt.iter().sum()
    }

    /// Speed over interval k, ‖p_{k+1} − p_k‖ / ΔT_k, m/s.
    pub fn speed(&self, k: usize) -> f64 {
        self.poses[k + 1]
            .position()
            .distance(self.poses[k].position())
            / self.dt[k].max(1e-9)
    }

    /// The position at time `t` (linear between poses; the last pose after the end).
    pub fn position_at(&self, t: f64) -> DVec2 {
        let mut t0 = 0.0;
        for (k, &dt) in self.dt.iter().enumerate() {
            if t <= t0 + dt {
                let f = ((t - t0) / dt.max(1e-12)).clamp(0.0, 1.0);
                return self.poses[k]
                    .position()
                    .lerp(self.poses[k + 1].position(), f);
            }
            t0 += dt;
        }
        self.poses.last().map_or(DVec2::ZERO, Pose::position)
    }

    /// Fills `out` with the positions at t = 0, ts, …, n·ts.
    pub fn sample(&self, ts: f64, n: usize, out: &mut Vec<DVec2>) {
        out.clear();
        out.extend((0..=n).map(|k| self.position_at(k as f64 * ts)));
    }

    /// Writes the optimised variables `z` (layout of [`x_var`]) into the band.
    pub(super) fn set_variables(&mut self, z: &[f64]) {
        let m = self.intervals();
        for k in 1..=m {
            let i = 3 * (k - 1);
            self.poses[k] = Pose::new(z[i], z[i + 1], z[i + 2]);
        }
        self.dt.copy_from_slice(&z[3 * m..4 * m]);
    }

    /// The first iterate of a plan: the reference points, each shifted sideways by the
    /// previous band's offset from the reference at that arc length (so a band keeps the side
    /// it passed on), headings along the segments from the robot's, and each ΔT_k the least
    /// the speed and turn-rate limits allow (so the iterate is feasible).
    pub(super) fn initialise(
        &mut self,
        input: &TebInput<'_>,
        m: usize,
        p: &TebParams,
        previous: Option<&Band>,
    ) {
        let r = input.reference;
        self.poses.clear();
        self.poses.push(input.start);
        let mut arc = 0.0;
        for k in 1..=m {
            let at = r
                .get(k)
                .or(r.last())
                .copied()
                .unwrap_or(input.start.position());
            let before = r.get(k - 1).or(r.last()).copied().unwrap_or(at);
            arc += at.distance(before);
            let offset = previous.map_or(0.0, |b| b.offset_at(r, arc));
            let tangent = (at - before).try_normalize().unwrap_or(DVec2::ZERO);
            let q = at + offset * tangent.perp();
            self.poses.push(Pose::new(q.x, q.y, 0.0));
        }
        // Headings: along each segment, unwrapped from the robot's; the last keeps its own.
        for k in 1..=m {
            let prev = self.poses[k - 1].theta;
            let d = if k < m {
                self.poses[k + 1].position() - self.poses[k].position()
            } else {
                self.poses[k].position() - self.poses[k - 1].position()
            };
            let dir = if d.length_squared() > 1e-12 {
                d.y.atan2(d.x)
            } else {
                prev
            };
            self.poses[k].theta = prev + wrap_angle_diff(dir - prev);
        }
        let v = input.speed_limit.max(1e-3);
        self.dt.clear();
        for k in 0..m {
            let (a, b) = (self.poses[k], self.poses[k + 1]);
            let need = (a.position().distance(b.position()) / v)
                .max((b.theta - a.theta).abs() / p.omega_max);
            self.dt.push(need.clamp(p.dt_min_s, p.dt_max_s));
        }
    }

    /// The signed sideways offset of this band from `reference` at arc length `s` along it
    /// (left positive), interpolated between the poses that bracket s; 0 beyond the band.
    fn offset_at(&self, reference: &[DVec2], s: f64) -> f64 {
        let mut last: Option<(f64, f64)> = None;
        for q in self.poses.iter().map(Pose::position) {
            let Some(foot) = closest_on_polyline(reference, q, Ends::Clamped) else {
                return 0.0;
            };
            let here = (foot.s, foot.left_offset(q));
            if let Some((s0, o0)) = last
                && s0 <= s
                && s <= here.0
            {
                let f = if here.0 - s0 > 1e-9 {
                    (s - s0) / (here.0 - s0)
                } else {
                    0.0
                };
                return o0 + f * (here.1 - o0);
            }
            last = Some(here);
        }
        0.0
    }
}
