//! Range and cross-field checks, run after deserialization.
//!
//! Every floating-point value must be finite; NaN and infinities are rejected
//! everywhere. The first violation found is returned as [`Error::OutOfRange`],
//! naming the layer that last set the key.

mod check;

use check::{Check, Interval, Side, num};

use crate::layers::Origins;
use crate::{Config, Error};

/// Checks every range and cross-field constraint of `cfg`.
pub(crate) fn validate(cfg: &Config, origins: &Origins) -> Result<(), Error> {
    let c = Check { origins };
    timing(&c, cfg)?;
    robot(&c, cfg)?;
    pedestrian(&c, cfg)?;
    mpc(&c, cfg)?;
    perception(&c, cfg)?;
    eval_and_deadlines(&c, cfg)?;
    safety(&c, cfg)?;
    teb(&c, cfg)?;
    ros2(&c, cfg)
}

fn teb(c: &Check, cfg: &Config) -> Result<(), Error> {
    let t = &cfg.teb;
    c.count("teb.iterations", t.iterations, 1, 50)?;
    let margin = Interval::cc(0.0, 3.0);
    c.real("teb.person_margin_m", t.person_margin_m.get(), margin, "m")?;
    c.real("teb.static_margin_m", t.static_margin_m.get(), margin, "m")?;
    c.real(
        "teb.max_step_m",
        t.max_step_m.get(),
        Interval::oc(0.0, 5.0),
        "m",
    )?;
    for (key, w) in [
        ("teb.w_time", t.w_time),
        ("teb.w_path", t.w_path),
        ("teb.w_kinematics", t.w_kinematics),
        ("teb.w_obstacle", t.w_obstacle),
    ] {
        c.weight(key, w)?;
    }
    Ok(())
}

fn safety(c: &Check, cfg: &Config) -> Result<(), Error> {
    let s = &cfg.safety;
    c.real(
        "safety.person_deviation_m_s",
        s.person_deviation_m_s.get(),
        Interval::cc(0.0, 5.0),
        "m/s",
    )?;
    c.real(
        "safety.margin_m",
        s.margin_m.get(),
        Interval::cc(0.0, 1.0),
        "m",
    )?;
    c.count("safety.speed_levels", s.speed_levels, 2, 21)?;
    c.count("safety.turn_levels", s.turn_levels, 1, 21)?;
    c.real(
        "safety.evade_horizon_s",
        s.evade_horizon_s.get(),
        Interval::oc(0.0, 10.0),
        "s",
    )?;
    c.real(
        "safety.evade_margin_m",
        s.evade_margin_m.get(),
        Interval::cc(0.0, 1.0),
        "m",
    )
}

fn ros2(c: &Check, cfg: &Config) -> Result<(), Error> {
    let r = &cfg.ros2;
    c.count("ros2.domain_id", usize::from(r.domain_id), 0, 232)?;
    for (key, name) in [
        ("ros2.people_topic", &r.people_topic),
        ("ros2.odom_topic", &r.odom_topic),
        ("ros2.route_topic", &r.route_topic),
        ("ros2.cmd_vel_topic", &r.cmd_vel_topic),
        ("ros2.plan_topic", &r.plan_topic),
        ("ros2.markers_topic", &r.markers_topic),
    ] {
        c.ros_name(key, name, true)?;
    }
    c.ros_name("ros2.frame_id", &r.frame_id, false)?;
    c.count("ros2.history_depth", r.history_depth, 1, 100)?;
    c.real(
        "ros2.max_input_age_s",
        r.max_input_age_s.get(),
        Interval::oc(0.0, 10.0),
        "s",
    )?;
    c.count("ros2.markers_every_ticks", r.markers_every_ticks, 1, 50)
}

fn timing(c: &Check, cfg: &Config) -> Result<(), Error> {
    let t = &cfg.timing;
    c.real("timing.tick_s", t.tick_s.get(), Interval::oc(0.0, 1.0), "s")?;
    c.count("timing.horizon_steps", t.horizon_steps, 1, 100)?;
    let (n, n_crit) = (t.horizon_steps, t.critical_steps);
    if n_crit > n {
        return Err(c.conflict(
            Side {
                key: "timing.critical_steps",
                value: n_crit.to_string(),
                allowed: format!("0..={n}"),
                note: format!("at most timing.horizon_steps = {n}"),
            },
            Side {
                key: "timing.horizon_steps",
                value: n.to_string(),
                allowed: format!("{n_crit}..=100"),
                note: format!("at least timing.critical_steps = {n_crit}"),
            },
        ));
    }
    Ok(())
}

