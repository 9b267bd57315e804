//! Motion predictors behind the `Predictor` trait: the constant-velocity baseline now; nCVM and
//! the energy-based U-Net (ONNX Runtime) come with later issues.

pub mod cvm;
pub mod ncvm;
pub mod none;

pub use cvm::ConstantVelocity;
pub use ncvm::NoisyConstantVelocity;
pub use none::NoPrediction;
