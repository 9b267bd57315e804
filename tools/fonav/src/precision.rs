//! `--precision`: which shipped predictor model a pipeline run starts.

use fonav_harness::PredictorKind;
use fonav_rt_config::{PredictorConfig, PredictorNetwork};
use std::path::PathBuf;

/// Which shipped model runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Precision {
    /// As `[predictor]` says (`network`, `quantized`): the distilled student by default, so a
    /// lockstep run equals `fonav eval`.
    Auto,
    /// The distilled student (fp32), where one is shipped for the map and loss.
    Student,
    /// The authors' network, the teacher, in fp32.
    #[value(alias = "fp32")]
    Full,
    /// The teacher's static int8 (QDQ) variant.
    Int8,
}

impl Precision {
    /// The shipped model this precision picks for `map`.
    pub(crate) fn model(
        self,
        predictor: PredictorKind,
        map: &str,
        cfg: &PredictorConfig,
    ) -> PathBuf {
        let pick = |network, quantized| PredictorConfig {
            network,
            quantized,
            ..cfg.clone()
        };
        let cfg = match self {
            Self::Auto => cfg.clone(),
            Self::Student => pick(PredictorNetwork::Student, false),
            Self::Full => pick(PredictorNetwork::Teacher, false),
            Self::Int8 => pick(PredictorNetwork::Teacher, true),
        };
        predictor.shipped_model(map, &cfg)
    }
}
