//! The local reference for one tick (§5.6): N + 1 points spaced v_ref·ts along the base
//! reference from the docking point, and the speed reference v_ref.

use crate::params::MpcParams;
use fonav_shared_types::kinematics::{rk4_step, wrap_angle_diff};
use fonav_shared_types::reference::Progress;
use fonav_shared_types::{Command, Pose, ReferenceSample};
use glam::DVec2;

/// Points r_0 … r_N along the base reference and the speed reference for this tick.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LocalReference {
    /// N + 1 points; p_{k+1} is held near the segment [r_k, r_{k+1}].
    pub points: Vec<DVec2>,
    /// Heading of the last point (terminal heading term).
    pub final_heading: f64,
    /// Speed reference, m/s, the same for every step.
    pub v_ref: f64,
}

impl LocalReference {
    /// Stops the reference at arc length `stop_s`: every point beyond collapses onto that
    /// point, and v_ref falls so that the plan arrives there at rest (2·stop_s / horizon_s).
    pub fn stop_at(&mut self, stop_s: f64, horizon_s: f64) {
        let mut stop = self.points.first().copied().unwrap_or_default();
        let mut s = 0.0;
        for w in self.points.windows(2) {
            let seg = w[0].distance(w[1]);
            if s + seg >= stop_s {
                stop = w[0].lerp(w[1], ((stop_s - s) / seg.max(1e-12)).clamp(0.0, 1.0));
                break;
            }
            s += seg;
            stop = w[1];
        }
        let mut s = 0.0;
        for j in 1..self.points.len() {
            s += self.points[j].distance(self.points[j - 1]);
            if s > stop_s {
                self.points[j] = stop;
            }
        }
        self.v_ref = self.v_ref.min(2.0 * stop_s.max(0.0) / horizon_s);
    }

