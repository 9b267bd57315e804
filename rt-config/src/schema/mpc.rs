//! `[mpc]`: the distributed MPC of the robot.

use fonav_shared_types::units::{Metres, Seconds};
use serde::{Deserialize, Serialize};

pub use fonav_shared_types::MpcSolver;

/// `[mpc]`: weights, constraints and solver settings of the MPC.
///
/// All weights (`q_*`, `beta`) are dimensionless, finite and >= 0.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MpcConfig {
    /// Weight on the distance to the reference path (`q_rpd`).
    pub q_rpd: f64,
    /// Weight on the deviation from the reference speed (`q_vel`).
    pub q_vel: f64,
    /// Weight on reverse speed, min(0, v)² (`q_reverse`; \[EBM2\] uses 10·`q_vel`).
    pub q_reverse: f64,
    /// Weight on linear acceleration.
    pub q_acc_lin: f64,
    /// Weight on angular acceleration.
    pub q_acc_ang: f64,
    /// Terminal weight on the distance to the goal.
    pub q_terminal_pos: f64,
    /// Terminal weight on the heading error.
    pub q_terminal_heading: f64,
    /// Weight on the soft dynamic-obstacle term inside the critical horizon.
    pub q_crit_dyn: f64,
    /// Per-step weights `β_k` of the dynamic-obstacle term; length = `timing.horizon_steps`.
    pub beta: Vec<f64>,
    /// `true`: mode weight `α_m` = cluster share (authors' code); `false`: `α = 1` (paper).
    pub use_mode_weights: bool,
    /// Weight on fleet (other robots) distance inside the critical distance.
    pub q_fleet_crit: f64,
    /// Weight on fleet distance between the critical and the safe distance.
    pub q_fleet: f64,
    /// Critical distance to other robots in metres, [0, 10].
    pub fleet_crit_distance_m: Metres,
    /// Safe distance to other robots in metres, >= `fleet_crit_distance_m`, at most 10.
    pub fleet_safe_distance_m: Metres,
    /// Added to the ellipse semi-axes in the soft term, metres, [0, 5]
    /// (authors: width 0.5 + margin 0.2).
    pub obstacle_extra_m: Metres,
    /// Added to the ellipse semi-axes in the hard `N_crit` constraint, metres, [0, 5].
    pub obstacle_hard_extra_m: Metres,
    /// Static-obstacle constraints in the MPC; `false` reproduces the authors'
    /// pixel-unit bug (no static avoidance in the MPC).
    pub static_constraints: bool,
    /// Inflation of static polygons for the MPC, metres, [0, 5]: the clearance it keeps where
    /// there is room.
    pub static_margin_m: Metres,
    /// The hard part of it, metres, [0, `static_margin_m`]: between this and `static_margin_m`
    /// the clearance is a soft term (`q_static`), so a doorway narrower than twice the margin
    /// still has a lane.
    pub static_hard_margin_m: Metres,
    /// Weight of the soft static clearance (per m² of depth, each step), >= 0.
    pub q_static: f64,
    /// Most static obstacles passed to the MPC (nearest first), 0..=64.
    pub max_static_obstacles: usize,
    /// Solve deadline in seconds, (0, 1].
    pub deadline_s: Seconds,
    /// The tick's solver: SCP on Clarabel or OpEn's PANOC on the same cost.
    pub solver: MpcSolver,
    /// Most SQP iterations per solve, 1..=50 (`scp-clarabel` only).
    pub max_sqp_iterations: usize,
    /// Convergence tolerance of Clarabel (dimensionless), (0, 1e-2] (`scp-clarabel` only).
    pub solver_tolerance: f64,
    /// SQP trust-region radius in metres, (0, 10].
    pub trust_region_m: Metres,
    /// Shift the local reference sideways around people standing on it, to a side with room
    /// (a standing person otherwise deadlocks a robot in a narrow corridor).
    pub standing_detour: bool,
    /// Clearance the detour keeps beyond a standing person's soft ellipse
    /// (largest semi-axis + `obstacle_extra_m`), metres, [0, 2].
    pub detour_margin_m: Metres,
    /// Also hold the plan off each person's constant-velocity position over `N_crit` (hard),
    /// not only off where they stand now (a walker covers 1.5 m of a 1 s critical horizon).
    /// Only with `static_constraints`: it pushes plans sideways, towards the walls.
    pub cvm_critical: bool,
    /// Hold the plan off people standing still (over `predictor.history`, under
    /// `predictor.standing_speed_m_s`) over the whole horizon with their critical terms (soft
    /// and hard), not over `N_crit` only: a plan could otherwise wait the critical horizon out
    /// and squeeze past them later, every tick again. Only with `static_constraints`.
    pub standing_critical: bool,
    /// Least gap the hard constraints keep between the robot and a person or a parked robot,
    /// metres, [0, 1]: people's hard ellipses grow by at least robot radius + this.
    pub hard_margin_m: Metres,
    /// Near people, offset the local reference by up to this much off the route, to the side
    /// with room (away from people beside it), metres, [0, 2]; 0 switches it off. While it
    /// moves the reference, the predicted-ellipse tangents do not lean to the right. Only with
    /// `static_constraints`, which hold the robot off the walls the lane moves it towards.
    pub keep_aside_m: Metres,
    /// Full offset at reference points this close to a person, metres, [0, 20].
    pub keep_aside_near_m: Metres,
    /// No offset at reference points farther than this from everyone, metres,
    /// [`keep_aside_near_m`, 20].
    pub keep_aside_far_m: Metres,
    /// Also measure each reference point's distance to where each person will be (constant
    /// velocity) when the robot gets there, so the lane starts earlier for people walking at
    /// the robot and not for those walking away or standing.
    pub keep_aside_meeting: bool,
    /// With people within `keep_aside_far_m` of the reference, solve go / pass-right /
    /// pass-left / yield and follow the cheapest plan on the route's own problem (the keep-aside
    /// side is then decided by solving both, not by `keep_aside`'s rules).
    pub decisions: bool,
    /// Keep last tick's decision while its cost is within this share of the best, [0, 1].
    pub decision_hysteresis: f64,
    /// Threads the candidates are solved on, 1..=4.
    pub decision_threads: usize,
    /// The yield candidate, and gap acceptance, stop this far before the people's
    /// constant-velocity path, metres, [0, 5].
    pub yield_gap_m: Metres,
    /// Gap acceptance: a walker crossing the reference ahead who will be there within
    /// `yield_margin_s` of the robot is let by (the reference stops `yield_gap_m` short of
    /// their path), unless the robot can no longer stop before it.
    pub gap_acceptance: bool,
    /// The robot's and a crossing walker's times at the crossing must be this far apart to go
    /// first, seconds, [0, 10].
    pub yield_margin_s: Seconds,
    /// Weight of the sweep term (`q_sweep`): the plan's end, where the robot stands if it stops
    /// there, priced by how far it lies within contact distance (+ `hard_margin_m`) of a
    /// walker's constant-velocity path from the end of the critical horizon to `sweep_s` past
    /// the horizon; 0 switches it off. Only with `static_constraints` (it pushes sideways).
    pub q_sweep: f64,
    /// How far past the horizon a walker's path is swept for `q_sweep`, seconds, [0, 10].
    pub sweep_s: Seconds,
    /// With `decisions`: each candidate's plan is judged by its merit plus this times how deep
    /// it runs into the walkers' constant-velocity contact discs over the horizon, its end
    /// into their paths `sweep_s` further (m²); 0 = the merit alone.
    pub q_encounter: f64,
    /// A robot that has stayed within 0.25 m of one spot this long, with people near, solves
    /// the decisions (as `decisions = true`) until it is 1 m clear of it, seconds, [0, 60];
    /// 0 = never.
    pub stall_decisions_s: Seconds,
    /// A robot heading more than this many degrees away from its route's direction ahead, with
    /// nobody within `turn_clear_m`, brakes and turns in place towards it before the MPC drives
    /// on, [0, 180]; 0 = never. A half turn takes longer than the horizon, so the MPC alone
    /// drives such a robot backwards (for tens of seconds at times).
    pub turn_around_deg: f64,
    /// Turning in place waits for, and stops when, a person or another robot is this near
    /// (the MPC's plan handles them), metres, [0, 20].
    pub turn_clear_m: Metres,
}

