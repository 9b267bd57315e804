//! Property tests over the configuration parser: arbitrary text and arbitrary `--set` overrides
//! never panic and every refusal is one line naming its origin; every key of the defaults reads
//! back through `--set`; valid configurations round-trip through `to_toml`.

use fonav_rt_config::{Config, Error};
use proptest::prelude::*;
use toml::{Table, Value};

/// Every leaf key path of the default configuration with its value, e.g. `("mpc.q_rpd", 10.0)`.
fn default_leaves() -> Vec<(String, Value)> {
    fn walk(prefix: &str, table: &Table, out: &mut Vec<(String, Value)>) {
        for (k, v) in table {
            let path = if prefix.is_empty() {
                k.clone()
            } else {
                format!("{prefix}.{k}")
            };
            match v {
                Value::Table(t) => walk(&path, t, out),
                other => out.push((path, other.clone())),
            }
        }
    }
    let table: Table = toml::from_str(&Config::default_config().to_toml()).unwrap();
    let mut out = Vec::new();
    walk("", &table, &mut out);
    out
}

fn default_keys() -> Vec<String> {
    default_leaves().into_iter().map(|(k, _)| k).collect()
}

/// A TOML-ish value: numbers of every kind (NaN and infinities included), strings, booleans,
/// arrays, inline tables and plain garbage.
fn value_text() -> impl Strategy<Value = String> {
    prop_oneof![
        any::<f64>().prop_map(|v| format!("{v:?}")),
        any::<i64>().prop_map(|v| v.to_string()),
        Just("nan".to_string()),
        Just("-inf".to_string()),
        any::<bool>().prop_map(|v| v.to_string()),
        "[a-z]{0,8}".prop_map(|s| format!("\"{s}\"")),
        prop::collection::vec(-1e3..1e3f64, 0..25).prop_map(|v| format!("{v:?}")),
        "[a-z_]{1,6}".prop_map(|k| format!("{{ {k} = 1 }}")),
        "[ -~]{0,12}",
    ]
}

/// A key: one of the schema's, a near miss, or a random dotted path.
fn key_text() -> impl Strategy<Value = String> {
    prop_oneof![
        3 => prop::sample::select(default_keys()),
        1 => prop::sample::select(default_keys()).prop_map(|k| format!("{k}x")),
        1 => "[a-z_]{1,8}(\\.[a-z_]{1,8}){0,2}",
        1 => "[ -~]{0,16}",
    ]
}

/// A TOML-ish document: section headers and `key = value` lines, some broken.
fn document_text() -> impl Strategy<Value = String> {
    let line = prop_oneof![
        prop::sample::select(vec![
            "timing",
            "robot",
            "pedestrian",
            "pedestrian.sf",
            "mpc",
            "cgf",
            "predictor",
            "eval",
            "deadlines",
            "mpcc",
        ])
        .prop_map(|s| format!("[{s}]")),
        (key_text(), value_text()).prop_map(|(k, v)| {
            // Keep the leaf name only, as it would appear under a section header.
            let leaf = k.rsplit('.').next().unwrap_or("").to_string();
            format!("{leaf} = {v}")
        }),
        (key_text(), value_text()).prop_map(|(k, v)| format!("{k} = {v}")),
        "[ -~]{0,20}",
    ];
    prop::collection::vec(line, 0..12).prop_map(|lines| lines.join("\n"))
}

/// Asserts a refusal is one `config error:` line naming `origin` and exits 2.
fn check_refusal(err: &Error, origin: &str) -> Result<(), TestCaseError> {
    let msg = err.to_string();
    prop_assert!(!msg.contains('\n'), "one line: {msg:?}");
    prop_assert!(msg.starts_with("config error: "), "{msg}");
    prop_assert_eq!(err.exit_code(), 2);
    if !matches!(err, Error::UnknownPreset { .. }) {
        let named = err.origin();
        prop_assert_eq!(named.as_deref(), Some(origin), "{}", msg);
    }
    Ok(())
}

#[test]
fn every_default_key_reads_back_through_set() {
    let default = Config::default_config();
    let leaves = default_leaves();
    assert!(leaves.len() > 60, "{} keys", leaves.len());
    for (key, value) in leaves {
        let built = Config::builder().set(&key, &value.to_string()).build();
        assert_eq!(built.as_ref().ok(), Some(&default), "{key} = {value}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn arbitrary_text_never_panics(text in "\\PC{0,200}") {
        if let Err(err) = Config::builder().toml_str("x.toml", &text).build() {
            check_refusal(&err, "x.toml")?;
        }
    }

    #[test]
    fn toml_ish_documents_never_panic(text in document_text()) {
        match Config::builder().toml_str("x.toml", &text).build() {
            Err(err) => check_refusal(&err, "x.toml")?,
            // Whatever was accepted is a complete, valid configuration again.
            Ok(cfg) => {
                let again = Config::builder().toml_str("y.toml", &cfg.to_toml()).build();
                prop_assert_eq!(again.ok(), Some(cfg));
            }
        }
    }

    #[test]
    fn arbitrary_overrides_never_panic(key in key_text(), value in value_text()) {
        match Config::builder().set(&key, &value).build() {
            Err(err) => {
                check_refusal(&err, "--set")?;
                // A refusal about a schema key names that key.
                if let Some(k) = err.key() {
                    prop_assert!(key.starts_with(k.split('[').next().unwrap_or(k)), "{key}: {err}");
                }
            }
            // Only a schema key (or a table of them, given an inline table) is accepted.
            Ok(_) => {
                let known = default_keys()
                    .iter()
                    .any(|k| k == &key || k.starts_with(&format!("{key}.")));
                prop_assert!(known, "{key} = {value} accepted");
            }
        }
    }

    #[test]
    fn valid_configs_round_trip_through_to_toml(
        tick in 0.01..=1.0f64,
        radius in 1e-3..=2.0f64,
        deadline in 1e-3..=1.0f64,
        q_rpd in 0.0..1e6f64,
        iterations in 1usize..=50,
        quantized in any::<bool>(),
    ) {
        let cfg = Config::builder()
            .set("timing.tick_s", &format!("{tick:?}"))
            .set("robot.radius_m", &format!("{radius:?}"))
            .set("mpc.deadline_s", &format!("{deadline:?}"))
            .set("mpc.q_rpd", &format!("{q_rpd:?}"))
            .set("mpc.max_sqp_iterations", &iterations.to_string())
            .set("predictor.quantized", &quantized.to_string())
            .build()
            .map_err(|e| TestCaseError::fail(e.to_string()))?;
        prop_assert_eq!(cfg.mpc.deadline_s.get(), deadline);
        prop_assert_eq!(cfg.mpc.max_sqp_iterations, iterations);
        let again = Config::builder().toml_str("round.toml", &cfg.to_toml()).build();
        prop_assert_eq!(again.ok(), Some(cfg));
    }
}
