//! `fonav suite generate` and `fonav eval --suite` end to end: the same seed writes the same
//! files, a suite's report adds up family by family, and a bad file in a suite is named.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn fonav(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_fonav"))
        .args(args)
        .output()
        .expect("fonav runs")
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("fonav-suite-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn ok(out: &Output) {
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

fn generate(dir: &Path, seed: &str) {
    ok(&fonav(&[
        "suite",
        "generate",
        "--map",
        "warehouse",
        "--count",
        "9",
        "--seed",
        seed,
        "--out",
        dir.to_str().unwrap(),
    ]));
}

/// File name → contents of every file in `dir`.
fn files(dir: &Path) -> Vec<(String, String)> {
    let mut out: Vec<(String, String)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let p = e.unwrap().path();
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read_to_string(&p).unwrap(),
            )
        })
        .collect();
    out.sort();
    out
}

#[test]
fn the_same_seed_writes_the_same_files() {
    let (a, b, c) = (tmp("a"), tmp("b"), tmp("c"));
    generate(&a, "7");
    generate(&b, "7");
    generate(&c, "8");
    let (fa, fb, fc) = (files(&a), files(&b), files(&c));
    // Nine scenarios, one per family, in the family order.
    assert_eq!(fa.len(), 9);
    assert_eq!(fa[0].0, "warehouse-0000-crossing.toml");
    assert_eq!(fa[8].0, "warehouse-0008-crowd.toml");
    assert_eq!(fa, fb);
    assert_ne!(fa, fc);
}

#[test]
fn a_suite_report_adds_up_per_family() {
    let dir = tmp("eval");
    generate(&dir.join("scenarios"), "3");
    let out = fonav(&[
        "eval",
        "--suite",
        dir.join("scenarios").to_str().unwrap(),
        "--controller",
        "rpp",
        "--runs",
        "2",
        "--json",
        "--out",
        dir.join("runs").to_str().unwrap(),
    ]);
    ok(&out);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in [
        "success_pct",
        "at_fault_collision_pct",
        "passive_collision_pct",
        "timeout_pct",
        "freezing_s",
        "time_to_goal_ratio",
        "intimate_time_pct",
        "per_family",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    // 9 scenarios × 2 runs; each family has one scenario, so 2 runs.
    assert_eq!(
        (v["scenarios"].as_u64(), v["runs"].as_u64()),
        (Some(9), Some(18))
    );
    let families = v["per_family"].as_object().unwrap();
    assert_eq!(families.len(), 9);
    let pct = |s: &serde_json::Value, k: &str| s[k].as_f64().unwrap_or(0.0);
    let mut success = 0.0;
    for (name, s) in families {
        assert_eq!(s["runs"].as_u64(), Some(2), "{name}");
        // Every collision is either the robot's fault or not.
        let split = pct(s, "at_fault_collision_pct") + pct(s, "passive_collision_pct");
        assert!(
            (split - pct(s, "collision_pct")).abs() < 1e-9,
            "{name}: {s}"
        );
        success += pct(s, "success_pct") * 2.0;
    }
    assert!((success / 18.0 - pct(&v, "success_pct")).abs() < 1e-9);
    // One record line per episode, with its scenario and family; a collision has its detail.
    let run_dir = Path::new(v["run_dir"].as_str().unwrap());
    let records = std::fs::read_to_string(run_dir.join("records.jsonl")).unwrap();
    let lines: Vec<serde_json::Value> = records
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 18);
    for l in &lines {
        assert!(families.contains_key(l["family"].as_str().unwrap()));
        let collided = l["end"] == "collision";
        assert_eq!(
            l["collision_detail"].is_object(),
            collided,
            "{}",
            l["scenario"]
        );
    }
    assert_eq!(files(&run_dir.join("scenarios")).len(), 9);
}

#[test]
fn a_bad_file_in_a_suite_is_named_with_exit_2() {
    let dir = tmp("bad");
    generate(&dir, "3");
    let bad = dir.join("warehouse-0000-crossing.toml");
    let text = std::fs::read_to_string(&bad).unwrap();
    std::fs::write(&bad, text.replacen("speed_m_s = ", "speed_m_s = 9", 1)).unwrap();
    let out = fonav(&[
        "eval",
        "--suite",
        dir.to_str().unwrap(),
        "--controller",
        "rpp",
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("warehouse-0000-crossing.toml: key `people[0].speed_m_s`")
            && err.contains("is outside (0, 3] m/s"),
        "{err}"
    );
}
