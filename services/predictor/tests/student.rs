//! The distilled students (the shipped ones and the warehouse candidate): a quarter of their
//! teachers' multiply-adds (from the metadata), and a walker forecast ahead along their line (the
//! mean of each step's samples).

mod common;

use fonav_predictor::EnergyPredictor;
use fonav_rt_config::Config;
use fonav_shared_types::{Prediction, Predictor, Track};
use glam::DVec2;

/// The students: shipped where they passed the evaluation gate, else among the candidates.
const STUDENTS: [&str; 3] = [
    "hospital-enll-student",
    "crossroad-enll-student",
    "candidates/warehouse-enll-student",
];

fn metadata(name: &str) -> serde_json::Value {
    let p = fonav_predictor::energy::model_dir().join(format!("{name}.json"));
    let text = std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    serde_json::from_str(&text).unwrap()
}

/// Mean of the samples at each step for one person walking +x at `speed` m/s.
fn mean_path(name: &str, speed: f64) -> Vec<DVec2> {
    let cfg = Config::builder().build().unwrap().predictor;
    let path = fonav_predictor::energy::model_dir().join(format!("{name}.onnx"));
    let mut p = EnergyPredictor::load(&path, &cfg, 20, 0.2, common::open_floor(), 3).unwrap();
    let track = Track {
        id: 1,
        history: (0..5)
            .map(|k| DVec2::new(-4.0 + 0.2 * speed * k as f64, 0.0))
            .collect(),
    };
    let mut out = Prediction::default();
    p.predict(&[track], 20, &mut out);
    out.samples[0]
        .iter()
        .map(|s| s.iter().copied().sum::<DVec2>() / s.len() as f64)
        .collect()
}

#[test]
fn each_student_does_a_quarter_of_the_work() {
    for name in STUDENTS {
        let teacher = name
            .trim_start_matches("candidates/")
            .replace("-student", "");
        let (s, t) = (metadata(name), metadata(&teacher));
        assert_eq!(s["network"]["width"], 8, "{name}");
        assert_eq!(s["loss"], t["loss"], "{name}");
        let macs = s["network"]["macs_per_person"].as_f64().unwrap();
        // The teachers predate the field: 160.6 M multiply-adds (width 16, 64×64 crops).
        assert!(macs < 0.27 * 160.6e6, "{name}: {macs}");
    }
}

#[test]
fn each_student_forecasts_a_walker_ahead_along_their_line() {
    for name in STUDENTS {
        // Last seen at x = -3.2 m walking +x at 1 m/s: constant velocity says x = 0.8 m at 4 s.
        let m = mean_path(name, 1.0);
        let ahead = |k: usize| m[k].x + 3.2;
        assert!(ahead(4) < ahead(9) && ahead(9) < ahead(19), "{name}: {m:?}");
        // Measured 2.8–3.7 m ahead and 0.3–0.8 m aside (the teachers: 1.8–4.2 m, 0.4–1.05 m).
        assert!(ahead(19) > 2.0, "{name}: {}", m[19]);
        assert!(m[19].y.abs() < 1.0, "{name}: {}", m[19]);
    }
}
