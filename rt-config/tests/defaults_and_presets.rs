//! The default file and the built-in presets: exact values and round trips.

use fonav_rt_config::{Config, PRESETS, PedestrianModel, PredictorNetwork};

#[test]
fn default_has_the_documented_values() {
    let cfg = Config::default_config();
    assert_eq!(cfg.timing.tick_s.get(), 0.2);
    assert_eq!(cfg.timing.horizon_steps, 20);
    assert_eq!(cfg.timing.critical_steps, 5);
    assert_eq!(cfg.robot.radius_m.get(), 0.25);
    assert_eq!(cfg.robot.v_min_m_s.get(), -0.5);
    assert_eq!(cfg.robot.v_max_m_s.get(), 1.5);
    assert_eq!(cfg.robot.omega_max_rad_s.get(), 0.5);
    assert_eq!(cfg.robot.acc_min_m_s2.get(), -1.0);
    assert_eq!(cfg.robot.acc_max_m_s2.get(), 1.0);
    assert_eq!(cfg.robot.alpha_max_rad_s2.get(), 3.0);
    assert_eq!(cfg.mpc.beta, vec![100.0; 20]);
    assert_eq!(cfg.mpc.q_rpd, 10.0);
    assert_eq!(cfg.mpc.q_crit_dyn, 1000.0);
    assert!(cfg.mpc.static_constraints);
    assert_eq!(cfg.pedestrian.model, PedestrianModel::None);
    assert_eq!(cfg.pedestrian.minisf.max_distance_m.get(), 3.0);
    assert_eq!(cfg.pedestrian.minisf.max_force, 0.5);
    assert_eq!(cfg.pedestrian.sf.max_angle_rad, std::f64::consts::FRAC_PI_4);
    assert_eq!(cfg.eval.time_limit_s.get(), 40.0);
    assert_eq!(cfg.eval.passive_speed_m_s.get(), 0.05);
    assert_eq!(cfg.mpc.solver_tolerance, 1e-6);
}

#[test]
fn default_trait_and_default_preset_equal_default_config() {
    let cfg = Config::default_config();
    assert_eq!(Config::default(), cfg);
    assert_eq!(Config::builder().preset("default").build().unwrap(), cfg);
}

#[test]
fn every_preset_builds() {
    for name in PRESETS {
        let built = Config::builder().preset(name).build();
        assert!(built.is_ok(), "preset {name}: {}", built.unwrap_err());
    }
}

#[test]
fn table1_only_disables_static_constraints_what_needs_them_the_safety_filter_the_turn_and_the_student()
 {
    let cfg = Config::builder().preset("ral2025-table1").build().unwrap();
    assert!(!cfg.mpc.static_constraints);
    let mut expected = Config::default_config();
    expected.mpc.static_constraints = false;
    expected.mpc.cvm_critical = false;
    expected.mpc.standing_critical = false;
    expected.mpc.keep_aside_m.0 = 0.0;
    expected.safety.enabled = false;
    expected.mpc.decisions = false;
    expected.mpc.stall_decisions_s.0 = 0.0;
    expected.mpc.gap_acceptance = false;
    expected.mpc.turn_around_deg = 0.0;
    expected.predictor.network = PredictorNetwork::Teacher;
    assert_eq!(cfg, expected);
}

#[test]
fn s4_longterm_changes_exactly_the_listed_keys() {
    let cfg = Config::builder()
        .preset("ral2025-s4-longterm")
        .build()
        .unwrap();
    assert_eq!(cfg.mpc.beta[4], 80.0);
    assert_eq!(cfg.robot.v_max_m_s.get(), 1.0);
    assert_eq!(cfg.pedestrian.model, PedestrianModel::Minisf);

    let mut expected = Config::default_config();
    expected.mpc.q_acc_ang = 0.5;
    expected.mpc.q_rpd = 2.0;
    expected.mpc.q_vel = 0.5;
    expected.mpc.q_reverse = 5.0;
    expected.mpc.q_terminal_pos = 0.01;
    expected.mpc.beta = vec![
        100.0, 100.0, 100.0, 100.0, 80.0, 80.0, 80.0, 50.0, 50.0, 50.0, 20.0, 20.0, 10.0, 10.0,
        5.0, 5.0, 2.0, 2.0, 1.0, 1.0,
    ];
    expected.mpc.static_margin_m.0 = 0.55;
    expected.mpc.obstacle_extra_m.0 = 0.45;
    expected.mpc.obstacle_hard_extra_m.0 = 0.25;
    expected.pedestrian.speed_m_s.0 = 0.8;
    expected.pedestrian.stagger_m_s.0 = 0.05;
    expected.pedestrian.model = PedestrianModel::Minisf;
    expected.pedestrian.blend_desired_heading = true;
    expected.robot.v_max_m_s.0 = 1.0;
    expected.eval.time_limit_s.0 = 200.0;
    assert_eq!(cfg, expected);
}

