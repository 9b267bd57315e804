//! Errors at the binary's edge, each with its exit code.

/// Why a `fonav` command failed. Exit codes: 2 for bad input (usage, configuration, scenario,
/// map), 1 for failures while running (I/O and the like).
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// Bad command-line usage.
    #[error("usage: {0}")]
    Usage(String),
    /// Bad configuration.
    #[error(transparent)]
    Config(#[from] fonav_rt_config::Error),
    /// Bad scenario or map.
    #[error("scenario error: {0}")]
    Sim(#[from] fonav_sim::SimError),
    /// The learned predictor could not start.
    #[error("predictor: {0}")]
    Predictor(#[from] fonav_predictor::Error),
    /// An on-robot pipeline service failed.
    #[error("{0}")]
    Node(#[from] fonav_node::NodeError),
    /// The iceoryx2 layer failed.
    #[error("{0}")]
    Ipc(#[from] fonav_ipc::Error),
    /// The world service failed.
    #[error("{0}")]
    World(#[from] fonav_world::WorldError),
    /// The ROS 2 bridge failed.
    #[error("{0}")]
    Ros2(#[from] fonav_ros2::Ros2Error),
    /// A link between hosts failed.
    #[error("link: {0}")]
    Link(#[from] fonav_link::LinkError),
    /// A file could not be written or read.
    #[error("{context}: {source}")]
    Io {
        /// What was being done.
        context: String,
        /// The OS error.
        source: std::io::Error,
    },
    /// A recording (`--record`) could not be written.
    #[error("recording {0}")]
    Record(#[from] crate::record::RecordError),
    /// Anything else that went wrong while running.
    #[error("{0}")]
    Run(String),
}

impl From<fonav_harness::Error> for CliError {
    /// Each harness error as the command line's own kind, so messages and exit codes stay put.
    fn from(e: fonav_harness::Error) -> Self {
        match e {
            fonav_harness::Error::Config(e) => Self::Config(e),
            fonav_harness::Error::Predictor(e) => Self::Predictor(e),
            e @ (fonav_harness::Error::BadSet(_) | fonav_harness::Error::RecorderNeedsMpc(_)) => {
                Self::Usage(e.to_string())
            }
        }
    }
}

impl CliError {
    /// The process exit code for this error.
    pub fn exit_code(&self) -> i32 {
        match self {
            Self::Usage(_) | Self::Config(_) | Self::Sim(_) => 2,
            Self::Predictor(e) if e.is_bad_input() => 2,
            Self::Predictor(_) => 1,
            Self::Node(e) => e.exit_code(),
            Self::Ipc(e) => e.exit_code(),
            Self::World(e) => e.exit_code(),
            Self::Ros2(e) => e.exit_code(),
            Self::Link(e) => e.exit_code(),
            Self::Io { .. } | Self::Record(_) | Self::Run(_) => 1,
        }
    }

    /// Wraps an I/O error with what was being done.
    pub fn io(context: impl Into<String>) -> impl FnOnce(std::io::Error) -> Self {
        let context = context.into();
        move |source| Self::Io { context, source }
    }
}
