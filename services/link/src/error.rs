//! The crate's one error type.

/// What can stop a link.
#[derive(Debug, thiserror::Error)]
pub enum LinkError {
    /// The iceoryx2 side failed.
    #[error(transparent)]
    Ipc(#[from] fonav_ipc::Error),
    /// Zenoh failed (opening the session, declaring a key, sending).
    #[error("zenoh: {what}: {message}")]
    Zenoh {
        /// What was being done.
        what: String,
        /// Zenoh's message.
        message: String,
    },
    /// Bad arguments (`--host`, `--robot-hosts`, faults).
    #[error("{0}")]
    Usage(String),
}

impl LinkError {
    /// The process exit code: 2 for bad input, 1 otherwise.
    pub fn exit_code(&self) -> i32 {
        match self {
            Self::Usage(_) => 2,
            Self::Ipc(e) => e.exit_code(),
            Self::Zenoh { .. } => 1,
        }
    }
}

/// A [`LinkError::Zenoh`] for a failed Zenoh call while doing `what`.
pub(crate) fn zenoh(what: &str, e: &dyn std::fmt::Display) -> LinkError {
    LinkError::Zenoh {
        what: what.into(),
        message: e.to_string(),
    }
}

/// Results of this crate.
pub type Result<T, E = LinkError> = std::result::Result<T, E>;