fn robot(c: &Check, cfg: &Config) -> Result<(), Error> {
    let r = &cfg.robot;
    c.real(
        "robot.radius_m",
        r.radius_m.get(),
        Interval::oc(0.0, 2.0),
        "m",
    )?;
    c.real(
        "robot.v_max_m_s",
        r.v_max_m_s.get(),
        Interval::oc(0.0, 5.0),
        "m/s",
    )?;
    let key = "robot.v_min_m_s";
    let (v_min, v_max) = (r.v_min_m_s.get(), r.v_max_m_s.get());
    c.real(key, v_min, Interval::le(0.0), "m/s")?;
    if v_min >= v_max {
        let other = c.other_origin(key, "robot.v_max_m_s");
        return Err(c.fail(
            key,
            num(v_min),
            format!("<= 0 and < robot.v_max_m_s = {} m/s{other}", num(v_max)),
        ));
    }
    c.real(
        "robot.omega_max_rad_s",
        r.omega_max_rad_s.get(),
        Interval::oc(0.0, 5.0),
        "rad/s",
    )?;
    c.real(
        "robot.acc_min_m_s2",
        r.acc_min_m_s2.get(),
        Interval::lt(0.0),
        "m/s²",
    )?;
    c.real(
        "robot.acc_max_m_s2",
        r.acc_max_m_s2.get(),
        Interval::gt(0.0),
        "m/s²",
    )?;
    c.real(
        "robot.alpha_max_rad_s2",
        r.alpha_max_rad_s2.get(),
        Interval::gt(0.0),
        "rad/s²",
    )?;
    c.real(
        "robot.nominal_speed_ratio",
        r.nominal_speed_ratio,
        Interval::oc(0.0, 1.0),
        "",
    )?;
    c.real(
        "robot.reference_spacing_m",
        r.reference_spacing_m.get(),
        Interval::oc(0.0, 2.0),
        "m",
    )
}

fn pedestrian(c: &Check, cfg: &Config) -> Result<(), Error> {
    let p = &cfg.pedestrian;
    c.real(
        "pedestrian.radius_m",
        p.radius_m.get(),
        Interval::oc(0.0, 1.0),
        "m",
    )?;
    c.real(
        "pedestrian.speed_m_s",
        p.speed_m_s.get(),
        Interval::oc(0.0, 3.0),
        "m/s",
    )?;
    c.real(
        "pedestrian.stagger_m_s",
        p.stagger_m_s.get(),
        Interval::cc(0.0, 3.0),
        "m/s",
    )?;
    for (table, sf) in [("pedestrian.sf", &p.sf), ("pedestrian.minisf", &p.minisf)] {
        let key = |k: &str| format!("{table}.{k}");
        c.real(
            &key("max_distance_m"),
            sf.max_distance_m.get(),
            Interval::gt(0.0),
            "m",
        )?;
        let angle = Interval::oc(0.0, std::f64::consts::PI);
        if !angle.contains(sf.max_angle_rad) {
            return Err(c.fail(&key("max_angle_rad"), num(sf.max_angle_rad), "(0, pi] rad"));
        }
        c.real(&key("max_force"), sf.max_force, Interval::gt(0.0), "")?;
    }
    Ok(())
}

