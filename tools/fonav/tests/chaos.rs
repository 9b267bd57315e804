//! A short fault-injection campaign (the CI version of `fonav chaos --duration 5m`): 6 SIGKILLs
//! of the predictor, the grouper and the MPCs in 40 s of the real-time long-term scenario. Every
//! killed service must come back (the supervisor restarts it), nothing may hang, every base
//! tick must have had a command (fresh, held or a brake), and no iceoryx2 file may be left.
//!
//! Recovery times are asserted against 1 s only loosely (the p99 figure is the 5-minute
//! CLI run's): a loaded CI machine and the test profile's build are slower than `--release`.

use serde_json::Value;
use std::process::Command;

#[test]
fn six_kills_in_forty_seconds_all_recover_with_no_hang_and_no_leftovers() {
    let dir = std::env::temp_dir().join(format!("fonav-chaos-{}", std::process::id()));
    let out = Command::new(env!("CARGO_BIN_EXE_fonav"))
        .args([
            "chaos",
            "--scenario",
            "long-term",
            "--duration",
            "40s",
            "--rate",
            "10/min",
            "--seed",
            "1",
            "--json",
            "--out",
        ])
        .arg(&dir)
        .output()
        .expect("fonav runs");
    assert!(
        out.status.success(),
        "fonav chaos failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let r: Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
    let n = |k: &str| {
        r[k].as_f64()
            .unwrap_or_else(|| panic!("{k} missing in {r}"))
    };
    // floor(40 s · 10/min) = 6 kills, spread over the first 38 s.
    assert_eq!(n("kills"), 6.0, "{r}");
    assert_eq!(n("recovered"), 6.0, "every killed service is back: {r}");
    assert!(n("recovery_max_s") < 5.0, "{r}");
    assert_eq!(n("hangs"), 0.0, "{r}");
    assert_eq!(n("missed_commands"), 0.0, "{r}");
    assert_eq!(n("leftover_shm_files"), 0.0, "{r}");
    assert!(n("restarts") >= 6.0, "{r}");
    // 40 s of 0.2 s ticks.
    assert!((195.0..=205.0).contains(&n("ticks")), "{r}");
    let log = r["kill_log"].as_array().expect("kill log");
    assert!(log.iter().all(|k| k["name"] != "world"), "{r}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The degraded mode: the grouper or the predictor kept down 2 s at a time, so the MPCs get no
/// ellipses for ~10 ticks. They must keep commanding on the constant-velocity fallback (counted
/// as degraded ticks), so that no base ever times out into a brake.
#[test]
fn with_the_grouper_or_predictor_down_the_mpcs_keep_driving_degraded() {
    let dir = std::env::temp_dir().join(format!("fonav-chaos-down-{}", std::process::id()));
    let out = Command::new(env!("CARGO_BIN_EXE_fonav"))
        .args([
            "chaos",
            "--scenario",
            "long-term",
            "--duration",
            "24s",
            "--rate",
            "5/min",
            "--kill",
            "grouper,predictor",
            "--down",
            "2s",
            "--seed",
            "2",
            "--json",
            "--out",
        ])
        .arg(&dir)
        .output()
        .expect("fonav runs");
    assert!(
        out.status.success(),
        "fonav chaos failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let r: Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
    let n = |k: &str| {
        r[k].as_f64()
            .unwrap_or_else(|| panic!("{k} missing in {r}"))
    };
    // floor(24 s · 5/min) = 2 outages of 2 s = 10 ticks each; the first tick of each is
    // bridged by shifting the last ellipses, the rest (≈ 9 ticks × 3 robots) are degraded.
    assert_eq!(n("kills"), 2.0, "{r}");
    assert_eq!(n("recovered"), 2.0, "{r}");
    assert!(n("degraded_ticks") >= 2.0 * 3.0 * 5.0, "{r}");
    assert_eq!(n("brake_events"), 0.0, "the MPCs kept commanding: {r}");
    assert_eq!(n("missed_commands"), 0.0, "{r}");
    assert_eq!(n("hangs"), 0.0, "{r}");
    assert_eq!(n("leftover_shm_files"), 0.0, "{r}");
    let _ = std::fs::remove_dir_all(&dir);
}
