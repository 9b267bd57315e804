//! Property tests: in-range values given with `set` read back exactly;
//! out-of-range values always give `OutOfRange` naming the key.

use fonav_rt_config::{Config, Error};
use proptest::prelude::*;

/// Reads a few numeric keys back from a config.
fn read(cfg: &Config, key: &str) -> f64 {
    match key {
        "timing.tick_s" => cfg.timing.tick_s.get(),
        "robot.radius_m" => cfg.robot.radius_m.get(),
        "robot.v_max_m_s" => cfg.robot.v_max_m_s.get(),
        "mpc.q_rpd" => cfg.mpc.q_rpd,
        "predictor.threshold_ratio" => cfg.predictor.threshold_ratio,
        "eval.time_limit_s" => cfg.eval.time_limit_s.get(),
        _ => unreachable!("{key}"),
    }
}

/// (key, an in-range value)
fn in_range() -> impl Strategy<Value = (&'static str, f64)> {
    prop_oneof![
        (1e-6..=1.0f64).prop_map(|v| ("timing.tick_s", v)),
        (1e-6..=2.0f64).prop_map(|v| ("robot.radius_m", v)),
        (1e-6..=5.0f64).prop_map(|v| ("robot.v_max_m_s", v)),
        (0.0..1e6f64).prop_map(|v| ("mpc.q_rpd", v)),
        (0.0..1.0f64).prop_map(|v| ("predictor.threshold_ratio", v)),
        (1e-3..=3600.0f64).prop_map(|v| ("eval.time_limit_s", v)),
    ]
}

/// (key, an out-of-range value)
fn out_of_range() -> impl Strategy<Value = (&'static str, f64)> {
    prop_oneof![
        (-1e6..=0.0f64).prop_map(|v| ("timing.tick_s", v)),
        (1.0f64..1e6)
            .prop_filter("> 1", |v| *v > 1.0)
            .prop_map(|v| ("timing.tick_s", v)),
        (-1e6..=0.0f64).prop_map(|v| ("robot.radius_m", v)),
        (2.000001f64..1e6).prop_map(|v| ("robot.radius_m", v)),
        (5.000001f64..1e6).prop_map(|v| ("robot.v_max_m_s", v)),
        (-1e6..-1e-9f64).prop_map(|v| ("mpc.q_rpd", v)),
        (1.0f64..1e6).prop_map(|v| ("predictor.threshold_ratio", v)),
        (3600.001f64..1e9).prop_map(|v| ("eval.time_limit_s", v)),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn in_range_values_build_and_read_back((key, v) in in_range()) {
        // `{:?}` prints the shortest text that parses back to the same f64.
        let cfg = Config::builder().set(key, &format!("{v:?}")).build();
        prop_assert!(cfg.is_ok(), "{key} = {v:?}: {}", cfg.unwrap_err());
        prop_assert_eq!(read(&cfg.unwrap(), key), v);
    }

    #[test]
    fn out_of_range_values_are_rejected((key, v) in out_of_range()) {
        let err = Config::builder().set(key, &format!("{v:?}")).build().unwrap_err();
        let named = matches!(&err, Error::OutOfRange { key: k, file, .. } if k == key && file == "--set");
        prop_assert!(named, "{key} = {v:?}: {err:?}");
    }

    #[test]
    fn integer_counts_in_and_out_of_range(n in 0usize..200) {
        let built = Config::builder().set("cgf.max_ellipses", &n.to_string()).build();
        if (1..=64).contains(&n) {
            prop_assert_eq!(built.unwrap().cgf.max_ellipses, n);
        } else {
            let named = matches!(&built, Err(Error::OutOfRange { key, .. }) if key == "cgf.max_ellipses");
            prop_assert!(named, "{n}: {built:?}");
        }
    }
}
