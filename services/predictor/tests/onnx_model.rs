//! The learned predictor end to end on a real exported model: the one `tools/test.sh` trains
//! for a few steps (FONAV_SMOKE_MODEL), else the shipped warehouse ENLL model. Also the
//! start-up errors: missing model, truncated model, metadata that contradicts the config.

use fonav_predictor::{EnergyPredictor, Error};
use fonav_rt_config::{Config, PredictorConfig};
use fonav_shared_types::{MapSpec, Prediction, Predictor, StaticMap, Track};
use glam::DVec2;
use std::path::{Path, PathBuf};

fn model() -> PathBuf {
    let p = std::env::var_os("FONAV_SMOKE_MODEL")
        .map(PathBuf::from)
        .unwrap_or_else(|| fonav_predictor::energy::model_dir().join("warehouse-enll.onnx"));
    assert!(
        p.is_file(),
        "{} missing: run `bash tools/test.sh` (it trains the smoke model)",
        p.display()
    );
    p
}

fn cfg() -> PredictorConfig {
    Config::builder().build().unwrap().predictor
}

/// 30 m square with one box: enough for scene crops with both values.
fn map() -> StaticMap {
    StaticMap::from_spec(&MapSpec {
        name: "t".into(),
        boundary: vec![[-15.0, -15.0], [15.0, -15.0], [15.0, 15.0], [-15.0, 15.0]],
        obstacles: vec![vec![[2.0, -1.0], [4.0, -1.0], [4.0, 1.0], [2.0, 1.0]]],
    })
    .unwrap()
}

fn walker(id: u32, start: DVec2, step: DVec2) -> Track {
    Track {
        id,
        history: (0..5).map(|k| start + step * k as f64).collect(),
    }
}

#[test]
fn a_trained_model_loads_and_predicts_every_person_in_one_batch() {
    let mut p = EnergyPredictor::load(&model(), &cfg(), 20, 0.2, map(), 7).unwrap();
    let tracks = [
        walker(1, DVec2::new(-4.0, 0.0), DVec2::new(0.25, 0.0)),
        walker(2, DVec2::new(0.0, 6.0), DVec2::new(0.0, -0.2)),
        // Off the map and non-finite people are dropped; the others are still predicted.
        walker(3, DVec2::new(40.0, 0.0), DVec2::ZERO),
        walker(4, DVec2::new(f64::NAN, 0.0), DVec2::ZERO),
    ];
    let mut out = Prediction::default();
    p.predict(&tracks, 20, &mut out);
    assert_eq!(out.ids, vec![1, 2, 3, 4]);
    for (person, t) in out.samples.iter().zip(&tracks).take(2) {
        assert_eq!(person.len(), 20);
        let now = *t.history.last().unwrap();
        for step in person {
            assert_eq!(step.len(), 100, "samples_per_map");
            // Every sample is a pixel centre inside the person's 12.8 m crop.
            assert!(step.iter().all(|s| (*s - now).abs().max_element() < 6.4));
        }
    }
    assert!(out.samples[2].iter().all(Vec::is_empty));
    assert!(out.samples[3].iter().all(Vec::is_empty));
    assert_eq!(p.inference_histogram().len(), 1, "one batched call");
    assert_eq!(p.failures(), 0);

    // Same seed, same samples; the maps themselves sum to one.
    let mut again = EnergyPredictor::load(&model(), &cfg(), 20, 0.2, map(), 7).unwrap();
    let mut out2 = Prediction::default();
    again.predict(&tracks, 20, &mut out2);
    assert_eq!(out, out2);
    let mut maps = Vec::new();
    let h = [tracks[0].history.as_slice()];
    let grids = again.probability_maps(&h, 20, &mut maps).unwrap();
    assert_eq!((grids.len(), maps.len()), (1, 20 * 64 * 64));
    for m in maps.chunks_exact(64 * 64) {
        let total: f64 = m.iter().map(|v| f64::from(*v)).sum();
        assert!((total - 1.0).abs() < 1e-4, "{total}");
    }
}

/// A copy of the model and its metadata in a fresh directory, the metadata edited by `edit`.
fn copy_with(name: &str, edit: impl FnOnce(&mut serde_json::Value)) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("fonav-model-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let src = model();
    let dst = dir.join("m.onnx");
    std::fs::copy(&src, &dst).unwrap();
    let mut meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(src.with_extension("json")).unwrap())
            .unwrap();
    edit(&mut meta);
    std::fs::write(dst.with_extension("json"), meta.to_string()).unwrap();
    dst
}

fn load_err(p: &Path) -> String {
    let e = EnergyPredictor::load(p, &cfg(), 20, 0.2, map(), 1).unwrap_err();
    e.to_string()
}

#[test]
fn metadata_that_contradicts_the_config_is_refused_by_name() {
    let p = copy_with("crop", |m| m["crop_px"] = 96.into());
    let msg = load_err(&p);
    assert!(
        msg.contains("`crop_px` is 96") && msg.contains("predictor.crop_px = 64"),
        "{msg}"
    );
    let p = copy_with("horizon", |m| m["horizon"] = 10.into());
    assert!(load_err(&p).contains("`horizon` is 10"));
    let p = copy_with("loss", |m| m["loss"] = "mse".into());
    assert!(load_err(&p).contains("`loss` is mse"));
}

#[test]
fn missing_and_truncated_models_are_clear_errors() {
    let gone = std::env::temp_dir().join("fonav-no-such-model.onnx");
    let e = EnergyPredictor::load(&gone, &cfg(), 20, 0.2, map(), 1).unwrap_err();
    assert!(matches!(e, Error::Read { .. }), "{e}");
    assert!(e.to_string().contains("fonav-no-such-model.json"), "{e}");

    let p = copy_with("truncated", |_| {});
    let bytes = std::fs::read(&p).unwrap();
    std::fs::write(&p, &bytes[..bytes.len() / 3]).unwrap();
    let msg = load_err(&p);
    assert!(
        msg.contains("cannot load the model") && msg.contains("m.onnx"),
        "{msg}"
    );
}

#[test]
fn a_standing_person_is_predicted_to_stay_put() {
    let mut p = EnergyPredictor::load(&model(), &cfg(), 20, 0.2, map(), 7).unwrap();
    // 5 positions within 4 cm: 0.05 m/s, below the default 0.1 m/s.
    let still = walker(1, DVec2::new(-6.0, 5.0), DVec2::new(0.01, 0.0));
    let mut out = Prediction::default();
    p.predict(&[still], 20, &mut out);
    let now = DVec2::new(-5.96, 5.0);
    assert!(
        out.samples[0]
            .iter()
            .all(|s| s.len() == 100 && s.iter().all(|p| p.distance(now) < 1e-12))
    );
    assert_eq!(
        p.inference_histogram().len(),
        0,
        "no network call for nobody walking"
    );
}