    /// Fills the reference from the docking index of `progress`.
    ///
    /// `p.base_speed` is the nominal speed; near the goal on the last leg the speed reference falls
    /// to 2·dist/(N·ts) so the robot arrives at rest (the authors let it rise to 1.5 m/s first;
    /// fonav never asks for more than the nominal speed).
    pub fn update(
        &mut self,
        reference: &[ReferenceSample],
        progress: &Progress,
        route_len: usize,
        position: DVec2,
        goal: DVec2,
        p: &MpcParams,
    ) {
        let (base_speed, horizon, ts) = (p.base_speed, p.n, p.ts);
        self.points.clear();
        let d_goal = goal.distance(position);
        self.v_ref = if progress.is_final_leg(reference, route_len)
            && d_goal < base_speed * horizon as f64 * ts
        {
            (2.0 * d_goal / (horizon as f64 * ts)).min(base_speed)
        } else {
            base_speed
        };
        let Some(start) = reference.get(progress.docking()) else {
            self.points.resize(horizon + 1, position);
            return;
        };
        // Start from the robot's projection onto the base polyline around the docking sample (a
        // docking sample behind the robot would hold it back), then walk at arc-length steps of
        // v_ref·ts (at least 1 cm so a stopping robot still sees the path's direction).
        let spacing = (self.v_ref * ts).max(0.01);
        let d = progress.docking();
        let (mut seg, mut at) = (d, start.position);
        let mut best = start.position.distance_squared(position);
        for i in d.saturating_sub(1)..(d + 1).min(reference.len().saturating_sub(1)) {
            let (a, b) = (reference[i].position, reference[i + 1].position);
            let ab = b - a;
            let t = if ab.length_squared() > 0.0 {
                ((position - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let q = a + t * ab;
            if q.distance_squared(position) < best {
                best = q.distance_squared(position);
                (seg, at) = (i, q);
            }
        }
        self.points.push(at);
        for _ in 0..horizon {
            let mut left = spacing;
            while left > 0.0 {
                let Some(next) = reference.get(seg + 1) else {
                    break;
                };
                let gap = at.distance(next.position);
                if gap > left {
                    at += (next.position - at) * (left / gap);
                    left = 0.0;
                } else {
                    left -= gap;
                    at = next.position;
                    seg += 1;
                }
            }
            self.points.push(at);
        }
        self.final_heading = reference.get(seg).map_or(start.heading, |r| r.heading);
    }

    /// A warm start without a previous plan (first tick, or a restarted MPC): `p.n` commands
    /// that steer from `s0` towards r_1, r_2, … at v_ref, within the limits from `last`.
    ///
    /// Cruising straight ahead instead sends the first iterate into the shelf beside a robot
    /// that was turning, and a linearisation inside a polygon can push the plan through it.
    pub fn steer_along(&self, s0: Pose, last: Command, p: &MpcParams, out: &mut Vec<Command>) {
        out.clear();
        let (mut s, mut prev) = (s0, last);
        for k in 1..=p.n {
            let Some(target) = self.points.get(k).or(self.points.last()) else {
                break;
            };
            let to = *target - s.position();
            let turn = wrap_angle_diff(to.y.atan2(to.x) - s.theta);
            // Slower the more it has to turn, on the spot beyond 90° (a unicycle that drives
            // on while turning hard sweeps into whatever is beside it).
            let v = self.v_ref * turn.cos().max(0.0);
            let u = p.limits.clamp(Command::new(v, turn / p.ts), prev, p.ts);
            s = rk4_step(s, u, p.ts);
            out.push(u);
            prev = u;
        }
        out.resize(p.n, Command::new(self.v_ref, 0.0));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fonav_shared_types::reference::sample_route;

    fn params() -> MpcParams {
        let mut p = MpcParams::from_config(&fonav_rt_config::Config::default_config());
        (p.base_speed, p.n, p.ts) = (1.2, 20, 0.2);
        p
    }

    #[test]
    fn points_are_spaced_v_ref_ts_along_the_path() {
        let route = [DVec2::ZERO, DVec2::new(20.0, 0.0)];
        let r = sample_route(&route, 0.3);
        let mut p = Progress::new();
        p.update(&r, DVec2::new(0.3, 0.05));
        let mut l = LocalReference::default();
        l.update(
            &r,
            &p,
            2,
            DVec2::new(0.3, 0.05),
            DVec2::new(20.0, 0.0),
            &params(),
        );
        assert_eq!(l.points.len(), 21);
        assert_eq!(l.v_ref, 1.2);
        // From the robot's projection (0.3, 0), 0.24 m apart: the 20th is 4.8 m further on.
        assert!((l.points[0] - DVec2::new(0.3, 0.0)).length() < 1e-9);
        assert!(
            (l.points[20] - DVec2::new(5.1, 0.0)).length() < 1e-6,
            "{}",
            l.points[20]
        );
        l.update(
            &r,
            &p,
            2,
            DVec2::new(0.4, 0.05),
            DVec2::new(20.0, 0.0),
            &params(),
        );
        assert!(
            (l.points[0] - DVec2::new(0.4, 0.0)).length() < 1e-9,
            "{}",
            l.points[0]
        );
    }

    #[test]
    fn speed_reference_falls_near_the_goal() {
        let route = [DVec2::ZERO, DVec2::new(2.0, 0.0)];
        let r = sample_route(&route, 0.3);
        let mut p = Progress::new();
        p.update(&r, DVec2::new(1.0, 0.0));
        let mut l = LocalReference::default();
        l.update(
            &r,
            &p,
            2,
            DVec2::new(1.0, 0.0),
            DVec2::new(2.0, 0.0),
            &params(),
        );
        // 1 m from the goal: 2·1/4 = 0.5 m/s; the points stop at the goal.
        assert!((l.v_ref - 0.5).abs() < 1e-12);
        assert!((l.points[20] - DVec2::new(2.0, 0.0)).length() < 1e-9);
    }

    #[test]
    fn a_cold_start_turns_towards_the_reference_within_the_limits() {
        // At rest at the origin facing +y, the reference along +x: the first command turns
        // right as hard as allowed, min(π/2 / 0.2 s, ω_max 0.5, α_max 3 · 0.2 = 0.6) = 0.5 rad/s,
        // on the spot (90° off: v_ref · cos 90° = 0); the heading comes round towards +x and
        // the robot drives off along it.
        let p = params();
        let l = LocalReference {
            points: (0..=20).map(|k| DVec2::new(0.24 * k as f64, 0.0)).collect(),
            final_heading: 0.0,
            v_ref: 1.2,
        };
        let mut u = Vec::new();
        let s0 = Pose::new(0.0, 0.0, std::f64::consts::FRAC_PI_2);
        l.steer_along(s0, Command::default(), &p, &mut u);
        assert_eq!(u.len(), 20);
        assert!((u[0].omega + 0.5).abs() < 1e-12, "{:?}", u[0]);
        assert!(u[0].v.abs() < 1e-12, "{:?}", u[0]);
        let mut xs = Vec::new();
        crate::dynamics::rollout(s0, &u, p.ts, &mut xs);
        let end = xs[20];
        assert!(end.theta.abs() < 0.5, "heading {}", end.theta);
        assert!(end.x > 2.0 && end.y.abs() < 1.0, "{end:?}");
    }
}
