//! The two seams between an algorithm and a world: `Predictor` and `Controller`.
//!
//! The simulator, the multi-process pipeline and tests all drive algorithms only through these.

use crate::domain::{Command, ObstacleForecast, Plan, Pose, Prediction, Track};
use crate::geometry::StaticMap;
use glam::DVec2;

/// Turns tracked people into predicted future positions.
pub trait Predictor: Send {
    /// Short name used in reports (`cvm`, `ncvm`, `enll`…).
    fn name(&self) -> &str;
    /// Predicts `horizon` steps for every track into `out` (cleared first).
    fn predict(&mut self, tracks: &[Track], horizon: usize, out: &mut Prediction);
}

/// A point on a robot's base reference path.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ReferenceSample {
    /// Position, world metres.
    pub position: DVec2,
    /// Heading of the segment it lies on.
    pub heading: f64,
    /// Index (into the route) of the node this sample heads for.
    pub target_node: usize,
}

/// What a robot is asked to do: follow a base reference path to its goal.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RobotTask {
    /// Robot identity.
    pub robot_id: u32,
    /// The route's node positions, world metres.
    pub route: Vec<DVec2>,
    /// The base reference, resampled at fixed spacing along the route.
    pub reference: Vec<ReferenceSample>,
    /// Final pose (last node, heading of the last segment).
    pub goal: Pose,
}

/// Everything a controller sees at one tick.
#[derive(Debug, Clone, Copy)]
pub struct Observation<'a> {
    /// Tick number since the start of the episode.
    pub tick: u64,
    /// The robot's measured pose.
    pub pose: Pose,
    /// The command applied over the previous tick.
    pub last_command: Command,
    /// Current positions of the people, one per track.
    pub people: &'a [Track],
    /// Predicted obstacles (may have no slots when the controller runs without predictions).
    pub obstacles: &'a ObstacleForecast,
    /// Raw predicted samples (for controllers that use them directly, e.g. DWA-CVM).
    pub prediction: &'a Prediction,
    /// The fleet's latest plans (from the previous tick); a controller skips its own by `robot_id`.
    pub fleet: &'a [Plan],
    /// How old `people` is, s: 0 when the tracks are of this tick, one tick when a late
    /// tracker's previous ones stand in (the safety filter grows their reach by it).
    pub people_age_s: f64,
}

/// The solver of an MPC's tick problem (`mpc.solver`).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "kebab-case")]
pub enum MpcSolver {
    /// Sequential convex programming, each QP on Clarabel (`"scp-clarabel"`).
    ScpClarabel,
    /// OpEn's PANOC inside its penalty loop on the true cost, the authors' solver (`"panoc"`).
    Panoc,
}

impl MpcSolver {
    /// The name as written in the configuration.
    pub fn name(self) -> &'static str {
        match self {
            MpcSolver::ScpClarabel => "scp-clarabel",
            MpcSolver::Panoc => "panoc",
        }
    }
}

/// How a tick's command was obtained: solved, or which fallback was taken.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "kebab-case")]
pub enum Outcome {
    /// The controller's own answer (for a solver: converged).
    Solved,
    /// The solver stopped at its iteration limit; its iterate was used.
    IterationLimit,
    /// Out of time: the best feasible iterate was used.
    DeadlineBestIterate,
    /// The previous plan, shifted by one tick, was used.
    ShiftedPlan,
    /// Braking within the robot's limits.
    Brake,
    /// Turning in place towards the route, no solve (`mpc.turn_around_deg`).
    TurnInPlace,
}

/// What the passive-safety filter did to a tick's command.
#[derive(
    Debug,
    Clone,
    Copy,
    Default,
    PartialEq,
    Eq,
    Hash,
    PartialOrd,
    Ord,
    serde::Serialize,
    serde::Deserialize,
)]
#[serde(rename_all = "kebab-case")]
pub enum Intervention {
    /// Nothing: the command was passively safe (or no filter ran).
    #[default]
    None,
    /// The command was replaced by the passively safe one nearest to it.
    Replaced,
    /// No admissible command was passively safe; the one that meets anyone latest was sent.
    Unavoidable,
    /// Someone walking on would have reached the robot on its way; an evasive command was sent.
    Evaded,
}

/// A way past the people near the route, as the MPC's decisions choose it (`mpc.decisions`,
/// `mpc.stall_decisions_s`).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "kebab-case")]
pub enum Decision {
    /// Along the route (today's reference, keep-right lean on the predictions).
    Go,
    /// Off the route to the right near people.
    PassRight,
    /// Off the route to the left near people.
    PassLeft,
    /// Stop short of where the people will walk, and let them by.
    Yield,
}

impl Decision {
    /// Every decision, in the order they are solved and break ties.
    pub const ALL: [Decision; 4] = [
        Decision::Go,
        Decision::PassRight,
        Decision::PassLeft,
        Decision::Yield,
    ];

    /// Its name in records and pictures (`go`, `pass-right`, `pass-left`, `yield`).
    pub fn name(self) -> &'static str {
        match self {
            Decision::Go => "go",
            Decision::PassRight => "pass-right",
            Decision::PassLeft => "pass-left",
            Decision::Yield => "yield",
        }
    }
}

/// A controller's answer for one tick.
#[derive(Debug, Clone, PartialEq)]
pub struct ControlOutput {
    /// The command to apply now.
    pub command: Command,
    /// The planned states (for the fleet and for visualisation), if the controller plans.
    pub plan: Option<Plan>,
    /// How the command was obtained.
    pub outcome: Outcome,
    /// What the safety filter did to it.
    pub safety: Intervention,
    /// The way past people the plan follows, when the controller chose among several.
    pub decision: Option<Decision>,
}

impl ControlOutput {
    /// A controller's own answer (no safety filter has seen it yet).
    pub fn new(command: Command, plan: Option<Plan>, outcome: Outcome) -> Self {
        Self {
            command,
            plan,
            outcome,
            safety: Intervention::None,
            decision: None,
        }
    }
}

/// Computes one command per tick for one robot.
pub trait Controller: Send {
    /// Short name used in reports (`rpp`, `mpc`…).
    fn name(&self) -> &str;
    /// Starts a new episode with this task on this map.
    fn reset(&mut self, task: &RobotTask, map: &StaticMap);
    /// Computes this tick's command.
    fn control(&mut self, obs: &Observation<'_>) -> ControlOutput;
}

/// Turns predicted samples into weighted ellipses per horizon step (CGF in fonav).
pub trait Grouper: Send {
    /// Fills `out` with N + 1 slots: slot 0 the people now, slot k the obstacles k steps ahead.
    fn group(&mut self, tracks: &[Track], prediction: &Prediction, out: &mut ObstacleForecast);
}
