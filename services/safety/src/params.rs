//! The filter's parameters: the `[safety]` table plus the robot's limits and the bodies' radii.

use fonav_rt_config::Config;
use fonav_shared_types::limits::Limits;

/// Everything the filter needs from the configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SafetyParams {
    /// The base's speed and rate limits (the braking limit among them).
    pub limits: Limits,
    /// Tick ts, s.
    pub ts: f64,
    /// Robot radius, m.
    pub robot_radius: f64,
    /// Person radius, m.
    pub person_radius: f64,
    /// Growth of a reachable disc per second of look-ahead and of track age, m/s.
    pub deviation: f64,
    /// Least gap beyond the radii, m.
    pub margin: f64,
    /// Candidate speeds across the one-tick range.
    pub speed_levels: usize,
    /// Candidate turn rates across the one-tick range.
    pub turn_levels: usize,
    /// The predicted ellipses are reachable sets too (`safety.predictions`).
    pub predictions: bool,
    /// Evasion from constant-velocity walkers (`safety.evade`).
    pub evade: bool,
    /// How far ahead evasion looks, s.
    pub evade_horizon: f64,
    /// Gap an evasive primitive keeps beyond the radii, m.
    pub evade_margin: f64,
}

impl SafetyParams {
    /// Reads the parameters from a validated configuration.
    pub fn from_config(c: &Config) -> Self {
        let s = &c.safety;
        Self {
            limits: c.robot.limits(),
            ts: c.timing.tick_s.get(),
            robot_radius: c.robot.radius_m.get(),
            person_radius: c.pedestrian.radius_m.get(),
            deviation: s.person_deviation_m_s.get(),
            margin: s.margin_m.get(),
            speed_levels: s.speed_levels,
            turn_levels: s.turn_levels,
            predictions: s.predictions,
            evade: s.evade,
            evade_horizon: s.evade_horizon_s.get(),
            evade_margin: s.evade_margin_m.get(),
        }
    }
}
