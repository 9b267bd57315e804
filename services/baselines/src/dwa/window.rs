//! The dynamic window and the motion inside it: the grid of (v, ω) reachable within one tick,
//! and the exact unicycle arcs along which each candidate is held for N ticks.

use super::Dwa;
use fonav_shared_types::kinematics::wrap_angle;
use fonav_shared_types::{Command, Pose};

impl Dwa {
    /// The grid of the dynamic window around `last`: speeds reachable within one tick, v ≥ 0.
    pub(super) fn dynamic_window(&self, last: Command) -> (Vec<f64>, Vec<f64>) {
        let (p, ts, (v, w)) = (&self.params, self.ts, (last.v, last.omega));
        let reach_v = (v + self.acc_min * ts, v + self.acc_max * ts);
        let reach_w = (w - self.alpha_max * ts, w + self.alpha_max * ts);
        let vs = axis(reach_v, (0.0, self.v_max), v, p.vel_resolution);
        let w_max = self.omega_max;
        let ws = axis(reach_w, (-w_max, w_max), w, p.ang_resolution);
        (vs, ws)
    }
}

/// Grid values of one window axis: `reach` ∩ `admissible`, on multiples of `res`, plus both ends
/// and `current`. An empty intersection collapses to the reachable value nearest the admissible
/// range, because the rate limits are physical and the range is not (e.g. v ≥ 0 while reversing).
fn axis(reach: (f64, f64), admissible: (f64, f64), current: f64, res: f64) -> Vec<f64> {
    let (lo, hi) = (reach.0.max(admissible.0), reach.1.min(admissible.1));
    let x = admissible.0.clamp(reach.0, reach.1);
    let (lo, hi) = if lo <= hi { (lo, hi) } else { (x, x) };
    let mut out = vec![lo, hi, current.clamp(lo, hi)];
    if res > 0.0 {
        // On multiples of res, so that 0 (straight, at rest) is on the grid whenever reachable.
        let k0 = (lo / res - 1e-9).ceil() as i64;
        let k1 = (hi / res + 1e-9).floor() as i64;
        out.extend((k0..=k1).map(|k| (k as f64 * res).clamp(lo, hi)));
    }
    out.sort_by(f64::total_cmp);
    out.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    out
}

/// One tick of the unicycle along the exact arc of a constant command.
pub(super) fn arc(p: Pose, u: Command, dt: f64) -> Pose {
    let theta = p.theta + u.omega * dt;
    let (x, y) = if u.omega.abs() < 1e-9 {
        (u.v * dt * p.theta.cos(), u.v * dt * p.theta.sin())
    } else {
        let r = u.v / u.omega;
        (
            r * (theta.sin() - p.theta.sin()),
            -r * (theta.cos() - p.theta.cos()),
        )
    };
    Pose::new(p.x + x, p.y + y, wrap_angle(theta))
}

/// N + 1 poses of `u` held constant from `start`, into `out`.
pub(super) fn roll_out(start: Pose, u: Command, dt: f64, n: usize, out: &mut Vec<Pose>) {
    out.clear();
    out.push(start);
    for _ in 0..n {
        let last = out[out.len() - 1];
        out.push(arc(last, u, dt));
    }
}
