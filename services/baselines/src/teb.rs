//! A compact timed elastic band (TEB, Rösmann et al. 2012/2017): the reference of the TEB-MPC
//! baseline.
//!
//! The band is M + 1 poses s_k = (x_k, y_k, θ_k) and M time intervals ΔT_k. Pose 0 is the robot;
//! the rest, and every ΔT_k, are optimised by a few Levenberg–Marquardt steps, each a convex
//! QP with second-order cones solved by Clarabel:
//! - soft (least squares): time optimality ΣΔT_k², the non-holonomic edge
//!   ((cos θ_k + cos θ_{k+1})·d_y − (sin θ_k + sin θ_{k+1})·d_x = 0), forward driving, linear
//!   acceleration within [a_min, a_max] (from the robot's current speed), the distance to the
//!   reference path, the band's end at the reference's end;
//! - obstacles, each a linearised half-plane with a slack priced w_q·s² + w_l·s: the map's
//!   polygons at each pose, and every person at constant velocity at each pose and interval
//!   midpoint *at the time the band gets there* (t_k = Σ_{i<k} ΔT_i, so a band may wait for a
//!   crossing person as well as swerve);
//! - hard: ‖p_{k+1} − p_k‖ ≤ v_lim·ΔT_k (a second-order cone, exact), ‖p_{k+1} − p_k‖ ≤
//!   L_max (another: a step may not jump across an obstacle), |θ_{k+1} − θ_k| ≤ ω_max·ΔT_k
//!   (linear, exact on the unwrapped headings) and ΔT_min ≤ ΔT_k ≤ ΔT_max.
//!
//! Left out of TEB: band resizing (pose insertion and removal: M is fixed), homotopy classes
//! (parallel bands), angular acceleration, reverse driving, the goal-velocity edge, other robots
//! (the MPC avoids the fleet) and g2o's sparse Cholesky (Clarabel solves each step).

mod band;
mod model;
mod people;
mod socp;
#[cfg(test)]
mod tests;

pub use band::Band;

use fonav_rt_config::Config;
use fonav_shared_types::{Polygon, Pose};
use glam::DVec2;
use model::Model;
use socp::Socp;

/// Tuning of [`Teb`]; [`TebParams::from_config`] takes the limits, radii and the `[teb]` keys
/// from the configuration, the rest from the defaults below (those of `presets/default.toml`).
#[derive(Debug, Clone, PartialEq)]
pub struct TebParams {
    /// Time intervals M (poses: M + 1).
    pub intervals: usize,
    /// Levenberg–Marquardt steps (one QP each) per plan, at most.
    pub iterations: usize,
    /// Weight on ΔT_k², per s².
    pub w_time: f64,
    /// Weight on the squared non-holonomic residual, per m².
    pub w_kinematics: f64,
    /// Weight on driving backwards (the squared negative forward displacement), per m².
    pub w_forward: f64,
    /// Weight on the squared acceleration beyond the limits, per (m/s²)².
    pub w_acceleration: f64,
    /// Weight on the squared distance from the reference path, per m².
    pub w_path: f64,
    /// Weight on the squared distance of the band's end from the reference's end, per m².
    pub w_goal: f64,
    /// Quadratic price of an obstacle slack, per m².
    pub w_obstacle: f64,
    /// Linear price of an obstacle slack (exact penalty), per m.
    pub w_obstacle_linear: f64,
    /// Least distance from a pose to a map polygon, m (robot radius + margin).
    pub static_clearance_m: f64,
    /// Least distance from a pose to a person's centre, m (robot + person radius + margin).
    pub person_clearance_m: f64,
    /// Obstacles farther than their clearance plus this from a pose get no row, m.
    pub cutoff_m: f64,
    /// Longest step between consecutive poses, m: obstacles are checked at the poses, so a
    /// long step could jump across a person (a step of L between two poses at the clearance
    /// R from someone passes no closer than √(R² − L²/4)).
    pub max_step_m: f64,
    /// Map polygons per pose, the nearest first.
    pub polygons_per_pose: usize,
    /// Bounds of each ΔT_k, s.
    pub dt_min_s: f64,
    /// See `dt_min_s`.
    pub dt_max_s: f64,
    /// Largest turn rate, rad/s.
    pub omega_max: f64,
    /// Acceleration limits, m/s² (a_min < 0 < a_max).
    pub acc_min: f64,
    /// See `acc_min`.
    pub acc_max: f64,
    /// Initial Levenberg–Marquardt damping λ (per unit² of every variable).
    pub damping: f64,
    /// Stop when a step lowers the merit by less than this fraction.
    pub rel_tol: f64,
}

