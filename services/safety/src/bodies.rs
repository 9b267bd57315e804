//! The moving bodies the filter keeps the robot from closing on: people from their tracks,
//! other robots from their last plans, each a disc that drifts at constant velocity and grows.

use crate::params::SafetyParams;
use fonav_shared_types::{Plan, Track};
use glam::DVec2;

/// A body's reachable set: at look-ahead t, the disc around `centre + velocity·(t + age)` of
/// radius `radius + growth·(t + age)`, where `radius` already holds the robot's own.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Body {
    /// Where it was seen, m.
    pub centre: DVec2,
    /// Its velocity, m/s.
    pub velocity: DVec2,
    /// Contact distance between the centres (both radii and the margin), m.
    pub radius: f64,
    /// Growth of the disc, m/s.
    pub growth: f64,
    /// How old the sighting is, s.
    pub age: f64,
}

impl Body {
    /// The disc's centre and radius at look-ahead `t`.
    pub fn at(&self, t: f64) -> (DVec2, f64) {
        let s = t + self.age;
        (
            self.centre + s * self.velocity,
            self.radius + self.growth * s,
        )
    }
}

/// The people of `tracks` (`age` s old), each moving at its last step's velocity.
pub fn people(p: &SafetyParams, tracks: &[Track], age: f64, out: &mut Vec<Body>) {
    let radius = p.robot_radius + p.person_radius + p.margin;
    out.extend(tracks.iter().filter_map(|t| {
        Some(Body {
            centre: t.current()?,
            velocity: t.last_step() / p.ts,
            radius,
            growth: p.deviation,
            age,
        })
    }));
}

/// The other robots of `fleet` (plans of the previous tick): where each plan puts its robot
/// now, moving at the plan's next step.
pub fn robots(p: &SafetyParams, fleet: &[Plan], me: Option<u32>, out: &mut Vec<Body>) {
    let radius = 2.0 * p.robot_radius + p.margin;
    out.extend(
        fleet
            .iter()
            .filter(|plan| Some(plan.robot_id) != me)
            .filter_map(|plan| {
                let now = plan.states.get(1).or(plan.states.first())?.position();
                let next = plan.states.get(2).map_or(now, |s| s.position());
                Some(Body {
                    centre: now,
                    velocity: (next - now) / p.ts,
                    radius: radius + plan.margin_m,
                    growth: p.deviation,
                    age: 0.0,
                })
            }),
    );
}