#[test]
fn to_toml_round_trips_every_preset() {
    for name in PRESETS {
        let cfg = Config::builder().preset(name).build().unwrap();
        let text = cfg.to_toml();
        let back = Config::builder().toml_str("x", &text).build();
        assert_eq!(back.as_ref().ok(), Some(&cfg), "preset {name}: {back:?}");
    }
}

#[test]
fn to_toml_is_complete_on_its_own() {
    // Every key is written: the output parses as a full Config without the
    // default layer's help.
    let cfg = Config::builder()
        .preset("ral2025-s4-longterm")
        .build()
        .unwrap();
    let parsed: Config = toml::from_str(&cfg.to_toml()).unwrap();
    assert_eq!(parsed, cfg);
}

#[test]
fn later_layers_win_and_sets_win_over_files() {
    let cfg = Config::builder()
        .set("mpc.q_rpd", "3.0")
        .toml_str("a", "[mpc]\nq_rpd = 1.0\nq_vel = 7.0\n")
        .toml_str("b", "[mpc]\nq_vel = 8.0\n")
        .preset("ral2025-s4-longterm")
        .build()
        .unwrap();
    assert_eq!(cfg.mpc.q_rpd, 3.0); // --set beats files, whatever the call order
    assert_eq!(cfg.mpc.q_vel, 8.0); // later file beats earlier file and preset
    assert_eq!(cfg.mpc.q_acc_ang, 0.5); // preset beats default
    assert_eq!(cfg.mpc.q_acc_lin, 1.0); // untouched default survives the merge
}

#[test]
fn set_accepts_bare_words_arrays_and_integers_for_floats() {
    let cfg = Config::builder()
        .set("pedestrian.model", "minisf")
        .set("predictor.input", "\"full-map\"")
        .set("cgf.covariance", "axis-aligned")
        .set("timing.horizon_steps", "3")
        .set("timing.critical_steps", "2")
        .set("mpc.beta", "[1, 2.5, 3]")
        .set("robot.v_max_m_s", "2")
        .build()
        .unwrap();
    assert_eq!(cfg.pedestrian.model, PedestrianModel::Minisf);
    assert_eq!(
        cfg.predictor.input,
        fonav_rt_config::PredictorInput::FullMap
    );
    assert_eq!(
        cfg.cgf.covariance,
        fonav_rt_config::CovarianceModel::AxisAligned
    );
    assert_eq!(cfg.mpc.beta, vec![1.0, 2.5, 3.0]);
    assert_eq!(cfg.robot.v_max_m_s.get(), 2.0);
}

#[test]
fn embedded_preset_text_is_exposed() {
    let text = fonav_rt_config::preset_toml("ral2025-table1").unwrap();
    assert!(text.contains("static_constraints = false"));
    assert!(fonav_rt_config::preset_toml("nope").is_none());
}

#[test]
fn teb_has_the_documented_defaults_and_checks_its_ranges() {
    let t = Config::default_config().teb;
    assert_eq!(t.iterations, 4);
    assert_eq!(
        (
            t.person_margin_m.get(),
            t.static_margin_m.get(),
            t.max_step_m.get()
        ),
        (0.3, 0.2, 0.5)
    );
    assert_eq!(
        (t.w_time, t.w_path, t.w_kinematics, t.w_obstacle),
        (1.0, 1.0, 1000.0, 1000.0)
    );
    for (key, bad, allowed) in [
        ("teb.iterations", "0", "1..=50"),
        ("teb.max_step_m", "0", "(0, 5] m"),
        ("teb.person_margin_m", "-0.1", "[0, 3] m"),
        ("teb.w_obstacle", "-1", "finite and >= 0"),
    ] {
        let err = Config::builder().set(key, bad).build().unwrap_err();
        assert!(
            matches!(&err, fonav_rt_config::Error::OutOfRange { key: k, allowed: a, .. }
                if k == key && a.starts_with(allowed)),
            "{key}: {err}"
        );
    }
}
