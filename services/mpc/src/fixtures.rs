//! Hand-checkable scenes shared by the tests: geometry for the reference shaping (detour,
//! lane), a robot beside another for the fleet terms (cost, constraints).

use fonav_shared_types::StaticMap;
use fonav_shared_types::geometry::MapSpec;
use glam::DVec2;

/// A corridor along x, free for the robot's centre between y = 0 and y = 2 (walls already
/// inflated), 20 m long.
pub fn corridor() -> StaticMap {
    StaticMap::from_spec(&MapSpec {
        name: "corridor".into(),
        boundary: vec![[-1.0, -2.0], [21.0, -2.0], [21.0, 4.0], [-1.0, 4.0]],
        obstacles: vec![
            vec![[-1.0, -2.0], [21.0, -2.0], [21.0, 0.0], [-1.0, 0.0]],
            vec![[-1.0, 2.0], [21.0, 2.0], [21.0, 4.0], [-1.0, 4.0]],
        ],
    })
    .unwrap()
}

/// 21 points 0.2 m apart along y = `y` from x = 0, travelling +x.
pub fn line(y: f64) -> Vec<DVec2> {
    (0..=20).map(|k| DVec2::new(0.2 * k as f64, y)).collect()
}

/// A robot standing at the origin facing +x (its reference there too, v_ref = 0) with another
/// robot planned at (0, 0.4) over the whole horizon, nothing else around.
pub struct FleetScene {
    /// r_0 … r_N, all at the origin.
    pub local: crate::reference::LocalReference,
    /// The other robot's plan, N + 1 states at (0, 0.4).
    pub plan: fonav_shared_types::Plan,
    /// No people.
    pub forecast: fonav_shared_types::ObstacleForecast,
    /// No walkers, nobody parked.
    pub neighbours: crate::neighbours::Neighbours,
}

impl FleetScene {
    /// The scene for horizon `n`.
    pub fn new(n: usize) -> Self {
        Self {
            local: crate::reference::LocalReference {
                points: vec![DVec2::ZERO; n + 1],
                final_heading: 0.0,
                v_ref: 0.0,
            },
            plan: fonav_shared_types::Plan {
                robot_id: 9,
                states: vec![fonav_shared_types::Pose::new(0.0, 0.4, 0.0); n + 1],
                margin_m: 0.0,
            },
            forecast: Default::default(),
            neighbours: Default::default(),
        }
    }

    /// Its problem, with the other robot's plan in the fleet.
    pub fn problem(&self) -> crate::problem::TickProblem<'_> {
        crate::problem::TickProblem {
            s0: fonav_shared_types::Pose::default(),
            last: fonav_shared_types::Command::default(),
            local: &self.local,
            forecast: &self.forecast,
            statics: &[],
            fleet: crate::problem::Fleet::new(std::slice::from_ref(&self.plan), 0),
            neighbours: &self.neighbours,
        }
    }
}
