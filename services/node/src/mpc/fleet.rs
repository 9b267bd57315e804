//! Another robot's plan when it stops coming (its host's link is cut, or a message was lost):
//! the last plan shifted in time while it is at most `deadlines.stale_plan_ticks` old, then a
//! constant-velocity stand-in from it, kept off by a margin that grows with its age like a stale
//! person's circle. A robot that drops off the network stays in the fleet, more cautiously.

use super::fallback::Fallback;
use fonav_shared_types::{Plan, Pose};

/// Each robot's latest plan and its tick.
#[derive(Debug, Clone, Default)]
pub struct FleetMemory {
    latest: Vec<Option<(u64, Plan)>>,
}

impl FleetMemory {
    /// Memory for a fleet of `robots`.
    pub fn new(robots: usize) -> Self {
        Self {
            latest: vec![None; robots],
        }
    }

    /// Keeps `plan` as robot `robot`'s latest if it is newer than the one held.
    pub fn remember(&mut self, robot: usize, tick: u64, plan: &Plan) {
        let Some(slot) = self.latest.get_mut(robot) else {
            return;
        };
        match slot {
            Some((t, p)) if *t < tick => {
                *t = tick;
                p.clone_from(plan);
            }
            Some(_) => {}
            None => *slot = Some((tick, plan.clone())),
        }
    }

    /// Robot `robot`'s stand-in for the fleet of tick `tick` (whose plans are of tick − 1),
    /// from its latest plan made at or after `start`, in `out`; false when none is held.
    pub fn stand_in(
        &self,
        fb: &Fallback,
        robot: usize,
        tick: u64,
        start: u64,
        out: &mut Plan,
    ) -> bool {
        let Some(Some((made, plan))) = self.latest.get(robot) else {
            return false;
        };
        let (Some(first), true) = (plan.states.first(), *made >= start && *made + 1 < tick) else {
            return false;
        };
        let age = tick - 1 - made;
        let n = plan.states.len();
        out.robot_id = plan.robot_id;
        out.states.clear();
        if age <= fb.stale_plan_ticks {
            // Shifted: state i of the stand-in is the plan's state i + age, the last repeated.
            out.states
                .extend((0..n).map(|i| plan.states[(i + age as usize).min(n - 1)]));
            out.margin_m = 0.0;
        } else {
            // Constant velocity from the plan's first step; state i is age + i ticks after it.
            let step = plan
                .states
                .get(1)
                .map_or(glam::DVec2::ZERO, |s| s.position() - first.position());
            out.states.extend((0..n).map(|i| {
                let p = first.position() + step * (age as usize + i) as f64;
                Pose::new(p.x, p.y, first.theta)
            }));
            let age_s = age as f64 * fb.tick_s;
            out.margin_m = (fb.growth_m_s * age_s).min(fb.max_growth_m);
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fallback() -> Fallback {
        super::super::fallback::test_fallback()
    }

    /// A plan of robot 1 driving +x at 0.1 m per tick from x = 0.
    fn driving() -> Plan {
        Plan {
            robot_id: 1,
            states: (0..4)
                .map(|i| Pose::new(0.1 * i as f64, 0.0, 0.0))
                .collect(),
            margin_m: 0.0,
        }
    }

    fn xs(p: &Plan) -> Vec<f64> {
        p.states.iter().map(|s| (s.x * 1e9).round() / 1e9).collect()
    }

    #[test]
    fn a_late_plan_is_shifted_then_replaced_by_a_growing_constant_velocity_stand_in() {
        let fb = fallback();
        let mut m = FleetMemory::new(2);
        m.remember(1, 10, &driving());
        let mut out = Plan::default();
        // Tick 11 wants the plans of tick 10: the real one is there, no stand-in.
        assert!(!m.stand_in(&fb, 1, 11, 0, &mut out));
        // Tick 13: the plan is 2 ticks late (≤ stale_plan_ticks), shifted by 2.
        assert!(m.stand_in(&fb, 1, 13, 0, &mut out));
        assert_eq!((xs(&out), out.margin_m), (vec![0.2, 0.3, 0.3, 0.3], 0.0));
        // Tick 14: 3 ticks late, constant velocity 0.1 m per tick from x = 0, state i at
        // 3 + i ticks; margin 0.5 m/s · 0.6 s = 0.3 m, capped at max_growth_m = 0.25 m.
        assert!(m.stand_in(&fb, 1, 14, 0, &mut out));
        assert_eq!(xs(&out), vec![0.3, 0.4, 0.5, 0.6]);
        assert_eq!(out.margin_m, 0.25);
    }

    #[test]
    fn plans_of_an_earlier_episode_or_older_than_the_held_one_are_not_used() {
        let fb = fallback();
        let mut m = FleetMemory::new(2);
        m.remember(1, 10, &driving());
        let mut older = driving();
        older.states[0].x = 9.0;
        m.remember(1, 8, &older);
        let mut out = Plan::default();
        assert!(m.stand_in(&fb, 1, 13, 0, &mut out));
        assert_eq!(out.states[0].x, 0.2, "the plan of tick 10 is kept");
        // An episode that began at tick 11 knows nothing of tick 10's plan.
        assert!(!m.stand_in(&fb, 1, 13, 11, &mut out));
        assert!(
            !m.stand_in(&fb, 0, 13, 0, &mut out),
            "robot 0 never planned"
        );
    }
}
