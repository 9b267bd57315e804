//! A multi-hypothesis model on disk: `<name>.onnx` plus `<name>.json` written by
//! `tools/train` (`fonav_train/export.py`, `export_hypotheses`), checked against the
//! configuration before the first tick.

use crate::error::Result;
use crate::metadata;
use fonav_rt_config::{PredictorConfig, PredictorInput};
use serde::Deserialize;
use std::path::Path;

/// The metadata schema this build reads.
pub const SCHEMA: &str = "fonav-hypotheses-model/1";

/// What `tools/train` records about a multi-hypothesis model (the fields fonav checks).
#[derive(Debug, Clone, Deserialize)]
pub struct HypothesesMetadata {
    /// Metadata schema, [`SCHEMA`].
    pub schema: String,
    /// The method (`wta`).
    pub kind: String,
    /// Crop side, pixels.
    pub crop_px: usize,
    /// Metres per pixel.
    pub resolution_m_px: f64,
    /// Past positions in the input.
    pub history: usize,
    /// Predicted steps.
    pub horizon: usize,
    /// Hypotheses per step.
    pub hypotheses: usize,
    /// Input channel names, in order.
    pub channels: Vec<String>,
    /// Graph input name.
    pub input_name: String,
    /// Graph output name.
    pub output_name: String,
    /// Commit of the training code.
    #[serde(default)]
    pub git_commit: String,
}

/// Reads `<model>.json` and checks it against `[predictor]` (`horizon` steps needed).
pub fn read_metadata(
    onnx: &Path,
    cfg: &PredictorConfig,
    horizon: usize,
) -> Result<HypothesesMetadata> {
    let (path, meta): (_, HypothesesMetadata) = metadata::read(onnx)?;
    metadata::check_schema(&path, &meta.schema, SCHEMA)?;
    let mismatch = |field, found, expected| metadata::mismatch(&path, field, found, expected);
    if cfg.input != PredictorInput::Crop {
        return Err(mismatch(
            "crop_px",
            meta.crop_px.to_string(),
            "predictor.input = \"crop\" (the hypothesis network sees a crop)".into(),
        ));
    }
    let checks = [
        ("crop_px", meta.crop_px, cfg.crop_px, "predictor.crop_px"),
        ("history", meta.history, cfg.history, "predictor.history"),
    ];
    for (field, found, want, key) in checks {
        if found != want {
            return Err(mismatch(
                field,
                found.to_string(),
                format!("the configuration has {key} = {want}"),
            ));
        }
    }
    if (meta.resolution_m_px - cfg.resolution_m_px).abs() > 1e-9 {
        return Err(mismatch(
            "resolution_m_px",
            meta.resolution_m_px.to_string(),
            format!(
                "the configuration has predictor.resolution_m_px = {}",
                cfg.resolution_m_px
            ),
        ));
    }
    if meta.horizon < horizon {
        return Err(mismatch(
            "horizon",
            meta.horizon.to_string(),
            format!("the configuration's timing.horizon_steps needs at least {horizon} steps"),
        ));
    }
    if meta.hypotheses == 0 {
        return Err(mismatch(
            "hypotheses",
            "0".into(),
            "at least one hypothesis".into(),
        ));
    }
    if meta.channels.len() != meta.history + 1 {
        return Err(mismatch(
            "channels",
            format!("{:?}", meta.channels),
            format!("{} distance maps and the scene", meta.history),
        ));
    }
    Ok(meta)
}
