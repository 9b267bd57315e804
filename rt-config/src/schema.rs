//! The typed configuration: one struct per TOML table.
//!
//! Every struct denies unknown fields, so a typo in a file is an error rather
//! than a silently ignored key. Ranges are documented here and enforced by
//! [`ConfigBuilder::build`](crate::ConfigBuilder::build); the documented
//! default values live in `presets/default.toml`.

mod mpc;
mod perception;
mod ros2;
mod teb;

pub use mpc::{MpcConfig, MpcSolver};
pub use ros2::Ros2Config;
pub use teb::TebConfig;

pub use perception::{
    CgfConfig, CgfGrouping, CovarianceModel, PredictorConfig, PredictorInput, PredictorNetwork,
};

use fonav_shared_types::units::{
    Metres, MetresPerSecond, MetresPerSecond2, RadiansPerSecond, RadiansPerSecond2, Seconds,
};
use serde::{Deserialize, Serialize};

/// The whole configuration of fonav, as loaded from TOML.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Config {
    /// `[timing]`: control period and MPC horizon.
    pub timing: Timing,
    /// `[robot]`: robot geometry and kinematic limits.
    pub robot: RobotSpec,
    /// `[pedestrian]`: simulated pedestrians.
    pub pedestrian: PedestrianSpec,
    /// `[mpc]`: weights, constraints and solver settings of the MPC.
    pub mpc: MpcConfig,
    /// `[cgf]`: clustering of predicted positions into ellipses.
    pub cgf: CgfConfig,
    /// `[predictor]`: the learned/NCVM trajectory predictor.
    pub predictor: PredictorConfig,
    /// `[eval]`: episode termination and metrics.
    pub eval: EvalConfig,
    /// `[deadlines]`: real-time budgets and staleness limits.
    pub deadlines: Deadlines,
    /// `[safety]`: the passive-safety filter between the MPC and the base.
    pub safety: SafetyConfig,
    /// `[ros2]`: the ROS 2 bridge's topics, QoS and rates.
    pub ros2: Ros2Config,
    /// `[teb]`: the timed elastic band of the TEB-MPC baseline.
    pub teb: TebConfig,
}

/// `[timing]`: control period and MPC horizon.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Timing {
    /// Control period `ts` in seconds, (0, 1].
    pub tick_s: Seconds,
    /// MPC horizon length `N` in steps, 1..=100.
    pub horizon_steps: usize,
    /// Critical horizon `N_crit` (hard constraints), 0..=`horizon_steps`.
    pub critical_steps: usize,
}

/// `[robot]`: robot geometry and kinematic limits (unicycle model).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RobotSpec {
    /// Robot body radius in metres, (0, 2].
    pub radius_m: Metres,
    /// Minimum (reverse) linear speed in m/s; must be <= 0 and < `v_max_m_s`.
    pub v_min_m_s: MetresPerSecond,
    /// Maximum linear speed in m/s, (0, 5].
    pub v_max_m_s: MetresPerSecond,
    /// Maximum angular speed (symmetric) in rad/s, (0, 5].
    pub omega_max_rad_s: RadiansPerSecond,
    /// Minimum (braking) linear acceleration in m/s², < 0.
    pub acc_min_m_s2: MetresPerSecond2,
    /// Maximum linear acceleration in m/s², > 0.
    pub acc_max_m_s2: MetresPerSecond2,
    /// Maximum angular acceleration (symmetric) in rad/s², > 0.
    pub alpha_max_rad_s2: RadiansPerSecond2,
    /// Reference speed as a fraction of `v_max_m_s`, (0, 1].
    pub nominal_speed_ratio: f64,
    /// Base sample spacing of the reference path in metres (authors: `v_max * ts`), (0, 2].
    pub reference_spacing_m: Metres,
}

/// `[pedestrian]`: simulated pedestrians.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PedestrianSpec {
    /// Pedestrian body radius in metres, (0, 1].
    pub radius_m: Metres,
    /// Preferred walking speed in m/s, (0, 3].
    pub speed_m_s: MetresPerSecond,
    /// Amplitude of the per-step speed noise in m/s, [0, 3].
    pub stagger_m_s: MetresPerSecond,
    /// Interaction model of the pedestrians.
    pub model: PedestrianModel,
    /// \[EBM2\] The social-force heading clamp uses `(h + 4 * desired) / 5`.
    pub blend_desired_heading: bool,
    /// `[pedestrian.sf]`: parameters of the `sf` social-force model.
    pub sf: SocialForceParams,
    /// `[pedestrian.minisf]`: parameters of the `minisf` social-force model.
    pub minisf: SocialForceParams,
}

/// How simulated pedestrians react to others.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum PedestrianModel {
    /// Walk straight to the goal, ignoring everyone (`"none"`).
    None,
    /// Social force with the `[pedestrian.sf]` parameters (`"sf"`).
    Sf,
    /// Reduced social force with the `[pedestrian.minisf]` parameters (`"minisf"`).
    Minisf,
}

/// Parameters of a social-force pedestrian model.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SocialForceParams {
    /// Neighbours farther than this (metres) exert no force, > 0.
    pub max_distance_m: Metres,
    /// Neighbours outside this half-angle of the heading (radians) exert no force, (0, π].
    pub max_angle_rad: f64,
    /// Magnitude cap of the repulsive force (dimensionless), > 0.
    pub max_force: f64,
}

