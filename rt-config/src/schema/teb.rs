//! `[teb]`: the timed elastic band of the TEB-MPC baseline (`--controller teb-mpc`); the
//! limits and radii come from `[robot]` and `[pedestrian]`, the horizon from `[timing]`.

use fonav_shared_types::units::Metres;
use serde::{Deserialize, Serialize};

/// `[teb]`: the band's clearances, step bound, solver steps and the weights worth tuning (the
/// rest are `fonav_baselines::TebParams` defaults).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TebConfig {
    /// Levenberg–Marquardt steps (one QP each) per tick, at most, 1..=50.
    pub iterations: usize,
    /// Gap kept between the robot's and a person's bodies, m, [0, 3].
    pub person_margin_m: Metres,
    /// Gap kept between the robot's body and the map's polygons, m, [0, 3].
    pub static_margin_m: Metres,
    /// Longest step between consecutive poses, m, (0, 5].
    pub max_step_m: Metres,
    /// Weight on ΔT_k² (time optimality), >= 0.
    pub w_time: f64,
    /// Weight on the squared distance from the reference path, >= 0.
    pub w_path: f64,
    /// Weight on the squared non-holonomic residual, >= 0.
    pub w_kinematics: f64,
    /// Quadratic price of an obstacle slack, >= 0.
    pub w_obstacle: f64,
}
