//! An SGAN generator on disk: `<name>.onnx` plus `<name>.json` written by `tools/train`
//! (`fonav_train/train_sgan.py`), checked against the configuration before the first tick.

use crate::error::Result;
use crate::metadata;
use fonav_rt_config::PredictorConfig;
use serde::Deserialize;
use std::path::Path;

/// The metadata schema this build reads.
pub const SCHEMA: &str = "fonav-sgan-model/1";

/// What `tools/train` records about a generator (the fields fonav checks).
#[derive(Debug, Clone, Deserialize)]
pub struct SganMetadata {
    /// Metadata schema, [`SCHEMA`].
    pub schema: String,
    /// Past positions the encoder reads (it sees the `history − 1` displacements).
    pub history: usize,
    /// Predicted steps.
    pub horizon: usize,
    /// Seconds per step the generator was trained at.
    pub tick_s: f64,
    /// Noise values per sample.
    pub noise_dim: usize,
    /// Graph inputs: displacements, then noise.
    pub input_names: Vec<String>,
    /// Graph output name.
    pub output_name: String,
    /// Commit of the training code.
    #[serde(default)]
    pub git_commit: String,
}

/// Reads `<model>.json` and checks it against `[predictor]`, `horizon` steps of `tick_s`.
pub fn read_metadata(
    onnx: &Path,
    cfg: &PredictorConfig,
    horizon: usize,
    tick_s: f64,
) -> Result<SganMetadata> {
    let (path, meta): (_, SganMetadata) = metadata::read(onnx)?;
    metadata::check_schema(&path, &meta.schema, SCHEMA)?;
    let mismatch = |field, found, expected| metadata::mismatch(&path, field, found, expected);
    if meta.history != cfg.history {
        return Err(mismatch(
            "history",
            meta.history.to_string(),
            format!("the configuration has predictor.history = {}", cfg.history),
        ));
    }
    if meta.horizon < horizon {
        return Err(mismatch(
            "horizon",
            meta.horizon.to_string(),
            format!("the configuration's timing.horizon_steps needs at least {horizon} steps"),
        ));
    }
    if (meta.tick_s - tick_s).abs() > 1e-9 {
        return Err(mismatch(
            "tick_s",
            meta.tick_s.to_string(),
            format!("the configuration ticks every {tick_s} s"),
        ));
    }
    if meta.noise_dim == 0 || meta.input_names.len() != 2 {
        return Err(mismatch(
            "input_names",
            format!("{:?} with noise_dim {}", meta.input_names, meta.noise_dim),
            "two inputs (displacements, noise) and noise_dim ≥ 1".into(),
        ));
    }
    Ok(meta)
}
