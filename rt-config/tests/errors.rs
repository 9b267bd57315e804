//! Every error names the origin, the key path, the value and what is allowed.

use std::path::PathBuf;

use fonav_rt_config::{Config, Error};

/// Writes `text` to a fresh temporary file and returns its path.
fn temp_file(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("fonav-rt-config-tests-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

fn file_error(name: &str, text: &str) -> (PathBuf, Error) {
    let path = temp_file(name, text);
    let err = Config::builder().file(&path).build().unwrap_err();
    std::fs::remove_file(&path).unwrap();
    (path, err)
}

#[test]
fn unknown_key_names_file_key_and_expected_keys() {
    let (path, err) = file_error("unknown.toml", "[mpc]\nq_rpd = 1.0\nq_foo = 2.0\n");
    match &err {
        Error::UnknownKey {
            file,
            key,
            value,
            expected,
        } => {
            assert_eq!(file, &path.display().to_string());
            assert_eq!(key, "mpc.q_foo");
            assert_eq!(value, "2.0");
            assert!(expected.starts_with("q_rpd, q_vel, "), "{expected}");
            assert!(expected.contains("trust_region_m"), "{expected}");
        }
        other => panic!("expected UnknownKey, got {other:?}"),
    }
    let msg = err.to_string();
    assert!(
        msg.starts_with(&format!(
            "config error: {}: unknown key `mpc.q_foo` = 2.0; expected one of: q_rpd, q_vel,",
            path.display()
        )),
        "{msg}"
    );
    assert!(!msg.contains('\n'));
}

#[test]
fn the_removed_robot_margins_are_unknown_keys() {
    // robot.margin_m and robot.social_margin_m were validated but never read (the authors'
    // margins are folded into mpc.obstacle_extra_m); a file that still sets one is refused.
    for key in ["margin_m", "social_margin_m"] {
        let (path, err) = file_error("old.toml", &format!("[robot]\n{key} = 0.2\n"));
        let msg = err.to_string();
        assert!(
            msg.starts_with(&format!(
                "config error: {}: unknown key `robot.{key}` = 0.2; expected one of: radius_m, \
                 v_min_m_s,",
                path.display()
            )),
            "{msg}"
        );
        assert_eq!(err.exit_code(), 2);
    }
}

#[test]
fn unknown_section_and_nested_key() {
    let err = Config::builder()
        .toml_str("s", "[mpcc]\nq = 1\n")
        .build()
        .unwrap_err();
    assert!(matches!(&err, Error::UnknownKey { key, expected, .. }
        if key == "mpcc" && expected.contains("timing") && expected.contains("deadlines")));
    let err = Config::builder()
        .toml_str("s", "[pedestrian.sf]\nforce = 1\n")
        .build()
        .unwrap_err();
    assert!(matches!(&err, Error::UnknownKey { key, expected, .. }
        if key == "pedestrian.sf.force" && expected == "max_distance_m, max_angle_rad, max_force"));
}

#[test]
fn out_of_range_names_file_key_value_and_allowed() {
    let (path, err) = file_error("range.toml", "[robot]\nv_max_m_s = -1\n");
    let expected = format!(
        "config error: {}: key `robot.v_max_m_s` = -1 is out of range; allowed: (0, 5] m/s",
        path.display()
    );
    assert_eq!(err.to_string(), expected);
    assert!(matches!(&err, Error::OutOfRange { key, value, allowed, .. }
        if key == "robot.v_max_m_s" && value == "-1" && allowed == "(0, 5] m/s"));
    assert_eq!(err.exit_code(), 2);
}

#[test]
fn beta_of_wrong_length_names_mpc_beta() {
    let (path, err) = file_error("beta.toml", "[mpc]\nbeta = [1.0, 2.0, 3.0]\n");
    match &err {
        Error::OutOfRange {
            file,
            key,
            value,
            allowed,
        } => {
            assert_eq!(file, &path.display().to_string());
            assert_eq!(key, "mpc.beta");
            assert_eq!(value, "[3 values]");
            assert!(allowed.contains("exactly 20 values"), "{allowed}");
        }
        other => panic!("expected OutOfRange, got {other:?}"),
    }
}

#[test]
fn horizon_changed_alone_points_at_its_file_and_mentions_beta() {
    let err = Config::builder()
        .toml_str("h.toml", "[timing]\nhorizon_steps = 10\n")
        .build()
        .unwrap_err();
    let msg = err.to_string();
    assert!(
        msg.starts_with("config error: h.toml: key `timing.horizon_steps` = 10"),
        "{msg}"
    );
    assert!(msg.contains("mpc.beta"), "{msg}");
    assert!(msg.contains("builtin:presets/default.toml"), "{msg}");
}

#[test]
fn negative_beta_entry_is_out_of_range() {
    let mut beta = vec!["100.0"; 20];
    beta[7] = "-1.0";
    let text = format!("[mpc]\nbeta = [{}]\n", beta.join(", "));
    let err = Config::builder().toml_str("b", &text).build().unwrap_err();
    assert!(
        matches!(&err, Error::OutOfRange { key, value, .. } if key == "mpc.beta[7]" && value == "-1")
    );
}

#[test]
fn wrong_type_names_the_key() {
    let (path, err) = file_error("type.toml", "[robot]\nradius_m = \"big\"\n");
    match &err {
        Error::WrongType {
            file,
            key,
            value,
            message,
        } => {
            assert_eq!(file, &path.display().to_string());
            assert_eq!(key, "robot.radius_m");
            assert_eq!(value, "\"big\"");
            assert_eq!(message, "expected f64, found string");
        }
        other => panic!("expected WrongType, got {other:?}"),
    }
}

#[test]
fn unknown_enum_variant_lists_the_allowed_ones() {
    let err = Config::builder()
        .set("pedestrian.model", "crowd")
        .build()
        .unwrap_err();
    assert_eq!(
        err.to_string(),
        "config error: --set: key `pedestrian.model` = \"crowd\" is out of range; \
         allowed: one of: none, sf, minisf"
    );
}

#[test]
fn toml_syntax_error_is_parse_with_file_and_position() {
    let (path, err) = file_error("syntax.toml", "[timing]\ntick_s = = 0.1\n");
    match &err {
        Error::Parse { file, message } => {
            assert_eq!(file, &path.display().to_string());
            assert!(message.starts_with("line 2, column "), "{message}");
        }
        other => panic!("expected Parse, got {other:?}"),
    }
    assert!(!err.to_string().contains('\n'));
}

#[test]
fn missing_file_is_io() {
    let path = std::env::temp_dir().join("fonav-rt-config-tests-does-not-exist.toml");
    let err = Config::builder().file(&path).build().unwrap_err();
    assert!(
        matches!(&err, Error::Io { file, .. } if file == &path),
        "{err:?}"
    );
    assert!(err.to_string().contains("does-not-exist.toml"));
}

#[test]
fn unknown_preset_lists_the_known_ones() {
    let err = Config::builder().preset("ral2026").build().unwrap_err();
    match &err {
        Error::UnknownPreset { name, known } => {
            assert_eq!(name, "ral2026");
            assert_eq!(known, &["default", "ral2025-table1", "ral2025-s4-longterm"]);
        }
        other => panic!("expected UnknownPreset, got {other:?}"),
    }
    assert_eq!(
        err.to_string(),
        "config error: unknown preset `ral2026`; known presets: default, ral2025-table1, ral2025-s4-longterm"
    );
}

#[test]
fn set_out_of_range_has_origin_set() {
    let err = Config::builder()
        .set("timing.tick_s", "0")
        .build()
        .unwrap_err();
    assert!(
        matches!(&err, Error::OutOfRange { file, key, value, .. }
        if file == "--set" && key == "timing.tick_s" && value == "0"),
        "{err:?}"
    );
}

#[test]
fn bad_set_value_and_key_are_parse_errors_from_set() {
    let err = Config::builder()
        .set("mpc.beta", "[1.0,")
        .build()
        .unwrap_err();
    assert!(
        matches!(&err, Error::Parse { file, .. } if file == "--set"),
        "{err:?}"
    );
    let err = Config::builder()
        .set("mpc..q_rpd", "1")
        .build()
        .unwrap_err();
    assert!(
        matches!(&err, Error::Parse { file, .. } if file == "--set"),
        "{err:?}"
    );
}

#[test]
fn origin_is_the_file_that_set_the_key_not_default() {
    let path = temp_file("radius.toml", "[robot]\nradius_m = -1\n");
    let err = Config::builder()
        .toml_str("other.toml", "[mpc]\nq_rpd = 1.0\n")
        .file(&path)
        .build()
        .unwrap_err();
    std::fs::remove_file(&path).unwrap();
    assert_eq!(err.origin(), Some(path.display().to_string()));
    assert!(!err.to_string().contains("default.toml"), "{err}");
    assert_eq!(err.key(), Some("robot.radius_m"));
}

#[test]
fn a_later_layer_fixing_a_key_takes_over_its_origin() {
    // a.toml breaks the radius, b.toml repairs it, c.toml breaks it again.
    let err = Config::builder()
        .toml_str("a.toml", "[robot]\nradius_m = -1\n")
        .toml_str("b.toml", "robot = { radius_m = 0.3 }\n")
        .toml_str("c.toml", "[robot]\nradius_m = 9\n")
        .build()
        .unwrap_err();
    assert_eq!(err.origin().as_deref(), Some("c.toml"));
    assert!(
        Config::builder()
            .toml_str("a.toml", "[robot]\nradius_m = -1\n")
            .toml_str("b.toml", "robot = { radius_m = 0.3 }\n")
            .build()
            .is_ok()
    );
}

#[test]
fn critical_steps_above_horizon() {
    let err = Config::builder()
        .set("timing.critical_steps", "21")
        .build()
        .unwrap_err();
    assert!(
        matches!(&err, Error::OutOfRange { key, value, allowed, file }
        if key == "timing.critical_steps" && value == "21" && allowed.starts_with("0..=20")
            && file == "--set"),
        "{err:?}"
    );
}

#[test]
fn fleet_safe_below_crit() {
    let err = Config::builder()
        .set("mpc.fleet_safe_distance_m", "0.5")
        .build()
        .unwrap_err();
    assert!(
        matches!(&err, Error::OutOfRange { key, allowed, .. }
        if key == "mpc.fleet_safe_distance_m" && allowed.starts_with("[1, 10] m")),
        "{err:?}"
    );
}

#[test]
fn nan_and_inf_are_rejected() {
    for (key, value) in [
        ("robot.radius_m", "nan"),
        ("mpc.q_rpd", "inf"),
        ("deadlines.command_timeout_s", "+inf"),
        ("robot.acc_min_m_s2", "-inf"),
        ("mpc.solver_tolerance", "nan"),
    ] {
        let err = Config::builder().set(key, value).build().unwrap_err();
        assert!(
            matches!(&err, Error::OutOfRange { key: k, .. } if k == key),
            "{key}: {err:?}"
        );
    }
}

#[test]
fn negative_count_and_crop_not_multiple_of_16() {
    let err = Config::builder()
        .set("predictor.history", "-3")
        .build()
        .unwrap_err();
    assert!(
        matches!(&err, Error::OutOfRange { key, value, .. }
        if key == "predictor.history" && value == "-3"),
        "{err:?}"
    );
    let err = Config::builder()
        .set("predictor.crop_px", "72")
        .build()
        .unwrap_err();
    assert!(
        matches!(&err, Error::OutOfRange { key, .. } if key == "predictor.crop_px"),
        "{err:?}"
    );
}

#[test]
fn passive_speed_is_checked_against_its_closed_range() {
    // [0, 1] m/s: both ends allowed, just outside either refused.
    for ok in ["0", "1"] {
        let cfg = Config::builder()
            .set("eval.passive_speed_m_s", ok)
            .build()
            .unwrap();
        assert_eq!(cfg.eval.passive_speed_m_s.get(), ok.parse::<f64>().unwrap());
    }
    for bad in ["-0.01", "1.01"] {
        let err = Config::builder()
            .set("eval.passive_speed_m_s", bad)
            .build()
            .unwrap_err();
        assert_eq!(
            err.to_string(),
            format!(
                "config error: --set: key `eval.passive_speed_m_s` = {bad} is out of range; \
                 allowed: [0, 1] m/s"
            )
        );
    }
}

#[test]
fn sgan_samples_defaults_to_the_authors_20_and_is_range_checked() {
    assert_eq!(
        Config::builder().build().unwrap().predictor.sgan_samples,
        20
    );
    for bad in ["0", "1001"] {
        let err = Config::builder()
            .set("predictor.sgan_samples", bad)
            .build()
            .unwrap_err();
        assert!(
            matches!(&err, Error::OutOfRange { key, value, .. }
            if key == "predictor.sgan_samples" && value == bad),
            "{err:?}"
        );
    }
    let ok = Config::builder()
        .set("predictor.sgan_samples", "1000")
        .build();
    assert_eq!(ok.unwrap().predictor.sgan_samples, 1000);
}
