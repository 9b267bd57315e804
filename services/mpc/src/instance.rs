//! A recorded MPC problem: everything one tick's solve depends on, owned and serialisable, so
//! benchmarks can re-solve real ticks (fonav's recorder writes them as JSON lines).

use crate::dynamics::State;
use crate::reference::LocalReference;
use fonav_shared_types::{Command, ObstacleForecast, Plan};
use serde::{Deserialize, Serialize};
use std::sync::{Arc, Mutex};

/// One tick's problem.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Instance {
    /// Robot that solved it.
    pub robot_id: u32,
    /// Tick within its episode.
    pub tick: u64,
    /// x_0.
    pub s0: State,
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
    /// Runs `f` on the instance viewed as the borrowed problem the solvers take.
    pub fn with_problem<R>(&self, f: impl FnOnce(&crate::problem::TickProblem<'_>) -> R) -> R {
        // The polygons were valid when recorded; a hand-edited bad one is skipped, not fatal.
        let statics: Vec<fonav_shared_types::Polygon> = self
            .statics
            .iter()
            .filter_map(|v| {
                let ring: Vec<glam::DVec2> = v.iter().map(|p| glam::DVec2::from(*p)).collect();
                fonav_shared_types::Polygon::new(&ring).ok()
            })
            .collect();
        let fleet: Vec<&Plan> = self.fleet.iter().collect();
        f(&crate::problem::TickProblem {
            s0: self.s0,
            last: self.last,
            local: &self.local,
            forecast: &self.forecast,
            statics: &statics,
            fleet: &fleet,
            neighbours: &self.neighbours,
        })
    }
}