/// `[eval]`: episode termination and metrics.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct EvalConfig {
    /// An episode that has not reached its goal by then times out, seconds, (0, 3600].
    pub time_limit_s: Seconds,
    /// Distance to the goal that counts as arrived, metres, (0, 5].
    pub goal_tolerance_m: Metres,
    /// Speed below which the robot counts as stopped, m/s, (0, 5].
    pub stop_speed_m_s: MetresPerSecond,
    /// Solve-time samples dropped at the start of each run, 0..=1000.
    pub warmup_ticks: usize,
    /// A robot closing on what it hit faster than this in the tick of contact is at fault;
    /// slower (or backing away) it was passive, m/s, [0, 1].
    pub passive_speed_m_s: MetresPerSecond,
}

/// `[deadlines]`: real-time budgets and staleness limits.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Deadlines {
    /// Prediction budget per pedestrian in seconds, > 0 (latency reports).
    pub inference_per_person_s: Seconds,
    /// Budget of a whole predictor tick (all people), seconds, > 0 (latency reports).
    pub predict_tick_s: Seconds,
    /// Budget of each predictor stage outside ONNX Runtime (input tensor, probabilities),
    /// seconds, > 0 (latency reports).
    pub predictor_stage_s: Seconds,
    /// Budget of a grouper tick (sampling, DBSCAN, Gaussian fits), seconds, > 0 (latency reports).
    pub grouping_s: Seconds,
    /// Budget of one shared-memory hop (stamp to receipt), seconds, > 0 (latency reports).
    pub hop_s: Seconds,
    /// Budget of one hop between hosts over Zenoh (stamp on the sending host to publication on
    /// the receiving one), seconds, > 0 (latency reports of `fonav-link`).
    pub link_s: Seconds,
    /// Budget from the tracks of a tick to the last command of that tick, seconds, > 0
    /// (latency reports).
    pub tracks_to_command_s: Seconds,
    /// Budget of the world's lateness at a tick boundary, seconds, > 0 (latency reports).
    pub tick_jitter_s: Seconds,
    /// The world/base brakes if no fresh command arrives within this, seconds, > 0.
    pub command_timeout_s: Seconds,
    /// A prediction older than this many ticks is stale, >= 0.
    pub stale_prediction_ticks: usize,
    /// Another robot's plan older than this many ticks is stale (real time; a plan from another
    /// host that stopped coming): it is replaced by a constant-velocity stand-in that grows
    /// like a stale person's (`fallback_*`), >= 0.
    pub stale_plan_ticks: usize,
    /// Stale predictions: the constant-velocity fallback's ellipses grow by this per second of
    /// look-ahead and of track age, m/s, in [0, 5].
    pub fallback_growth_m_s: MetresPerSecond,
    /// ... up to this much beyond the person's radius, metres, in [0, 5].
    pub fallback_max_growth_m: Metres,
}

/// `[safety]`: the passive-safety filter on the MPC's commands. A command passes if, braking at
/// the robot's limits from the next tick on, the robot stops before it can touch anyone's
/// reachable set; otherwise the nearest command that does is sent.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SafetyConfig {
    /// The filter runs on every MPC command (off in `ral2025-table1`).
    pub enabled: bool,
    /// How fast a person may stray from their tracked velocity: the reachable disc around the
    /// constant-velocity position grows by this per second of look-ahead and of track age,
    /// m/s, [0, 5].
    pub person_deviation_m_s: MetresPerSecond,
    /// Least gap kept beyond the robot's and the other body's radii, m, [0, 1].
    pub margin_m: Metres,
    /// Candidate linear speeds spread across the one-tick reachable range, 2..=21.
    pub speed_levels: usize,
    /// Candidate turn rates spread across the one-tick reachable range, 1..=21 (odd keeps
    /// the current turn rate among them).
    pub turn_levels: usize,
    /// The predicted ellipses of each step (grown by the robot's radius and the margin) are
    /// reachable sets too: a person the map turns towards the robot, which a constant velocity
    /// misses.
    pub predictions: bool,
    /// Evasion: when the robot has no plan of its own (the MPC brakes, or the filter replaced
    /// its command) and someone walking on at constant velocity would reach it, braking and
    /// standing, within `evade_horizon_s`, the command becomes the first tick of the motion
    /// primitive that keeps clear of everyone longest.
    pub evade: bool,
    /// How far ahead evasion looks, s, (0, 10].
    pub evade_horizon_s: Seconds,
    /// Gap beyond the radii an evasive primitive keeps from everyone's constant-velocity
    /// disc, m, [0, 1].
    pub evade_margin_m: Metres,
}

impl RobotSpec {
    /// The base's speed and rate limits in the form the world and the controllers clamp with.
    pub fn limits(&self) -> fonav_shared_types::limits::Limits {
        fonav_shared_types::limits::Limits {
            v_min: self.v_min_m_s.get(),
            v_max: self.v_max_m_s.get(),
            omega_max: self.omega_max_rad_s.get(),
            acc_min: self.acc_min_m_s2.get(),
            acc_max: self.acc_max_m_s2.get(),
            alpha_max: self.alpha_max_rad_s2.get(),
        }
    }
}
