//! A recorded MPC problem: everything one tick's solve depends on, owned and serialisable, so
//! benchmarks can re-solve real ticks (fonav's recorder writes them as JSON lines).

use crate::cost::merit;
use crate::dynamics::rollout;
use crate::params::MpcParams;
use crate::problem::{Fleet, TickProblem};
use crate::reference::LocalReference;
use fonav_shared_types::{Command, ObstacleForecast, Plan, Pose};
use serde::{Deserialize, Serialize};
use std::sync::{Arc, Mutex};

/// One tick's problem.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Instance {
    /// Robot that solved it.
    pub robot_id: u32,
    /// Tick within its episode.
    pub tick: u64,
    /// x_0 (recorded as [x, y, θ]).
    #[serde(with = "state_array")]
    pub s0: Pose,
    /// u_{−1}.
    pub last: Command,
    /// Local reference and v_ref.
    pub local: LocalReference,
    /// Obstacles the robot saw.
    pub forecast: ObstacleForecast,
    /// Inflated static polygons in play (vertices).
    pub statics: Vec<Vec<[f64; 2]>>,
    /// Other robots' plans.
    pub fleet: Vec<Plan>,
    /// The warm start (shifted previous solution, before clamping).
    pub warm: Vec<Command>,
    /// Whether the warm start came from a previous solution.
    pub had_previous: bool,
    /// People with velocities, parked robots, passing side (absent in older recordings).
    #[serde(default)]
    pub neighbours: crate::neighbours::Neighbours,
}

/// Where an [`crate::Mpc`] puts the instances it solves, when asked to record.
pub type Recorder = Arc<Mutex<Vec<Instance>>>;

impl Instance {
    /// The true cost (merit) of the inputs `u` on this instance: what SCP keeps its best
    /// iterate by, with the hard constraints priced as exact penalties; the yardstick to
    /// compare other solvers' inputs with. `u` is rolled out from x_0 as given (not clamped).
    pub fn merit(&self, p: &MpcParams, u: &[Command]) -> f64 {
        let mut xs = Vec::new();
        rollout(self.s0, u, p.ts, &mut xs);
        self.with_problem(|tp| merit(p, tp, u, &xs))
    }

    /// Solves the instance with PANOC from its warm start (`mpc.solver = "panoc"`'s solve, with
    /// the settings `s` and the deadline `mpc.deadline_s` from now).
    pub fn solve_panoc(&self, p: &MpcParams, s: &crate::PanocSettings) -> crate::PanocSolution {
        let deadline =
            std::time::Instant::now() + std::time::Duration::from_secs_f64(p.cfg.deadline_s.get());
        self.with_problem(|tp| crate::panoc::solve(p, tp, &self.warm, s, deadline))
    }

    /// Runs `f` on the instance viewed as the borrowed problem the solvers take.
    pub(crate) fn with_problem<R>(&self, f: impl FnOnce(&TickProblem<'_>) -> R) -> R {
        // The polygons were valid when recorded; a hand-edited bad one is skipped, not fatal.
        let statics: Vec<fonav_shared_types::Polygon> = self
            .statics
            .iter()
            .filter_map(|v| {
                let ring: Vec<glam::DVec2> = v.iter().map(|p| glam::DVec2::from(*p)).collect();
                fonav_shared_types::Polygon::new(&ring).ok()
            })
            .collect();
        f(&TickProblem {
            s0: self.s0,
            last: self.last,
            local: &self.local,
            forecast: &self.forecast,
            statics: &statics,
            fleet: Fleet::new(&self.fleet, self.robot_id),
            neighbours: &self.neighbours,
        })
    }
}

/// x_0 as the array [x, y, θ] in which recordings have always stored it, so that older
/// recordings still load.
mod state_array {
    use fonav_shared_types::Pose;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer>(s: &Pose, ser: S) -> Result<S::Ok, S::Error> {
        s.to_array().serialize(ser)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(de: D) -> Result<Pose, D::Error> {
        let [x, y, theta] = <[f64; 3]>::deserialize(de)?;
        Ok(Pose::new(x, y, theta))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn x0_is_recorded_as_an_array() {
        let inst = Instance {
            robot_id: 1,
            tick: 2,
            s0: Pose::new(1.5, -2.0, 0.25),
            last: Command::default(),
            local: LocalReference::default(),
            forecast: ObstacleForecast::default(),
            statics: Vec::new(),
            fleet: Vec::new(),
            warm: Vec::new(),
            had_previous: false,
            neighbours: Default::default(),
        };
        let json = serde_json::to_string(&inst).expect("serialises");
        assert!(json.contains(r#""s0":[1.5,-2.0,0.25]"#), "{json}");
        let back: Instance = serde_json::from_str(&json).expect("deserialises");
        assert_eq!(back, inst);
    }
}
