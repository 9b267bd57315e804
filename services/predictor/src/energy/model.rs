//! A trained model on disk: `<name>.onnx` plus `<name>.json`, the metadata written by
//! `tools/train` (fonav_train/export.py). The metadata is checked against the configuration and
//! the graph before the first tick, so a wrong model is a start-up error, never a bad map.

use super::runtime;
use crate::error::{Error, Result};
use crate::metadata;
use fonav_rt_config::{PredictorConfig, PredictorInput};
use ort::session::Session;
use ort::session::builder::GraphOptimizationLevel;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// The metadata schema this build reads.
pub const SCHEMA: &str = "fonav-predictor-model/1";

/// How a model's output turns into probability maps (reference §6.3), fixed by its training
/// loss and output layer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OutputKind {
    /// PELU output E' > 0 trained with ENLL: P ∝ E' above a fraction of its maximum.
    Pelu,
    /// Raw logits trained with BCE: P ∝ σ(E).
    Logits,
    /// Raw energy trained with KLD: P ∝ exp(−E).
    Energy,
    /// Raw energy trained with NLL: P ∝ exp(−E / (0.1·|min E|)).
    ScaledEnergy,
}

impl OutputKind {
    fn from_training(loss: &str, layer: &str) -> Option<Self> {
        match (loss, layer) {
            ("enll", "pelu") => Some(Self::Pelu),
            ("bce", "none") => Some(Self::Logits),
            ("kld", "none") => Some(Self::Energy),
            ("nll", "none") => Some(Self::ScaledEnergy),
            _ => None,
        }
    }
}

/// What `tools/train` records about a model (the fields fonav checks; the rest is provenance).
#[derive(Debug, Clone, Deserialize)]
pub struct ModelMetadata {
    /// Metadata schema, [`SCHEMA`].
    pub schema: String,
    /// Crop side, pixels.
    pub crop_px: usize,
    /// Metres per pixel.
    pub resolution_m_px: f64,
    /// Past positions in the input.
    pub history: usize,
    /// Predicted steps (output maps).
    pub horizon: usize,
    /// Input channel names, in order.
    pub channels: Vec<String>,
    /// Graph input name.
    pub input_name: String,
    /// Graph output name.
    pub output_name: String,
    /// Training loss: enll, nll, kld or bce.
    pub loss: String,
    /// Output layer: pelu or none.
    pub output_layer: String,
    /// Commit of the training code.
    #[serde(default)]
    pub git_commit: String,
}

/// A loaded, validated model with its ONNX Runtime session.
pub struct Model {
    /// The `.onnx` file.
    pub path: PathBuf,
    /// Its metadata.
    pub meta: ModelMetadata,
    /// How its output becomes probability maps.
    pub kind: OutputKind,
    pub(crate) session: Session,
}

impl std::fmt::Debug for Model {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Model")
            .field("path", &self.path)
            .field("kind", &self.kind)
            .finish_non_exhaustive()
    }
}

/// Reads and checks `<model>.json` against the configuration (`horizon` maps needed).
pub fn read_metadata(onnx: &Path, cfg: &PredictorConfig, horizon: usize) -> Result<ModelMetadata> {
    let (path, meta): (_, ModelMetadata) = metadata::read(onnx)?;
    metadata::check_schema(&path, &meta.schema, SCHEMA)?;
    let mismatch = |field, found, expected| metadata::mismatch(&path, field, found, expected);
    if cfg.input != PredictorInput::Crop {
        return Err(mismatch(
            "crop_px",
            meta.crop_px.to_string(),
            "predictor.input = \"full-map\" needs a full-map model".into(),
        ));
    }
    if meta.crop_px != cfg.crop_px {
        return Err(mismatch(
            "crop_px",
            meta.crop_px.to_string(),
            format!("the configuration has predictor.crop_px = {}", cfg.crop_px),
        ));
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
            format!("the configuration's timing.horizon_steps needs at least {horizon} maps"),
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

/// Opens `onnx` in ONNX Runtime with fonav's session options; threads and spinning come from
/// `[predictor]`. Every learned predictor's session is made here.
pub(crate) fn open_session(onnx: &Path, cfg: &PredictorConfig) -> Result<Session> {
    if !onnx.is_file() {
        return Err(Error::Read {
            path: onnx.to_path_buf(),
            message: "model file not found".into(),
        });
    }
    let env = runtime::environment()?;
    let read_err = |e: ort::Error| Error::Read {
        path: onnx.to_path_buf(),
        message: format!("ONNX Runtime cannot load the model: {e}"),
    };
    // ORT_ENABLE_ALL (NCHWc layout) is 1.3–1.7× faster here than level 2; spinning threads
    // steal the MPC's core (ARCHITECTURE, "How to make the predictor fast here").
    let option = |e: ort::Error<ort::session::builder::SessionBuilder>| read_err(e.into());
    Session::builder(env)
        .map_err(read_err)?
        .with_optimization_level(GraphOptimizationLevel::All)
        .map_err(option)?
        .with_intra_threads(cfg.intra_threads)
        .map_err(option)?
        .with_intra_op_spinning(cfg.spinning)
        .map_err(option)?
        .with_inter_threads(1)
        .map_err(option)?
        .commit_from_file(onnx)
        .map_err(read_err)
}

impl Model {
    /// Loads `onnx` (and its metadata), checking both against the configuration and the graph's
    /// declared shapes. Threads and spinning come from `[predictor]`.
    pub fn load(onnx: &Path, cfg: &PredictorConfig, horizon: usize) -> Result<Self> {
        let meta = read_metadata(onnx, cfg, horizon)?;
        let kind = OutputKind::from_training(&meta.loss, &meta.output_layer).ok_or_else(|| {
            Error::Mismatch {
                path: onnx.with_extension("json"),
                field: "loss",
                found: format!("{} with output layer {}", meta.loss, meta.output_layer),
                expected: "enll+pelu, bce+none, kld+none or nll+none".into(),
            }
        })?;
        if !onnx.is_file() {
            return Err(Error::Read {
                path: onnx.to_path_buf(),
                message: "model file not found".into(),
            });
        }
        let session = open_session(onnx, cfg)?;
        let model = Self {
            path: onnx.to_path_buf(),
            meta,
            kind,
            session,
        };
        model.check_graph()?;
        Ok(model)
    }

    /// The graph must take `[batch, history + 1, crop, crop]` and give `[batch, horizon, crop,
    /// crop]` under the names the metadata gives.
    fn check_graph(&self) -> Result<()> {
        let m = &self.meta;
        let c = m.crop_px as i64;
        let expect = [
            (
                self.session.inputs(),
                &m.input_name,
                [-1, (m.history + 1) as i64, c, c],
            ),
            (
                self.session.outputs(),
                &m.output_name,
                [-1, m.horizon as i64, c, c],
            ),
        ];
        for (outlets, name, dims) in expect {
            let shape = outlets
                .iter()
                .find(|o| o.name() == name.as_str())
                .and_then(|o| o.dtype().tensor_shape().map(|s| s.to_vec()));
            let ok = shape
                .as_ref()
                .is_some_and(|s| s.len() == 4 && s[1..] == dims[1..] && (s[0] == -1 || s[0] > 0));
            if !ok {
                return Err(Error::Mismatch {
                    path: self.path.clone(),
                    field: "graph",
                    found: format!("`{name}` with shape {shape:?}"),
                    expected: format!("a float tensor `{name}` of shape {dims:?} (-1: batch)"),
                });
            }
        }
        Ok(())
    }
}
