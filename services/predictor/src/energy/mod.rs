//! The paper's learned predictor: the energy-based U-Net, exported by `tools/train`, run in ONNX
//! Runtime (one batched call per tick for every person), its maps turned into probability maps
//! and seeded samples for CGF.
//!
//! Two halves so the pipeline can put shared memory between them: [`MapInference`] (tracks →
//! probability-map stack, in the predictor service) and [`MapSampler`] (stack → samples, in the
//! grouper service). [`EnergyPredictor`] joins them in-process.

pub mod inference;
pub mod maps;
pub mod model;
pub mod predictor;
pub mod runtime;
pub mod sampler;

pub use inference::MapInference;
pub use model::{Model, ModelMetadata, OutputKind};
pub use predictor::EnergyPredictor;
// The decoded stack lives in shared-types (the wire contract needs it); re-exported here
// because the network and sampling halves speak it.
pub use fonav_shared_types::{MapStack, PersonMaps};
pub use sampler::MapSampler;

/// The directory of the models shipped with fonav (`services/predictor/models`), or
/// `FONAV_MODEL_DIR` when set.
pub fn model_dir() -> std::path::PathBuf {
    std::env::var_os("FONAV_MODEL_DIR")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models"))
}
