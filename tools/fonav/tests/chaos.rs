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
    assert!(
        log.iter()
            .any(|k| k["name"].as_str().is_some_and(|n| n.starts_with("mpc")))
    );
    let run_dir = std::path::Path::new(r["run_dir"].as_str().expect("run_dir"));
    every_base_knows_where_its_robot_is_on_its_route(run_dir);
    let _ = std::fs::remove_dir_all(&dir);
}

/// What a restarted MPC resumes from: the docking index each base keeps (world.json) must point
/// at the reference sample nearest its robot. (When the MPCs never sent theirs, every base
/// kept 0, and a robot whose MPC restarted mid-lap drove back towards its route's start.)
fn every_base_knows_where_its_robot_is_on_its_route(run_dir: &std::path::Path) {
    let world: Value = serde_json::from_str(
        &std::fs::read_to_string(run_dir.join("world.json")).expect("world.json"),
    )
    .expect("world.json is JSON");
    let docking = world["docking"].as_array().expect("docking per robot");
    let records = std::fs::read_to_string(run_dir.join("records.jsonl")).expect("records");
    let last: Value =
        serde_json::from_str(records.lines().last().expect("a record")).expect("a record per line");
    let scenario = fonav_sim::Scenario::load("long-term").expect("built-in scenario");
    let config = fonav_rt_config::Config::builder()
        .preset("ral2025-s4-longterm")
        .build()
        .expect("preset");
    let episode_ticks = last["ticks"].as_u64().expect("the episode's ticks");
    let stepper = fonav_sim::Stepper::new(&scenario, &config, 0, 1);
    assert_eq!(docking.len(), stepper.tasks().len(), "{world}");
    for (i, task) in stepper.tasks().iter().enumerate() {
        let d = docking[i].as_u64().expect("an index") as usize;
        let pose = last["robots"][i]["poses"]
            .as_array()
            .and_then(|p| p.last())
            .expect("a pose");
        let at = glam::DVec2::new(pose["x"].as_f64().unwrap(), pose["y"].as_f64().unwrap());
        let docked = task
            .reference
            .get(d)
            .expect("index within the reference")
            .position;
        // A robot may stand well off its route (giving way to a person at a T-junction it
        // turns 2 m into the side aisle), so the docked sample need not be near the robot, only
        // about as near as any sample of the route is (0.5 m: the command's docking is one tick
        // older than the pose).
        let nearest = task
            .reference
            .iter()
            .map(|s| s.position.distance(at))
            .fold(f64::INFINITY, f64::min);
        // 10 s (50 ticks) into an episode every robot is metres along its route. (A collision
        // ends an episode, and the next one starts from each route's start.)
        if episode_ticks > 50 {
            assert!(d > 10, "robot {i}: docking {d} ({world})");
        }
        assert!(
            docked.distance(at) < nearest + 0.5,
            "robot {i} at {at}: its base keeps docking {d} at {docked}, {:.2} m off, but the \
             route passes {nearest:.2} m from it",
            docked.distance(at)
        );
    }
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

/// Issue 20: the supervisor itself SIGKILLed 3 times in 30 s, restarted by the campaign as
/// systemd would. Every time the whole pipeline must come back, the world must go on with the
/// episode in progress from its journal (one record whose 150 ticks span every kill, not an
/// episode replayed from its start), and nothing may be left in shared memory.
#[test]
fn three_supervisor_kills_lose_no_tick_of_the_episode_in_progress() {
    let dir = std::env::temp_dir().join(format!("fonav-chaos-sup-{}", std::process::id()));
    let out = Command::new(env!("CARGO_BIN_EXE_fonav"))
        .args([
            "chaos",
            "--scenario",
            "long-term",
            "--duration",
            "30s",
            "--rate",
            "6/min",
            "--kill",
            "supervisor",
            "--seed",
            "3",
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
    // floor(30 s · 6/min) = 3 kills, each followed by a new supervisor and a resumed world.
    assert_eq!(n("kills"), 3.0, "{r}");
    assert_eq!(n("recovered"), 3.0, "{r}");
    assert_eq!(n("supervisor_restarts"), 3.0, "{r}");
    assert_eq!(n("world_resumed"), 3.0, "{r}");
    assert_eq!(n("hangs"), 0.0, "{r}");
    assert_eq!(n("collisions"), 0.0, "{r}");
    assert_eq!(n("missed_commands"), 0.0, "{r}");
    assert_eq!(n("leftover_shm_files"), 0.0, "{r}");
    // 30 s of 0.2 s ticks, all in the one long-term episode (200 s limit) the kills cut into.
    assert_eq!(n("ticks"), 150.0, "{r}");
    let run_dir = std::path::Path::new(r["run_dir"].as_str().expect("run_dir"));
    let records = std::fs::read_to_string(run_dir.join("records.jsonl")).expect("records");
    let lines: Vec<&str> = records.lines().collect();
    assert_eq!(lines.len(), 1, "{records}");
    let record: Value = serde_json::from_str(lines[0]).expect("a record");
    assert_eq!(record["ticks"], 150, "{}", lines[0]);
    // The episode ended, so its journal is gone.
    assert!(!run_dir.join("episode.jsonl").exists());
    let _ = std::fs::remove_dir_all(&dir);
}
