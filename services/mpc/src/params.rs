//! The MPC's parameters: the `[mpc]` configuration section as it is, plus what the MPC derives
//! from it and from the rest of the configuration once (paper symbols in the names).

use crate::lane::LaneParams;
use crate::turn::TurnParams;
use fonav_rt_config::{Config, MpcConfig};
use fonav_shared_types::limits::Limits;

/// Everything the MPC needs from the configuration. The weights (`q_*`, β_k), solver settings
/// and switches are read from [`MpcParams::cfg`] as configured; the fields beside it are
/// derived, and where a derived field gates a configured switch (`cvm_critical`,
/// `keep_aside.offset`), the derived one is what the solver obeys.
#[derive(Debug, Clone, PartialEq)]
pub struct MpcParams {
    /// The `[mpc]` section.
    pub cfg: MpcConfig,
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
    /// Added to ellipse semi-axes in the hard N_crit constraint, m: `obstacle_hard_extra_m`, but
    /// at least robot radius + `hard_margin_m`.
    pub extra_hard: f64,
    /// Clearance of the standing-person detour beyond a standing person's largest semi-axis, m
    /// (`obstacle_extra_m` + `detour_margin_m`).
    pub detour_clearance: f64,
    /// A track that moved less than this per tick over its history is standing, m
    /// (the predictor's `standing_speed_m_s`, so both agree on who stands).
    pub standing_step: f64,
    /// Hard N_crit constraints at each person's constant-velocity position too:
    /// `mpc.cvm_critical`, and only with static constraints (read this, not `cfg.cvm_critical`).
    pub cvm_critical: bool,
    /// `mpc.standing_critical`, and only with static constraints.
    pub standing_critical: bool,
    /// A person's radius, m (their slot-0 circle; the constant-velocity discs are as big).
    pub person_radius: f64,
    /// How far inside the `static_margin_m` polygons the hard static constraint lies, m
    /// (`static_margin_m − static_hard_margin_m`); the depth up to it is priced `q_static`.
    pub static_relief: f64,
    /// How far inside the inflated polygons the robot's body comes within
    /// [`crate::cost::CONTACT_GAP_M`] of the wall, where [`crate::cost::CONTACT_PRICE`] starts
    /// (`None` where the hard margin already keeps it that far off).
    pub contact_relief: Option<f64>,
    /// Least centre distance to a person, m (robot + person radius + `hard_margin_m`): gap
    /// acceptance, the yield cut, the sweep and the decisions' encounter term.
    pub contact: f64,
    /// Least centre distance to a parked robot, m (2·radius + `hard_margin_m`).
    pub parked_distance: f64,
    /// How far the local reference keeps off the route near people: `mpc.keep_aside_*`, the
    /// offset 0 without static constraints.
    pub keep_aside: LaneParams,
    /// Weight of the plan's end on a walker's path (`mpc.q_sweep`, 0 without static
    /// constraints; read this, not `cfg.q_sweep`).
    pub q_sweep: f64,
    /// Ticks near one spot after which the decisions are solved (`mpc.stall_decisions_s`
    /// over the tick, as in effect; 0 = never).
    pub stall_ticks: u32,
    /// When to turn in place towards the route (`mpc.turn_around_deg`, `mpc.turn_clear_m`).
    pub turn: TurnParams,
}

impl MpcParams {
    /// Reads the parameters from a validated configuration.
    pub fn from_config(c: &Config) -> Self {
        let (r, m) = (&c.robot, &c.mpc);
        Self {
            cfg: m.clone(),
            n: c.timing.horizon_steps,
            n_crit: c.timing.critical_steps,
            ts: c.timing.tick_s.get(),
            radius: r.radius_m.get(),
            limits: r.limits(),
            base_speed: r.nominal_speed_ratio * r.v_max_m_s.get(),
            extra_hard: m
                .obstacle_hard_extra_m
                .get()
                .max(r.radius_m.get() + m.hard_margin_m.get()),
            detour_clearance: m.obstacle_extra_m.get() + m.detour_margin_m.get(),
            standing_step: c.predictor.standing_speed_m_s * c.timing.tick_s.get(),
            cvm_critical: m.cvm_critical_in_effect(),
            standing_critical: m.standing_critical_in_effect(),
            person_radius: c.pedestrian.radius_m.get(),
            contact: r.radius_m.get() + c.pedestrian.radius_m.get() + m.hard_margin_m.get(),
            parked_distance: 2.0 * r.radius_m.get() + m.hard_margin_m.get(),
            static_relief: m.static_margin_m.get() - m.static_hard_margin_m.get(),
            contact_relief: {
                let contact = r.radius_m.get() + crate::cost::CONTACT_GAP_M;
                (m.static_hard_margin_m.get() > contact).then(|| m.static_margin_m.get() - contact)
            },
            keep_aside: LaneParams {
                offset: m.keep_aside_in_effect_m(),
                near: m.keep_aside_near_m.get(),
                far: m.keep_aside_far_m.get(),
                meet_ts: if m.keep_aside_meeting {
                    c.timing.tick_s.get()
                } else {
                    0.0
                },
            },
            q_sweep: m.q_sweep_in_effect(),
            stall_ticks: (m.stall_decisions_in_effect_s() / c.timing.tick_s.get()).round() as u32,
            turn: TurnParams {
                start: m.turn_around_deg.to_radians(),
                clear: m.turn_clear_m.get(),
                nominal: r.nominal_speed_ratio * r.v_max_m_s.get(),
                limits: r.limits(),
                ts: c.timing.tick_s.get(),
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn with(static_constraints: bool) -> MpcParams {
        let cfg = Config::builder()
            .set(
                "mpc.static_constraints",
                if static_constraints { "true" } else { "false" },
            )
            .set("mpc.cvm_critical", "true")
            .set("mpc.keep_aside_m", "0.6")
            .build()
            .expect("config");
        MpcParams::from_config(&cfg)
    }

    #[test]
    fn the_sideways_switches_need_the_static_constraints() {
        let on = with(true);
        assert!(on.cvm_critical && on.cfg.cvm_critical);
        assert_eq!(on.keep_aside.offset, 0.6);
        let off = with(false);
        assert!(!off.cvm_critical && off.cfg.cvm_critical);
        assert_eq!(
            (off.keep_aside.offset, off.cfg.keep_aside_m.get()),
            (0.0, 0.6)
        );
    }
}