fn mpc(c: &Check, cfg: &Config) -> Result<(), Error> {
    let m = &cfg.mpc;
    for (key, v) in [
        ("mpc.q_rpd", m.q_rpd),
        ("mpc.q_vel", m.q_vel),
        ("mpc.q_reverse", m.q_reverse),
        ("mpc.q_acc_lin", m.q_acc_lin),
        ("mpc.q_acc_ang", m.q_acc_ang),
        ("mpc.q_terminal_pos", m.q_terminal_pos),
        ("mpc.q_terminal_heading", m.q_terminal_heading),
        ("mpc.q_crit_dyn", m.q_crit_dyn),
        ("mpc.q_fleet_crit", m.q_fleet_crit),
        ("mpc.q_fleet", m.q_fleet),
        ("mpc.q_static", m.q_static),
        ("mpc.q_sweep", m.q_sweep),
        ("mpc.q_encounter", m.q_encounter),
    ] {
        c.weight(key, v)?;
    }
    let n = cfg.timing.horizon_steps;
    let len = m.beta.len();
    if len != n {
        return Err(c.conflict(
            Side {
                key: "mpc.beta",
                value: format!("[{len} values]"),
                allowed: format!("exactly {n} values, each finite and >= 0"),
                note: format!("timing.horizon_steps = {n}"),
            },
            Side {
                key: "timing.horizon_steps",
                value: n.to_string(),
                allowed: len.to_string(),
                note: "the length of mpc.beta; change both together".to_string(),
            },
        ));
    }
    for (k, &b) in m.beta.iter().enumerate() {
        c.weight(&format!("mpc.beta[{k}]"), b)?;
    }
    c.ordered(
        ("mpc.fleet_crit_distance_m", m.fleet_crit_distance_m.get()),
        ("mpc.fleet_safe_distance_m", m.fleet_safe_distance_m.get()),
        10.0,
        "m",
    )?;
    c.real(
        "mpc.obstacle_extra_m",
        m.obstacle_extra_m.get(),
        Interval::cc(0.0, 5.0),
        "m",
    )?;
    c.real(
        "mpc.obstacle_hard_extra_m",
        m.obstacle_hard_extra_m.get(),
        Interval::cc(0.0, 5.0),
        "m",
    )?;
    c.ordered(
        ("mpc.static_hard_margin_m", m.static_hard_margin_m.get()),
        ("mpc.static_margin_m", m.static_margin_m.get()),
        5.0,
        "m",
    )?;
    c.count("mpc.max_static_obstacles", m.max_static_obstacles, 0, 64)?;
    c.real(
        "mpc.deadline_s",
        m.deadline_s.get(),
        Interval::oc(0.0, 1.0),
        "s",
    )?;
    c.count("mpc.max_sqp_iterations", m.max_sqp_iterations, 1, 50)?;
    c.real(
        "mpc.decision_hysteresis",
        m.decision_hysteresis,
        Interval::cc(0.0, 1.0),
        "",
    )?;
    c.count("mpc.decision_threads", m.decision_threads, 1, 4)?;
    c.real(
        "mpc.yield_margin_s",
        m.yield_margin_s.get(),
        Interval::cc(0.0, 10.0),
        "s",
    )?;
    c.real("mpc.sweep_s", m.sweep_s.get(), Interval::cc(0.0, 10.0), "s")?;
    c.real(
        "mpc.stall_decisions_s",
        m.stall_decisions_s.get(),
        Interval::cc(0.0, 60.0),
        "s",
    )?;
    c.real(
        "mpc.turn_around_deg",
        m.turn_around_deg,
        Interval::cc(0.0, 180.0),
        "deg",
    )?;
    c.real(
        "mpc.turn_clear_m",
        m.turn_clear_m.get(),
        Interval::cc(0.0, 20.0),
        "m",
    )?;
    c.real(
        "mpc.yield_gap_m",
        m.yield_gap_m.get(),
        Interval::cc(0.0, 5.0),
        "m",
    )?;
    c.real(
        "mpc.solver_tolerance",
        m.solver_tolerance,
        Interval::oc(0.0, 1e-2),
        "",
    )?;
    c.real(
        "mpc.trust_region_m",
        m.trust_region_m.get(),
        Interval::oc(0.0, 10.0),
        "m",
    )?;
    c.real(
        "mpc.detour_margin_m",
        m.detour_margin_m.get(),
        Interval::cc(0.0, 2.0),
        "m",
    )?;
    c.real(
        "mpc.hard_margin_m",
        m.hard_margin_m.get(),
        Interval::cc(0.0, 1.0),
        "m",
    )?;
    c.real(
        "mpc.keep_aside_m",
        m.keep_aside_m.get(),
        Interval::cc(0.0, 2.0),
        "m",
    )?;
    c.ordered(
        ("mpc.keep_aside_near_m", m.keep_aside_near_m.get()),
        ("mpc.keep_aside_far_m", m.keep_aside_far_m.get()),
        20.0,
        "m",
    )
}

