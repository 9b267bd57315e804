//! Motion predictors behind the `Predictor` trait: constant velocity (CVM), its noisy sampling
//! variant (nCVM), the paper's energy-based U-Net run in ONNX Runtime ([`energy`]), and MPC-WTA's
//! multi-hypothesis network ([`wta`]) and MPC-SGAN's generator ([`sgan`]).

#![deny(missing_docs)]

pub mod batch;
pub mod cvm;
pub mod energy;
pub mod error;
pub mod input;
mod metadata;
pub mod ncvm;
pub mod none;
pub mod sgan;
pub mod wta;

pub use cvm::ConstantVelocity;
pub use energy::EnergyPredictor;
pub use error::{Error, Result};
pub use input::InputSpec;
pub use ncvm::NoisyConstantVelocity;
pub use none::NoPrediction;
pub use sgan::SganPredictor;
pub use wta::WtaPredictor;
