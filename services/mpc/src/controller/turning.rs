//! The controller's side of turning in place (crate::turn): where the route lies ahead, who is
//! near, and the output while it turns.

use super::Mpc;
use crate::problem::Fleet;
use crate::turn::{AHEAD_M, Situation};
use fonav_shared_types::{ControlOutput, Observation, Outcome, Plan};

impl Mpc {
    /// The command while the robot turns in place towards its route with nobody near, else
    /// `None` (the MPC solves). Its plan stands where it is, for the other robots.
    pub(super) fn turn_around(&mut self, obs: &Observation<'_>) -> Option<ControlOutput> {
        let (s0, pos) = (obs.pose, obs.pose.position());
        // The path's own direction from the docking point: the bearing of a reference point
        // from the robot points sideways wherever the robot is off the path (a cut corner).
        let ahead = self.local.points.first().and_then(|&r0| {
            let r = self
                .local
                .points
                .iter()
                .find(|r| r.distance(r0) >= AHEAD_M)?;
            Some(*r - r0)
        });
        let people = self.neighbours.walkers.iter().map(|w| w.position);
        let robots = Fleet::new(obs.fleet, self.robot_id)
            .iter()
            .filter_map(|plan| plan.states.first().map(|s| s.position()));
        let nearest = people
            .chain(robots)
            .map(|q| q.distance(pos))
            .fold(f64::INFINITY, f64::min);
        let now = Situation {
            s0,
            last: obs.last_command,
            ahead,
            nearest,
        };
        // Summed only when a turn would start (O(samples) from the docking point).
        let rest = &self.reference[self.progress.docking().min(self.reference.len())..];
        let remaining = || {
            rest.windows(2)
                .map(|w| w[0].position.distance(w[1].position))
                .sum()
        };
        let u = self.turn.update(&self.p.turn, &now, remaining)?;
        // The MPC starts afresh once the turn is done: its last plan drove the other way.
        self.previous = None;
        let plan = Plan {
            robot_id: self.robot_id,
            states: vec![s0; self.p.n + 1],
            margin_m: 0.0,
        };
        Some(ControlOutput::new(u, Some(plan), Outcome::TurnInPlace))
    }
}
