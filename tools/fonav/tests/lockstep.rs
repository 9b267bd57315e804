//! Lockstep equivalence: the pipeline as separate processes over iceoryx2 (`fonav run
//! --lockstep`) gives run records bit-identical to in-process `fonav eval` for the same seed
//! (S1–S3 as the issue asks, and S4).
//!
//! Both runs get a 1 s solver deadline: the SCP loop stops at its deadline, so a solve that
//! overran 0.1 s in one run (a loaded CI machine, an unoptimised build) and not in the other would
//! make them differ for reasons of wall-clock time, not of the pipeline.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

fn fonav(args: &[&str]) -> std::process::Output {
    let out = Command::new(env!("CARGO_BIN_EXE_fonav"))
        .args(args)
        .output()
        .expect("fonav runs");
    assert!(
        out.status.success(),
        "fonav {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn first_record(path: &Path) -> Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut v: Value = serde_json::from_str(text.lines().next().expect("one record")).unwrap();
    // `fonav eval` adds its metrics (and any collision detail) to each line; the record
    // itself is the rest.
    v.as_object_mut().unwrap().remove("metrics");
    v.as_object_mut().unwrap().remove("collision_detail");
    v
}

fn check(scenario: &str) {
    check_named(scenario, scenario, &[]);
}

/// `scenario` (a name or a file) whose `name` is `name`, with `extra` arguments to `fonav run`.
fn check_named(scenario: &str, name: &str, extra: &[&str]) {
    let dir: PathBuf =
        std::env::temp_dir().join(format!("fonav-lockstep-{}-{name}", std::process::id()));
    let out = dir.to_str().unwrap();
    let common = ["--seed", "3", "--set", "mpc.deadline_s=1.0"];
    let mut eval = vec![
        "eval",
        "--scenario",
        scenario,
        "--controller",
        "mpc",
        "--predictor",
        "enll",
        "--runs",
        "1",
        "--threads",
        "1",
        "--out",
        out,
    ];
    eval.extend(common);
    fonav(&eval);
    let mut run = vec![
        "run",
        "--scenario",
        scenario,
        "--lockstep",
        "--no-gif",
        "--json",
        "--out",
        out,
    ];
    run.extend(common);
    run.extend(extra);
    let report: Value = serde_json::from_slice(&fonav(&run).stdout).unwrap();
    assert_eq!(report["missed_commands"], 0, "{report}");

    assert_eq!(report["restarts"], 0, "{report}");
    let in_process = first_record(&dir.join(format!("{name}-mpc-enll-seed3-n1/records.jsonl")));
    let pipeline = first_record(&dir.join(format!("run-{name}-lockstep-seed3/records.jsonl")));
    assert!(
        in_process["ticks"].as_u64().unwrap() > 20,
        "{}",
        in_process["ticks"]
    );
    assert_eq!(report["ticks"], in_process["ticks"]);
    // Value equality compares every f64 exactly (serde_json round-trips them).
    if in_process != pipeline {
        let (a, b) = (&in_process["robots"], &pipeline["robots"]);
        panic!(
            "{name}: records differ; in-process robots {}, pipeline robots {}",
            &a.to_string()[..400.min(a.to_string().len())],
            &b.to_string()[..400.min(b.to_string().len())]
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn lockstep_pipeline_equals_in_process_s1() {
    check("s1");
}

#[test]
fn lockstep_pipeline_equals_in_process_s2() {
    check("s2");
}

#[test]
fn lockstep_pipeline_equals_in_process_s3() {
    check("s3");
}

/// The hospital scenario: a person stands on the robot's route, so the MPC's detour around
/// standing people (which reads the tracks) is exercised across processes too.
#[test]
fn lockstep_pipeline_equals_in_process_s4() {
    check("s4");
}

/// Three robots on three hosts (issue 18): each MPC on its own iceoryx2 domain, the world,
/// predictor and grouper on the edge host, plans, states, commands, tracks and ellipses only
/// over the Zenoh links. The long-term scenario cut to 6 s (30 ticks) keeps it short.
#[test]
fn lockstep_across_three_hosts_equals_in_process_long_term() {
    let full = include_str!("../../../sim/scenarios/long-term.toml");
    assert!(full.contains("time_limit_s = 200.0"));
    let short = full.replace("time_limit_s = 200.0", "time_limit_s = 6.0");
    let file = std::env::temp_dir().join(format!("fonav-hosts-{}.toml", std::process::id()));
    std::fs::write(&file, short).unwrap();
    check_named(file.to_str().unwrap(), "long-term", &["--hosts", "3"]);
    let _ = std::fs::remove_file(&file);
}
