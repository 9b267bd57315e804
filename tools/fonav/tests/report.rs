//! `fonav report`: a run directory written by the latency recorder, read back as JSON with
//! numbers checked by hand, the plot, and exit code 2 for a missing or empty directory.

use fonav_latency::LatencyRecorder;
use std::process::Command;

fn fonav(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_fonav"))
        .args(args)
        .output()
        .expect("fonav runs")
}

fn tmp(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("fonav-report-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// HdrHistogram (3 significant digits) reports a bucket's highest value: exact or ≤ 0.1 % above.
fn assert_hdr(v: &serde_json::Value, exact: f64, what: &str) {
    let r = v.as_f64().unwrap_or_else(|| panic!("{what}: {v}"));
    assert!(
        r >= exact && r <= exact * 1.001,
        "{what}: {r}, expected {exact}"
    );
}

#[test]
fn report_json_has_hand_checked_percentiles_and_budget_counts() {
    let dir = tmp("run");
    let rec = LatencyRecorder::builder()
        .stage("inference_per_person", 3.0)
        .spawn(&dir, "predictor")
        .unwrap();
    let inference = rec.stage_id("inference_per_person").unwrap();
    // 0.01, 0.02, …, 4.00 ms: 400 values, 100 of them over the 3 ms budget.
    for k in 1..=400u64 {
        rec.record(inference, k * 10_000);
    }
    rec.finish().unwrap();
    let rec = LatencyRecorder::builder()
        .stage("solve", 20.0)
        .spawn(&dir, "mpc")
        .unwrap();
    let solve = rec.stage_id("solve").unwrap();
    // 1, 2, …, 10 ms: all within 20 ms.
    for k in 1..=10u64 {
        rec.record(solve, k * 1_000_000);
    }
    rec.finish().unwrap();

    let out = fonav(&["report", dir.to_str().unwrap(), "--json"]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["run_dir"], dir.to_str().unwrap());
    let p = &v["stages"]["predictor/inference_per_person"];
    assert_eq!(p["count"], 400);
    // Ranks ⌈q·400⌉: 200th, 360th, 396th, 400th (p99.9 = rank ⌈399.6⌉ = 400) of k·0.01 ms.
    assert_hdr(&p["p50_ms"], 2.00, "p50");
    assert_hdr(&p["p90_ms"], 3.60, "p90");
    assert_hdr(&p["p99_ms"], 3.96, "p99");
    assert_hdr(&p["p999_ms"], 4.00, "p99.9");
    assert_hdr(&p["max_ms"], 4.00, "max");
    assert_eq!(p["budget_ms"], 3.0);
    assert_eq!(p["over_budget"], 100);
    assert_eq!(p["p99_over_budget"], true);
    assert_eq!(p["dropped"], 0);

    let m = &v["stages"]["mpc/solve"];
    assert_eq!(m["count"], 10);
    assert_hdr(&m["p50_ms"], 5.0, "mpc p50");
    assert_hdr(&m["p99_ms"], 10.0, "mpc p99");
    assert_hdr(&m["max_ms"], 10.0, "mpc max");
    assert_eq!(m["budget_ms"], 20.0);
    assert_eq!(m["over_budget"], 0);
    assert_eq!(m["p99_over_budget"], false);

    // The picture carries its own text: the legend column (right of x = 800) holds one line
    // per stage, so its top rows have dark glyph pixels; an empty legend would be all white.
    let png = image::open(dir.join("latency.png")).unwrap().to_rgb8();
    assert_eq!(png.dimensions(), (1200, 640));
    let dark_in = |x0: u32, y0: u32, x1: u32, y1: u32| {
        (x0..x1)
            .flat_map(|x| (y0..y1).map(move |y| (x, y)))
            .filter(|&(x, y)| png.get_pixel(x, y).0.iter().all(|&c| c < 100))
            .count()
    };
    assert!(dark_in(848, 80, 1200, 130) > 100, "legend rows are blank");
    // The title above the plot.
    assert!(dark_in(100, 0, 700, 40) > 100, "no title");

    // The table marks the stage over budget.
    let out = fonav(&["report", dir.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(0));
    let text = String::from_utf8_lossy(&out.stdout);
    let line = text
        .lines()
        .find(|l| l.trim_start().starts_with("inference_per_person"))
        .unwrap_or_else(|| panic!("{text}"));
    assert!(line.contains("OVER BUDGET"), "{text}");
    let solve = text
        .lines()
        .find(|l| l.trim_start().starts_with("solve"))
        .unwrap_or_else(|| panic!("{text}"));
    assert!(!solve.contains("OVER BUDGET"), "{text}");
}

#[test]
fn a_missing_or_empty_run_directory_exits_2_naming_it() {
    let missing = tmp("missing");
    let out = fonav(&["report", missing.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(missing.to_str().unwrap()) && err.contains("does not exist"),
        "{err}"
    );

    let empty = tmp("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let out = fonav(&["report", empty.to_str().unwrap(), "--json"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(empty.to_str().unwrap()) && err.contains("no latency logs"),
        "{err}"
    );
    assert!(out.stdout.is_empty());
}