fn perception(c: &Check, cfg: &Config) -> Result<(), Error> {
    let g = &cfg.cgf;
    c.real("cgf.eps_m", g.eps_m.get(), Interval::gt(0.0), "m")?;
    c.at_least("cgf.min_samples", g.min_samples, 1)?;
    c.real("cgf.k_sigma", g.k_sigma, Interval::gt(0.0), "")?;
    c.count("cgf.max_ellipses", g.max_ellipses, 1, 64)?;

    let p = &cfg.predictor;
    if !(16..=512).contains(&p.crop_px) || !p.crop_px.is_multiple_of(16) {
        return Err(c.fail(
            "predictor.crop_px",
            p.crop_px,
            "a multiple of 16 in 16..=512 px",
        ));
    }
    c.real(
        "predictor.resolution_m_px",
        p.resolution_m_px,
        Interval::oc(0.0, 1.0),
        "m/px",
    )?;
    c.count("predictor.history", p.history, 2, 20)?;
    c.count("predictor.samples_per_map", p.samples_per_map, 1, 10_000)?;
    c.count("predictor.ncvm_samples", p.ncvm_samples, 1, 1000)?;
    c.count("predictor.sgan_samples", p.sgan_samples, 1, 1000)?;
    c.real(
        "predictor.ncvm_sigma_deg",
        p.ncvm_sigma_deg,
        Interval::cc(0.0, 90.0),
        "deg",
    )?;
    c.real(
        "predictor.threshold_ratio",
        p.threshold_ratio,
        Interval::co(0.0, 1.0),
        "",
    )?;
    c.real(
        "predictor.standing_speed_m_s",
        p.standing_speed_m_s,
        Interval::cc(0.0, 1.0),
        "m/s",
    )?;
    c.count("predictor.intra_threads", p.intra_threads, 1, 64)
}

fn eval_and_deadlines(c: &Check, cfg: &Config) -> Result<(), Error> {
    let e = &cfg.eval;
    c.real(
        "eval.time_limit_s",
        e.time_limit_s.get(),
        Interval::oc(0.0, 3600.0),
        "s",
    )?;
    c.real(
        "eval.goal_tolerance_m",
        e.goal_tolerance_m.get(),
        Interval::oc(0.0, 5.0),
        "m",
    )?;
    c.real(
        "eval.stop_speed_m_s",
        e.stop_speed_m_s.get(),
        Interval::oc(0.0, 5.0),
        "m/s",
    )?;
    c.count("eval.warmup_ticks", e.warmup_ticks, 0, 1000)?;
    c.real(
        "eval.passive_speed_m_s",
        e.passive_speed_m_s.get(),
        Interval::cc(0.0, 1.0),
        "m/s",
    )?;

    let d = &cfg.deadlines;
    for (key, v) in [
        ("deadlines.inference_per_person_s", d.inference_per_person_s),
        ("deadlines.predict_tick_s", d.predict_tick_s),
        ("deadlines.predictor_stage_s", d.predictor_stage_s),
        ("deadlines.grouping_s", d.grouping_s),
        ("deadlines.hop_s", d.hop_s),
        ("deadlines.link_s", d.link_s),
        ("deadlines.tracks_to_command_s", d.tracks_to_command_s),
        ("deadlines.tick_jitter_s", d.tick_jitter_s),
    ] {
        c.real(key, v.get(), Interval::gt(0.0), "s")?;
    }
    c.real(
        "deadlines.command_timeout_s",
        d.command_timeout_s.get(),
        Interval::gt(0.0),
        "s",
    )?;
    // `stale_prediction_ticks` and `stale_plan_ticks` are usizes: every value is allowed.
    c.real(
        "deadlines.fallback_growth_m_s",
        d.fallback_growth_m_s.get(),
        Interval::cc(0.0, 5.0),
        "m/s",
    )?;
    c.real(
        "deadlines.fallback_max_growth_m",
        d.fallback_max_growth_m.get(),
        Interval::cc(0.0, 5.0),
        "m",
    )
}
