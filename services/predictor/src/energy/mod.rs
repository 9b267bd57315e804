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

use std::path::{Path, PathBuf};

/// The model in `dir` (usually [`model_dir`]) that `[predictor]` picks for `map` and `loss`
/// (e.g. `"enll"`): the teacher's int8 variant when `quantized`; else
/// `<map>-<loss>-student.onnx` for the student where one is shipped (ENLL only), and the teacher
/// `<map>-<loss>.onnx` otherwise.
pub fn shipped_model(
    dir: &Path,
    map: &str,
    loss: &str,
    cfg: &fonav_rt_config::PredictorConfig,
) -> PathBuf {
    let named = |suffix: &str| dir.join(format!("{map}-{loss}{suffix}.onnx"));
    if cfg.quantized {
        return named("-int8");
    }
    match cfg.network {
        fonav_rt_config::PredictorNetwork::Student => {
            let student = named("-student");
            if student.is_file() {
                student
            } else {
                named("")
            }
        }
        fonav_rt_config::PredictorNetwork::Teacher => named(""),
    }
}

/// The directory of the models shipped with fonav (`services/predictor/models`), or
/// `FONAV_MODEL_DIR` when set.
pub fn model_dir() -> PathBuf {
    std::env::var_os("FONAV_MODEL_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("models"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use fonav_rt_config::Config;

    #[test]
    fn the_student_is_picked_where_shipped_and_the_teacher_elsewhere() {
        let dir = std::env::temp_dir().join(format!("fonav-shipped-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("warehouse-enll-student.onnx"), b"").unwrap();
        let cfg = |sets: &[(&str, &str)]| {
            sets.iter()
                .fold(Config::builder(), |b, (k, v)| b.set(k, v))
                .build()
                .unwrap()
                .predictor
        };
        let pick = |map, loss, sets: &[(&str, &str)]| {
            let p = shipped_model(&dir, map, loss, &cfg(sets));
            p.file_name().unwrap().to_string_lossy().into_owned()
        };
        assert_eq!(
            pick("warehouse", "enll", &[]),
            "warehouse-enll-student.onnx"
        );
        // No student of this map or loss: the teacher.
        assert_eq!(pick("hospital", "enll", &[]), "hospital-enll.onnx");
        assert_eq!(pick("warehouse", "nll", &[]), "warehouse-nll.onnx");
        let teacher = [("predictor.network", "teacher")];
        assert_eq!(pick("warehouse", "enll", &teacher), "warehouse-enll.onnx");
        let int8 = [("predictor.quantized", "true")];
        assert_eq!(pick("warehouse", "enll", &int8), "warehouse-enll-int8.onnx");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
