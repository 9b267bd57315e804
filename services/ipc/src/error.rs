//! The crate's one error type.

use fonav_shared_types::wire::WireError;

/// What can stop a service process in its iceoryx2 layer.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// An iceoryx2 call failed.
    #[error("iceoryx2: {what}: {message}")]
    Ipc {
        /// What was being done.
        what: String,
        /// iceoryx2's message.
        message: String,
    },
    /// The configuration in the run directory is unusable.
    #[error("config: {0}")]
    Config(#[from] fonav_rt_config::Error),
    /// The mission file is unusable.
    #[error("mission: {0}")]
    Mission(#[from] fonav_shared_types::mission::MissionError),
    /// A message could not be built.
    #[error("wire: {0}")]
    Wire(#[from] WireError),
    /// The latency recorder could not start.
    #[error("latency: {0}")]
    Latency(#[from] fonav_latency::LatencyError),
    /// Bad arguments.
    #[error("{0}")]
    Usage(String),
    /// A peer did not show up in time.
    #[error("timed out: {0}")]
    Timeout(String),
}

impl Error {
    /// The process exit code: 2 for bad input (arguments, config, mission), 1 otherwise.
    pub fn exit_code(&self) -> i32 {
        match self {
            Self::Config(_) | Self::Mission(_) | Self::Usage(_) => 2,
            _ => 1,
        }
    }
}

/// An [`Error::Ipc`] for a failed iceoryx2 call while doing `what`.
pub fn ipc(what: &str, e: &dyn std::fmt::Display) -> Error {
    Error::Ipc {
        what: what.into(),
        message: e.to_string(),
    }
}

/// Results of this crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;
