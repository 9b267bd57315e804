//! The MPC's parameters, read once from the configuration (paper symbols in the names).

use crate::lane::LaneParams;
use fonav_rt_config::Config;
use fonav_shared_types::limits::Limits;

/// Everything the MPC needs from the configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct MpcParams {
    /// Horizon N.
    pub n: usize,
    /// Critical horizon N_crit: steps with hard obstacle constraints.
    pub n_crit: usize,
    /// Tick ts, s.
    pub ts: f64,
    /// Robot radius, m.
    pub radius: f64,
    /// Speed, turn-rate and acceleration limits.
    pub limits: Limits,
    /// Nominal speed (reference), m/s.
    pub base_speed: f64,
    /// Q_rpd: reference-path deviation weight (eq. 3).
    pub q_rpd: f64,
    /// Q_v: speed-reference weight.
    pub q_vel: f64,
    /// Reverse-speed weight on min(0, v)².
    pub q_reverse: f64,
    /// Linear acceleration weight.
    pub q_acc_lin: f64,
    /// Angular acceleration weight.
    pub q_acc_ang: f64,
    /// Terminal position weight.
    pub q_terminal_pos: f64,
    /// Terminal heading weight.
    pub q_terminal_heading: f64,
    /// Weight of the soft term at the people's current positions over N_crit.
    pub q_crit_dyn: f64,
    /// β_k, the time weights of the predicted-obstacle term (eq. 5).
    pub beta: Vec<f64>,
    /// Use α_m = cluster share (authors) rather than 1 (paper).
    pub use_mode_weights: bool,
    /// Fleet: weight and safe distance of the soft term over the horizon.
    pub q_fleet: f64,
    /// Safe fleet distance, m.
    pub fleet_safe: f64,
    /// Critical fleet distance kept hard over N_crit, m.
    pub fleet_crit: f64,
    /// Added to ellipse semi-axes in the soft term, m.
    pub extra_soft: f64,
    /// Added to ellipse semi-axes in the hard N_crit constraint, m: `obstacle_hard_extra_m`, but
    /// at least robot radius + `hard_margin_m`.
    pub extra_hard: f64,
    /// Static polygon constraints on/off.
    pub static_constraints: bool,
    /// Polygon inflation for the MPC, m.
    pub static_margin: f64,
    /// How many nearest polygons are constrained.
    pub max_static: usize,
    /// Hard deadline per tick, s.
    pub deadline: f64,
    /// QPs per tick at most.
    pub max_iterations: usize,
    /// Clarabel tolerance.
    pub tolerance: f64,
    /// Trust region radius (proximal weight 1/Δ² on positions), m.
    pub trust_region: f64,
    /// Detour the local reference around standing people.
    pub standing_detour: bool,
    /// Clearance of that detour beyond a standing person's largest semi-axis, m
    /// (`obstacle_extra_m` + `detour_margin_m`).
    pub detour_clearance: f64,
    /// A track that moved less than this per tick over its history is standing, m
    /// (the predictor's `standing_speed_m_s`, so both agree on who stands).
    pub standing_step: f64,
    /// Hard N_crit constraints at each person's constant-velocity position too.
    pub cvm_critical: bool,
    /// A person's radius, m (their slot-0 circle; the constant-velocity discs are as big).
    pub person_radius: f64,
    /// Least centre distance to a parked robot, m (2·radius + `hard_margin_m`).
    pub parked_distance: f64,
    /// How far the local reference keeps off the route near people (see [`crate::lane`]).
    pub keep_aside: LaneParams,
}

impl MpcParams {
    /// Reads the parameters from a validated configuration.
    pub fn from_config(c: &Config) -> Self {
        let (r, m) = (&c.robot, &c.mpc);
        Self {
            n: c.timing.horizon_steps,
            n_crit: c.timing.critical_steps,
            ts: c.timing.tick_s.get(),
            radius: r.radius_m.get(),
            limits: r.limits(),
            base_speed: r.nominal_speed_ratio * r.v_max_m_s.get(),
            q_rpd: m.q_rpd,
            q_vel: m.q_vel,
            q_reverse: m.q_reverse,
            q_acc_lin: m.q_acc_lin,
            q_acc_ang: m.q_acc_ang,
            q_terminal_pos: m.q_terminal_pos,
            q_terminal_heading: m.q_terminal_heading,
            q_crit_dyn: m.q_crit_dyn,
            beta: m.beta.clone(),
            use_mode_weights: m.use_mode_weights,
            q_fleet: m.q_fleet,
            fleet_safe: m.fleet_safe_distance_m.get(),
            fleet_crit: m.fleet_crit_distance_m.get(),
            extra_soft: m.obstacle_extra_m.get(),
            extra_hard: m
                .obstacle_hard_extra_m
                .get()
                .max(r.radius_m.get() + m.hard_margin_m.get()),
            static_constraints: m.static_constraints,
            static_margin: m.static_margin_m.get(),
            max_static: m.max_static_obstacles,
            deadline: m.deadline_s.get(),
            max_iterations: m.max_sqp_iterations,
            tolerance: m.solver_tolerance,
            trust_region: m.trust_region_m.get(),
            standing_detour: m.standing_detour,
            detour_clearance: m.obstacle_extra_m.get() + m.detour_margin_m.get(),
            standing_step: c.predictor.standing_speed_m_s * c.timing.tick_s.get(),
            // Both push the plan sideways, towards walls that only the static constraints
            // hold it off: with those off (the authors' bug, preset ral2025-table1) they drove
            // robots into the corridor wall of S1 (71 % success against 94 % without).
            cvm_critical: m.cvm_critical && m.static_constraints,
            person_radius: c.pedestrian.radius_m.get(),
            parked_distance: 2.0 * r.radius_m.get() + m.hard_margin_m.get(),
            keep_aside: LaneParams {
                offset: if m.static_constraints {
                    m.keep_aside_m.get()
                } else {
                    0.0
                },
                near: m.keep_aside_near_m.get(),
                far: m.keep_aside_far_m.get(),
            },
        }
    }
}
