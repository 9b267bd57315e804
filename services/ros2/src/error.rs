//! The bridge's one error type.

use std::path::PathBuf;

/// What can stop the ROS 2 bridge.
#[derive(Debug, thiserror::Error)]
pub enum Ros2Error {
    /// The iceoryx2 layer, the run directory (config, mission) or the latency recorder failed.
    #[error(transparent)]
    Ipc(#[from] fonav_ipc::Error),
    /// DDS: joining the domain, a topic name, a publisher or a subscription.
    #[error("ROS 2 (DDS): {0}")]
    Dds(String),
    /// Bad input: a mission that does not fit the bridge, tracks that do not fit a message.
    #[error("{0}")]
    Usage(String),
    /// `ros2.json` could not be written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
}

impl Ros2Error {
    /// The process exit code: 2 for bad input (arguments, config, mission), 1 otherwise.
    pub fn exit_code(&self) -> i32 {
        match self {
            Self::Ipc(e) => e.exit_code(),
            Self::Usage(_) => 2,
            Self::Dds(_) | Self::Io { .. } => 1,
        }
    }
}
