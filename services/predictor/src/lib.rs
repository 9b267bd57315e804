//! Motion predictors behind the `Predictor` trait: constant velocity (CVM) and its noisy
//! sampling variant (nCVM); the energy-based U-Net (ONNX Runtime) comes with a later issue.

pub mod cvm;
pub mod input;
pub mod ncvm;
pub mod none;

pub use cvm::ConstantVelocity;
pub use input::InputSpec;
pub use ncvm::NoisyConstantVelocity;
pub use none::NoPrediction;
