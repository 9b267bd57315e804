//! Robots that stopped publishing plans, kept where they were last seen.
//!
//! A robot that has completed its task parks at its goal and stops planning, so its plan drops
//! out of the fleet; the same happens to one whose MPC died. Either way it still stands there,
//! and a goal can lie on another robot's route (long-term: robot 2 parks at node 3, which
//! robot 1 passes on its way to node 2). Without this memory the other robots drive into it.

use fonav_shared_types::Plan;
use glam::DVec2;

/// The last position of every other robot seen in the fleet.
#[derive(Debug, Clone, Default)]
pub struct ParkedFleet {
    seen: Vec<(u32, DVec2)>,
}

impl ParkedFleet {
    /// Forgets everything (a new episode).
    pub fn clear(&mut self) {
        self.seen.clear();
    }

    /// Books this tick's `fleet` (plans of the previous tick; `own` is skipped) and writes into
    /// `parked` the last position of every robot seen before whose plan is missing now.
    pub fn update(&mut self, fleet: &[Plan], own: u32, parked: &mut Vec<DVec2>) {
        parked.clear();
        for (id, at) in &self.seen {
            if !fleet.iter().any(|p| p.robot_id == *id) {
                parked.push(*at);
            }
        }
        for plan in fleet.iter().filter(|p| p.robot_id != own) {
            // states[0] is where it planned from, states[1] where its command took it: where it
            // stands if it stops planning now.
            let Some(s) = plan.states.get(1).or(plan.states.first()) else {
                continue;
            };
            match self.seen.iter_mut().find(|(id, _)| *id == plan.robot_id) {
                Some(entry) => entry.1 = s.position(),
                None => self.seen.push((plan.robot_id, s.position())),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fonav_shared_types::Pose;

    fn plan(id: u32, x: f64) -> Plan {
        Plan {
            robot_id: id,
            states: vec![Pose::new(x, 0.0, 0.0), Pose::new(x + 0.1, 0.0, 0.0)],
            margin_m: 0.0,
        }
    }

    #[test]
    fn a_robot_whose_plan_stops_stays_where_its_last_command_took_it() {
        let mut f = ParkedFleet::default();
        let mut parked = Vec::new();
        f.update(&[plan(1, 2.0), plan(0, 5.0)], 0, &mut parked);
        assert!(parked.is_empty());
        f.update(&[plan(0, 5.0)], 0, &mut parked);
        assert_eq!(parked, vec![DVec2::new(2.1, 0.0)]);
        // It plans again: no longer parked.
        f.update(&[plan(1, 3.0)], 0, &mut parked);
        assert!(parked.is_empty());
        f.clear();
        f.update(&[], 0, &mut parked);
        assert!(parked.is_empty());
    }
}