impl Default for TebParams {
    fn default() -> Self {
        Self {
            intervals: 20,
            iterations: 4,
            w_time: 1.0,
            w_kinematics: 1000.0,
            w_forward: 100.0,
            w_acceleration: 1.0,
            w_path: 1.0,
            w_goal: 100.0,
            w_obstacle: 1000.0,
            w_obstacle_linear: 100.0,
            static_clearance_m: 0.45,
            person_clearance_m: 0.75,
            cutoff_m: 1.0,
            max_step_m: 0.5,
            polygons_per_pose: 2,
            dt_min_s: 0.01,
            dt_max_s: 2.0,
            omega_max: 0.5,
            acc_min: -1.0,
            acc_max: 1.0,
            damping: 1e-2,
            rel_tol: 1e-3,
        }
    }
}

impl TebParams {
    /// The defaults with `config`'s `[teb]` keys, horizon, turn-rate and acceleration limits
    /// and radii.
    pub fn from_config(config: &Config) -> Self {
        let (r, t) = (&config.robot, &config.teb);
        let radius = r.radius_m.get();
        Self {
            intervals: config.timing.horizon_steps,
            iterations: t.iterations,
            w_time: t.w_time,
            w_path: t.w_path,
            w_kinematics: t.w_kinematics,
            w_obstacle: t.w_obstacle,
            w_obstacle_linear: 0.1 * t.w_obstacle,
            static_clearance_m: radius + t.static_margin_m.get(),
            person_clearance_m: radius + config.pedestrian.radius_m.get() + t.person_margin_m.get(),
            max_step_m: t.max_step_m.get(),
            omega_max: r.omega_max_rad_s.get(),
            acc_min: r.acc_min_m_s2.get(),
            acc_max: r.acc_max_m_s2.get(),
            ..Self::default()
        }
    }
}

/// A person as the band sees them: where they are and their constant velocity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Person {
    /// Position now, m.
    pub position: DVec2,
    /// Velocity, m/s.
    pub velocity: DVec2,
}

impl Person {
    /// Where they are `t` seconds from now.
    pub fn at(&self, t: f64) -> DVec2 {
        self.position + t * self.velocity
    }
}

/// What one plan starts from.
#[derive(Debug, Clone, Copy)]
pub struct TebInput<'a> {
    /// The robot's pose (the band's fixed pose 0).
    pub start: Pose,
    /// The robot's current linear speed, m/s (the first acceleration is measured from it).
    pub start_speed: f64,
    /// The reference path ahead: M + 1 points, the first at the robot, the last the band's
    /// target end.
    pub reference: &'a [DVec2],
    /// The band's speed limit v_lim, m/s.
    pub speed_limit: f64,
    /// The people.
    pub people: &'a [Person],
    /// The map's polygons (uninflated; the band keeps `static_clearance_m` from them).
    pub statics: &'a [Polygon],
}

/// Counts of the last plan.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct TebStats {
    /// QPs solved.
    pub qps: usize,
    /// Steps accepted (the merit fell).
    pub accepted: usize,
    /// QPs Clarabel did not solve (the step was rejected).
    pub failed: usize,
}

/// The planner: keeps its last band (the next plan's warm start) and its buffers.
#[derive(Debug, Default)]
pub struct Teb {
    params: TebParams,
    band: Band,
    trial: Band,
    has_band: bool,
    model: Model,
    socp: Socp,
    stats: TebStats,
}

impl Teb {
    /// A planner with these parameters.
    pub fn new(params: TebParams) -> Self {
        Self {
            params,
            ..Self::default()
        }
    }

    /// The parameters.
    pub fn params(&self) -> &TebParams {
        &self.params
    }

    /// Forgets the last band (a new task).
    pub fn reset(&mut self) {
        self.has_band = false;
    }

    /// Counts of the last plan.
    pub fn stats(&self) -> TebStats {
        self.stats
    }

    /// The last band (empty before the first plan).
    pub fn band(&self) -> &Band {
        &self.band
    }

    /// Optimises the band for `input`, warm-started from the last band, and returns it.
    pub fn plan(&mut self, input: &TebInput<'_>) -> &Band {
        let p = &self.params;
        let m = p.intervals.max(1);
        self.stats = TebStats::default();
        let previous = self.has_band.then_some(&self.band);
        self.trial.initialise(input, m, p, previous);
        std::mem::swap(&mut self.band, &mut self.trial);
        self.has_band = true;
        self.model.select(input, p);
        let mut merit = self.model.merit(&self.band, input, p);
        let mut lambda = p.damping;
        for _ in 0..p.iterations {
            self.stats.qps += 1;
            self.model
                .assemble(&self.band, input, p, lambda, &mut self.socp);
            let Some(z) = self.socp.solve() else {
                self.stats.failed += 1;
                lambda *= 10.0;
                continue;
            };
            self.trial.clone_from(&self.band);
            self.trial.set_variables(z);
            let trial = self.model.merit(&self.trial, input, p);
            if trial < merit {
                std::mem::swap(&mut self.band, &mut self.trial);
                self.stats.accepted += 1;
                let gain = merit - trial;
                merit = trial;
                lambda = (lambda / 10.0).max(1e-6);
                if gain <= p.rel_tol * merit.max(1e-9) {
                    break;
                }
            } else {
                lambda *= 10.0;
            }
        }
        &self.band
    }
}