impl MpcConfig {
    /// `cvm_critical` as it acts: only with the static constraints. Its discs, like the
    /// keep-aside lane, push the plan sideways towards walls that only the static constraints
    /// hold it off (with those off, preset ral2025-table1, S1 fell from 94 % to 71 % success).
    pub fn cvm_critical_in_effect(&self) -> bool {
        self.cvm_critical && self.static_constraints
    }

    /// `standing_critical` as it acts: only with the static constraints (see
    /// [`cvm_critical_in_effect`](Self::cvm_critical_in_effect)).
    pub fn standing_critical_in_effect(&self) -> bool {
        self.standing_critical && self.static_constraints
    }

    /// `q_sweep` as it acts: 0 without the static constraints (see
    /// [`cvm_critical_in_effect`](Self::cvm_critical_in_effect)).
    pub fn q_sweep_in_effect(&self) -> f64 {
        if self.static_constraints {
            self.q_sweep
        } else {
            0.0
        }
    }

    /// `stall_decisions_s` as it acts, seconds: 0 without the static constraints (the pass
    /// lanes need the map).
    pub fn stall_decisions_in_effect_s(&self) -> f64 {
        if self.static_constraints {
            self.stall_decisions_s.get()
        } else {
            0.0
        }
    }

    /// `keep_aside_m` as it acts, metres: 0 without the static constraints (see
    /// [`cvm_critical_in_effect`](Self::cvm_critical_in_effect)).
    pub fn keep_aside_in_effect_m(&self) -> f64 {
        if self.static_constraints {
            self.keep_aside_m.get()
        } else {
            0.0
        }
    }
}
