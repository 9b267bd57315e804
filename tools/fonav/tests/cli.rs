//! The `fonav` binary end to end: exit codes, error messages and reproducible JSON.

use std::process::Command;

fn fonav(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_fonav"))
        .args(args)
        .output()
        .expect("fonav runs")
}

fn tmp(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("fonav-cli-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn unknown_config_key_exits_2_naming_the_key_and_file() {
    let dir = tmp("unknown");
    let file = dir.join("bad.toml");
    std::fs::write(&file, "[mpc]\nq_foo = 1.0\n").unwrap();
    let out = fonav(&[
        "eval",
        "--runs",
        "1",
        "--out",
        dir.to_str().unwrap(),
        "--config",
        file.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("mpc.q_foo") && err.contains("bad.toml"),
        "{err}"
    );
}

#[test]
fn out_of_range_value_exits_2_naming_key_value_and_range() {
    let dir = tmp("range");
    let out = fonav(&[
        "eval",
        "--runs",
        "1",
        "--out",
        dir.to_str().unwrap(),
        "--set",
        "robot.v_max_m_s=-1",
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("robot.v_max_m_s") && err.contains("-1") && err.contains("allowed"),
        "{err}"
    );
    assert_eq!(err.lines().count(), 1, "one line: {err}");
}

#[test]
fn unknown_scenario_exits_2_listing_the_known_ones() {
    let out = fonav(&["eval", "--runs", "1", "--scenario", "s9"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("s9") && err.contains("long-term"), "{err}");
}

#[test]
fn identical_json_evals_agree_on_every_result_key() {
    let dir = tmp("json");
    let args = [
        "eval",
        "--scenario",
        "s2",
        "--controller",
        "rpp",
        "--runs",
        "12",
        "--seed",
        "1",
        "--json",
        "--out",
        dir.to_str().unwrap(),
    ];
    let a = fonav(&args);
    let b = fonav(&args);
    assert_eq!(
        a.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&a.stderr)
    );
    // Every result must repeat exactly; the measured timings (solver and predictor CPU time)
    // are the only keys that may differ between two runs on a loaded machine.
    let results = |stdout: &[u8]| {
        let mut v: serde_json::Value = serde_json::from_slice(stdout).unwrap();
        let map = v.as_object_mut().unwrap();
        map.retain(|k, _| !k.starts_with("solve_") && !k.starts_with("predict_cpu_"));
        v
    };
    assert_eq!(results(&a.stdout), results(&b.stdout));
    let v: serde_json::Value = serde_json::from_slice(&a.stdout).unwrap();
    for key in [
        "scenario",
        "controller",
        "predictor",
        "runs",
        "seed",
        "success_pct",
        "collision_pct",
        "timeout_pct",
        "smoothness_lin",
        "smoothness_ang",
        "clearance_static_m",
        "clearance_dynamic_m",
        "deviation_mean_m",
        "deviation_std_m",
        "deviation_max_m",
        "solve_mean_s",
        "solve_p99_s",
        "solve_max_s",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    assert_eq!(v["runs"], 12);
    // RPP runs no MPC, so there is no solver to name.
    assert!(v["solver"].is_null(), "{}", v["solver"]);
    let pct = v["success_pct"].as_f64().unwrap()
        + v["collision_pct"].as_f64().unwrap()
        + v["timeout_pct"].as_f64().unwrap();
    assert!((pct - 100.0).abs() < 1e-9);
    // The run directory holds one record line per run.
    let run_dir = v["run_dir"].as_str().unwrap();
    let records =
        std::fs::read_to_string(std::path::Path::new(run_dir).join("records.jsonl")).unwrap();
    assert_eq!(records.lines().count(), 12);
}

#[test]
fn teb_mpc_evaluates_beside_the_papers_row() {
    // `--controller teb-mpc` runs, and the table prints the paper's TEB-MPC row of S2 (56 %)
    // beside fonav's.
    let dir = tmp("teb");
    let out = fonav(&[
        "eval",
        "--scenario",
        "s2",
        "--controller",
        "teb-mpc",
        "--runs",
        "2",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("fonav TEB-MPC"), "{text}");
    assert!(text.contains("seed 1, solver scp-clarabel:"), "{text}");
    let paper = text
        .lines()
        .find(|l| l.starts_with("paper TEB-MPC"))
        .unwrap_or_else(|| panic!("no paper row: {text}"));
    assert!(paper.trim_end().ends_with("56%"), "{paper}");
}

#[test]
fn render_writes_a_gif() {
    let dir = tmp("gif");
    let gif = dir.join("s3.gif");
    let out = fonav(&[
        "render",
        "--scenario",
        "s3",
        "--seed",
        "1",
        "--every",
        "5",
        "--out",
        gif.to_str().unwrap(),
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let bytes = std::fs::read(&gif).unwrap();
    assert_eq!(&bytes[..6], b"GIF89a");
    // S3's warehouse is 33 m x 29.3 m: 528 x 469 px at 16 px/m, and the 200 px panel beside.
    use image::AnimationDecoder;
    let decoder = image::codecs::gif::GifDecoder::new(std::io::Cursor::new(bytes)).unwrap();
    let frames: Vec<image::RgbaImage> = decoder
        .into_frames()
        .map(|f| f.unwrap().into_buffer())
        .collect();
    assert_eq!(frames[0].dimensions(), (728, 469));
    // The panel's second line is the time ("t = 1.0 s   tick 5", then "t = 2.0 s ..."): it
    // holds glyphs, and they change from frame to frame far more than the title line does
    // (which differs only by the GIF's per-frame palette on anti-aliased edges).
    let dark_at = |f: &image::RgbaImage, y0: u32| -> Vec<bool> {
        (536..728)
            .flat_map(|x| (y0..y0 + 17).map(move |y| (x, y)))
            .map(|(x, y)| f.get_pixel(x, y).0[..3].iter().all(|&c| c < 100))
            .collect()
    };
    let changed = |y0: u32| {
        let (a, b) = (dark_at(&frames[0], y0), dark_at(&frames[1], y0));
        a.iter().zip(&b).filter(|(p, q)| p != q).count()
    };
    let time_dark = dark_at(&frames[0], 25).iter().filter(|&&d| d).count();
    assert!(time_dark > 40, "{time_dark} dark pixels on the time line");
    let (time, title) = (changed(25), changed(8));
    assert!(
        time > 10 && time > 3 * title,
        "time line: {time} pixels changed, title: {title}"
    );
}
