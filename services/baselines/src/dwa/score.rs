//! Scoring a rollout: the bodies it must keep clear of at each step, its clearances, and its
//! cost against the tick's speed target, aim point and limits (the \[WTA\] terms).

use super::Dwa;
use fonav_shared_types::kinematics::wrap_angle;
use fonav_shared_types::{Observation, Pose};
use glam::DVec2;

/// What every candidate of one tick is scored against.
pub(super) struct Tick {
    /// The speed the robot should go, m/s.
    pub(super) v_target: f64,
    /// The local reference point N samples ahead, with its segment's heading.
    pub(super) aim: Pose,
    /// Least static clearance (beyond the robot radius) a rollout may keep, m.
    pub(super) static_limit: f64,
    /// Least gap to a person's or robot's body a rollout may keep, m.
    pub(super) dynamic_limit: f64,
}

impl Dwa {
    /// Fills `bodies_at` for steps 0..=N: people (predicted) and the other robots (planned).
    pub(super) fn fill_bodies(&mut self, obs: &Observation<'_>) {
        let (n, me) = (self.params.horizon, self.robot_id);
        let person = self.robot_radius + self.person_radius;
        let robot = 2.0 * self.robot_radius;
        let now: Vec<DVec2> = obs.people.iter().filter_map(|t| t.current()).collect();
        self.bodies_at.resize_with(n + 1, Vec::new);
        for (k, slot) in self.bodies_at.iter_mut().enumerate() {
            slot.clear();
            if k == 0 || obs.prediction.samples.is_empty() {
                // Without a prediction, people are taken to stand still.
                slot.extend(now.iter().map(|&q| (q, person)));
            } else {
                // A short prediction holds its last step rather than dropping the person.
                let at_k = obs.prediction.samples.iter();
                let at_k = at_k.filter_map(|s| s.get(k - 1).or(s.last()));
                slot.extend(at_k.flatten().map(|&q| (q, person)));
            }
            for plan in obs.fleet.iter().filter(|p| p.robot_id != me) {
                // Their plan is one tick older than ours, as in the MPC.
                let j = (k + 1).min(plan.states.len().saturating_sub(1));
                slot.extend(plan.states.get(j).map(|s| (s.position(), robot)));
            }
        }
    }

    /// Clearances at step k from `p`: beyond the robot radius to static obstacles, and the gap
    /// between the robot's body and the nearest person's or robot's.
    pub(super) fn clearances(&self, k: usize, p: DVec2) -> (f64, f64) {
        let stc = self
            .map
            .as_ref()
            .map_or(f64::INFINITY, |m| m.obstacle_distance(p));
        let gaps = self.bodies_at[k]
            .iter()
            .map(|&(q, contact)| q.distance(p) - contact);
        (stc - self.robot_radius, gaps.fold(f64::INFINITY, f64::min))
    }

    /// The cost of a rollout, or `None` when it comes closer than the tick's limits.
    pub(super) fn cost(&self, t: &Tick, v: f64, poses: &[Pose]) -> Option<f64> {
        let p = &self.params;
        let (mut stc, mut dynamic, mut intrusion) = (f64::INFINITY, f64::INFINITY, 0.0);
        for (k, pose) in poses.iter().enumerate().skip(1) {
            let (s, d) = self.clearances(k, pose.position());
            (stc, dynamic) = (stc.min(s), dynamic.min(d));
            intrusion += (p.personal_space_m - d).max(0.0);
        }
        // The tolerance keeps a rollout that exactly holds the current clearance admissible.
        if stc < t.static_limit - 1e-9 || dynamic < t.dynamic_limit - 1e-9 {
            return None;
        }
        let end = poses.last()?;
        let to_aim = t.aim.position() - end.position();
        let bearing = if to_aim.length() > 1e-6 {
            to_aim.y.atan2(to_aim.x)
        } else {
            t.aim.theta
        };
        let deviation = self
            .window
            .iter()
            .map(|r| r.position.distance(end.position()))
            .fold(f64::INFINITY, f64::min);
        let steps = poses.len().saturating_sub(1).max(1) as f64;
        Some(
            p.q_speed * (v - t.v_target).abs()
                + p.q_goal_dir * wrap_angle(bearing - end.theta).abs()
                + p.q_ref_deviation * if deviation.is_finite() { deviation } else { 0.0 }
                // Clearance can only be ≤ 0 when the robot already is that close.
                + p.q_stc_obstacle * inverse_within(stc, p.static_influence_m)
                + p.q_dyn_obstacle * inverse_within(dynamic, p.dynamic_influence_m)
                + p.q_social * intrusion / steps,
        )
    }
}

/// 1/d − 1/influence inside the influence distance, 0 beyond: the \[WTA\] 1/d term made continuous
/// and local.
fn inverse_within(d: f64, influence: f64) -> f64 {
    if d < influence {
        1.0 / d.max(1e-3) - 1.0 / influence
    } else {
        0.0
    }
}
