//! The predictor crate's errors: everything that can go wrong loading or running a model.

use std::path::PathBuf;

/// Why a learned predictor could not start or run.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The ONNX Runtime shared library was not found.
    #[error(
        "ONNX Runtime library not found (looked for {looked_in}); run `bash tools/python-env.sh` \
         or set ORT_DYLIB_PATH to libonnxruntime.so"
    )]
    RuntimeMissing {
        /// Where it was looked for.
        looked_in: String,
    },
    /// The ONNX Runtime library could not be found, loaded or initialised.
    #[error("ONNX Runtime: {0}")]
    Runtime(String),
    /// A model file or its metadata could not be read.
    #[error("{path}: {message}")]
    Read {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// The model's metadata contradicts the configuration or the model itself.
    #[error("{path}: `{field}` is {found}, but {expected}")]
    Mismatch {
        /// The metadata file (or the model, for graph shapes).
        path: PathBuf,
        /// The offending field.
        field: &'static str,
        /// Its value.
        found: String,
        /// What was expected instead.
        expected: String,
    },
    /// ONNX Runtime failed while running a loaded model.
    #[error("inference failed: {0}")]
    Inference(String),
}

impl Error {
    /// True for errors in what was given (a missing, unreadable or mismatched model) rather than
    /// in running it: callers map these to "bad input" exit codes.
    pub fn is_bad_input(&self) -> bool {
        !matches!(self, Self::Inference(_) | Self::Runtime(_))
    }
}

/// The crate's result type.
pub type Result<T> = std::result::Result<T, Error>;
