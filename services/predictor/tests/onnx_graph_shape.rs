//! Issue 6, bad input: a model whose graph does not have the shape its metadata (and the
//! configuration) promise is refused at load, naming the model file, the tensor and both shapes.
//! (Missing, truncated and contradicting-metadata models are in `onnx_model.rs`.)

mod common;

use fonav_predictor::{EnergyPredictor, Error};
use fonav_rt_config::Config;
use std::path::PathBuf;

/// The shipped warehouse ENLL model: 64×64 crops, 5 past positions, 20 maps.
fn model() -> PathBuf {
    let p = fonav_predictor::energy::model_dir().join("warehouse-enll.onnx");
    assert!(p.is_file(), "{} missing", p.display());
    p
}

/// Copies the model with its metadata edited by `edit`; returns the copy's path.
fn copy_with(name: &str, edit: impl FnOnce(&mut serde_json::Value)) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("fonav-graph-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let src = model();
    let dst = dir.join("m.onnx");
    std::fs::copy(&src, &dst).unwrap();
    let text = std::fs::read_to_string(src.with_extension("json")).unwrap();
    let mut meta: serde_json::Value = serde_json::from_str(&text).unwrap();
    edit(&mut meta);
    std::fs::write(dst.with_extension("json"), meta.to_string()).unwrap();
    dst
}

#[test]
fn a_graph_of_another_crop_size_is_refused_with_both_shapes() {
    // Metadata and configuration agree on 96 px crops; the graph itself takes 64 px.
    let p = copy_with("crop96", |m| m["crop_px"] = 96.into());
    let cfg = Config::builder()
        .set("predictor.crop_px", "96")
        .build()
        .unwrap()
        .predictor;
    let err = EnergyPredictor::load(&p, &cfg, 20, 0.2, common::open_floor(), 1).unwrap_err();
    match &err {
        Error::Mismatch {
            path,
            field,
            found,
            expected,
        } => {
            assert_eq!(path, &p);
            assert_eq!(*field, "graph");
            assert_eq!(found, "`input` with shape Some([-1, 6, 64, 64])");
            assert_eq!(
                expected,
                "a float tensor `input` of shape [-1, 6, 96, 96] (-1: batch)"
            );
        }
        other => panic!("expected Mismatch, got {other:?}"),
    }
    assert!(err.is_bad_input());
    assert!(!err.to_string().contains('\n'), "{err}");
}

#[test]
fn a_tensor_name_the_graph_lacks_is_refused() {
    let p = copy_with("name", |m| m["output_name"] = "maps".into());
    let cfg = Config::default_config().predictor;
    let err = EnergyPredictor::load(&p, &cfg, 20, 0.2, common::open_floor(), 1).unwrap_err();
    assert!(
        matches!(&err, Error::Mismatch { field: "graph", found, .. } if found == "`maps` with shape None"),
        "{err:?}"
    );
}
