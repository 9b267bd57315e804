//! The controllers and predictors an episode can run.

use fonav_rt_config::PredictorConfig;
use std::path::PathBuf;

/// Controllers of a robot.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum ControllerKind {
    /// Regulated Pure Pursuit, the paper's stop-and-wait baseline.
    Rpp,
    /// fonav's MPC (SCP on Clarabel) with CGF ellipses from the predictor.
    Mpc,
    /// The dynamic window approach (the paper's DWA-CVM baseline with `--predictor cvm`).
    Dwa,
    /// A timed elastic band (people at constant velocity, the map, kinodynamic limits) as the
    /// reference of fonav's MPC, which sees no people itself: the paper's TEB-MPC baseline.
    TebMpc,
}

impl ControllerKind {
    /// Name used in reports.
    pub fn name(self) -> &'static str {
        match self {
            Self::Rpp => "rpp",
            Self::Mpc => "mpc",
            Self::Dwa => "dwa",
            Self::TebMpc => "teb-mpc",
        }
    }
}

/// Motion predictors.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum PredictorKind {
    /// No prediction: controllers see the people's current positions only.
    None,
    /// Constant velocity (last displacement).
    Cvm,
    /// Noisy constant velocity: 20 samples with N(0, 10°) heading noise (the paper's nCVM).
    Ncvm,
    /// The energy-based U-Net trained with ENLL (PELU output): the paper's method.
    Enll,
    /// The U-Net trained with the NLL loss.
    Nll,
    /// The U-Net trained with the KLD loss.
    Kld,
    /// The U-Net trained with binary cross-entropy.
    Bce,
    /// MPC-WTA's multi-hypothesis network (20 hypotheses per step, evolving winner-takes-all).
    Wta,
    /// MPC-SGAN's Social-GAN-style generator (`predictor.sgan_samples` seeded futures per person).
    Sgan,
}

impl PredictorKind {
    /// Name used in reports.
    pub fn name(self) -> &'static str {
        match self {
            Self::None => "none",
            Self::Cvm => "cvm",
            Self::Ncvm => "ncvm",
            Self::Enll => "enll",
            Self::Nll => "nll",
            Self::Kld => "kld",
            Self::Bce => "bce",
            Self::Wta => "wta",
            Self::Sgan => "sgan",
        }
    }

    /// True for the U-Nets, which load an ONNX model.
    pub fn is_learned(self) -> bool {
        matches!(self, Self::Enll | Self::Nll | Self::Kld | Self::Bce)
    }

    /// The shipped model that `[predictor]` picks for `map` (see
    /// [`fonav_predictor::energy::shipped_model`]); `<map>-wta.onnx` and `<map>-sgan.onnx` for
    /// MPC-WTA and MPC-SGAN.
    pub fn shipped_model(self, map: &str, cfg: &PredictorConfig) -> PathBuf {
        let dir = fonav_predictor::energy::model_dir();
        match self {
            Self::Wta | Self::Sgan => dir.join(format!("{map}-{}.onnx", self.name())),
            _ => fonav_predictor::energy::shipped_model(&dir, map, self.name(), cfg),
        }
    }
}
