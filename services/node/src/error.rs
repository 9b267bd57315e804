//! The crate's one error type.

/// What can stop an on-robot service shell.
#[derive(Debug, thiserror::Error)]
pub enum NodeError {
    /// The iceoryx2 layer, the run directory or a message failed.
    #[error(transparent)]
    Ipc(#[from] fonav_ipc::Error),
    /// The predictor could not start.
    #[error("predictor: {0}")]
    Predictor(#[from] fonav_predictor::Error),
    /// Bad arguments or a model that does not fit the pipeline.
    #[error("{0}")]
    Usage(String),
}

impl NodeError {
    /// The process exit code: 2 for bad input (arguments, config, mission, model), 1 otherwise.
    pub fn exit_code(&self) -> i32 {
        match self {
            Self::Ipc(e) => e.exit_code(),
            Self::Predictor(e) if e.is_bad_input() => 2,
            Self::Predictor(_) => 1,
            Self::Usage(_) => 2,
        }
    }
}

impl From<fonav_latency::LatencyError> for NodeError {
    fn from(e: fonav_latency::LatencyError) -> Self {
        Self::Ipc(e.into())
    }
}

impl From<fonav_shared_types::wire::WireError> for NodeError {
    fn from(e: fonav_shared_types::wire::WireError) -> Self {
        Self::Ipc(e.into())
    }
}

/// An iceoryx2 failure while doing `what`, as a [`NodeError`].
pub(crate) fn ipc(what: &str, e: &dyn std::fmt::Display) -> NodeError {
    fonav_ipc::ipc(what, e).into()
}

/// Results of this crate.
pub type Result<T, E = NodeError> = std::result::Result<T, E>;
