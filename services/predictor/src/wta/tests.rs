//! MPC-WTA on the shipped warehouse model and hand-built histories.

use super::*;
use crate::error::Error;
use fonav_rt_config::Config;
use fonav_shared_types::MapSpec;

fn cfg() -> PredictorConfig {
    Config::builder().build().unwrap().predictor
}

fn model() -> PathBuf {
    let p = crate::energy::model_dir().join("warehouse-wta.onnx");
    assert!(p.is_file(), "{} missing", p.display());
    p
}

/// 30 m of open floor around the origin. (In a hand-made aisle, shelves at |y| ∈ [1.5, 3], the
/// 4 s mean of the shipped model drifts 1.5 m aside, towards turns it learned in the warehouse.)
fn floor() -> StaticMap {
    StaticMap::from_spec(&MapSpec {
        name: "floor".into(),
        boundary: vec![[-15.0, -15.0], [15.0, -15.0], [15.0, 15.0], [-15.0, 15.0]],
        obstacles: vec![],
    })
    .unwrap()
}

/// A 30 m square with one aisle along x at y = 0: shelves at |y| ∈ [1.5, 3] for |x| ≤ 10.
fn aisle() -> StaticMap {
    StaticMap::from_spec(&MapSpec {
        name: "aisle".into(),
        boundary: vec![[-15.0, -15.0], [15.0, -15.0], [15.0, 15.0], [-15.0, 15.0]],
        obstacles: vec![
            vec![[-10.0, 1.5], [10.0, 1.5], [10.0, 3.0], [-10.0, 3.0]],
            vec![[-10.0, -3.0], [10.0, -3.0], [10.0, -1.5], [-10.0, -1.5]],
        ],
    })
    .unwrap()
}

/// 8 ticks of 0.2 s at `step` per tick from `start`.
fn walker(id: u32, start: DVec2, step: DVec2) -> Track {
    Track {
        id,
        history: (0..8).map(|k| start + step * k as f64).collect(),
    }
}

fn load_on(map: StaticMap) -> WtaPredictor {
    WtaPredictor::load(&model(), &cfg(), 20, 0.2, map).unwrap()
}

fn load() -> WtaPredictor {
    load_on(aisle())
}

#[test]
fn a_person_walking_1_m_s_along_x_is_predicted_2_to_5_m_ahead_at_4_s() {
    let mut p = load_on(floor());
    assert_eq!(p.hypotheses(), 20, "M = 20, the authors' num_hypos");
    let t = walker(5, DVec2::new(-6.0, 0.0), DVec2::new(0.2, 0.0));
    let now = t.history[7];
    let mut out = Prediction::default();
    p.predict(std::slice::from_ref(&t), 20, &mut out);
    assert_eq!(out.ids, vec![5]);
    let steps = &out.samples[0];
    assert_eq!(steps.len(), 20);
    for s in steps {
        assert_eq!(s.len(), 20, "one sample per hypothesis");
        assert!(s.iter().all(|q| q.is_finite()));
    }
    let mean = steps[19].iter().sum::<DVec2>() / 20.0 - now;
    assert!((2.0..=5.0).contains(&mean.x), "4 s mean offset {mean}");
    assert!(mean.y.abs() < 1.0, "4 s mean offset {mean}");
    // Nearer steps lie nearer: the 1 s mean is short of the 4 s one.
    let one_s = steps[4].iter().sum::<DVec2>() / 20.0 - now;
    assert!(one_s.x < mean.x, "1 s {one_s}, 4 s {mean}");
    assert_eq!(p.inference_histogram().len(), 1);
    assert_eq!(p.failures(), 0);
}

#[test]
fn people_are_batched_standing_ones_stay_and_off_map_ones_are_dropped() {
    let mut p = load();
    let tracks = [
        walker(1, DVec2::new(-6.0, 0.0), DVec2::new(0.2, 0.0)),
        walker(2, DVec2::new(4.0, 0.0), DVec2::ZERO),
        walker(3, DVec2::new(40.0, 0.0), DVec2::new(0.2, 0.0)),
        walker(4, DVec2::new(6.0, 0.0), DVec2::new(-0.2, 0.0)),
    ];
    let mut out = Prediction::default();
    p.predict(&tracks, 10, &mut out);
    assert_eq!(out.ids, vec![1, 2, 3, 4]);
    assert!(out.samples.iter().all(|s| s.len() == 10));
    assert!(
        out.samples[1]
            .iter()
            .all(|s| s == &vec![DVec2::new(4.0, 0.0); 20])
    );
    assert!(out.samples[2].iter().all(Vec::is_empty));
    // The walker heading −x is predicted towards −x: the batch keeps people apart.
    let now = tracks[3].history[7];
    let mean = out.samples[3][9].iter().sum::<DVec2>() / 20.0 - now;
    assert!(mean.x < -0.5, "{mean}");
    assert_eq!(
        p.inference_histogram().len(),
        1,
        "one call for both walkers"
    );
    // No randomness: the same tracks give the same samples.
    let mut again = Prediction::default();
    load().predict(&tracks, 10, &mut again);
    assert_eq!(out, again);
}

#[test]
fn metadata_that_contradicts_the_config_is_refused_by_field() {
    let dir = std::env::temp_dir().join(format!("fonav-wta-meta-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(model().with_extension("json")).unwrap();
    let onnx = dir.join("m.onnx");
    let edit = |field: &str, value: serde_json::Value| {
        let mut meta: serde_json::Value = serde_json::from_str(&text).unwrap();
        meta[field] = value;
        std::fs::write(onnx.with_extension("json"), meta.to_string()).unwrap();
        model::read_metadata(&onnx, &cfg(), 20).unwrap_err()
    };
    let field_of = |e: Error| match e {
        Error::Mismatch { field, .. } => field,
        other => panic!("expected a mismatch, got {other}"),
    };
    assert_eq!(field_of(edit("crop_px", 96.into())), "crop_px");
    assert_eq!(field_of(edit("horizon", 12.into())), "horizon");
    assert_eq!(
        field_of(edit("schema", "fonav-predictor-model/1".into())),
        "schema"
    );
    assert_eq!(field_of(edit("hypotheses", 0.into())), "hypotheses");
    std::fs::remove_dir_all(&dir).unwrap();
}
