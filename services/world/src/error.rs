//! The world service's one error type.

use std::path::PathBuf;

/// What can stop the world service.
#[derive(Debug, thiserror::Error)]
pub enum WorldError {
    /// The iceoryx2 layer, the run directory (config, mission), a message or the latency
    /// recorder failed.
    #[error(transparent)]
    Ipc(#[from] fonav_ipc::Error),
    /// The scenario could not be loaded.
    #[error("--scenario {name}: {source}")]
    Scenario {
        /// The name or path given.
        name: String,
        /// Why it was refused.
        source: fonav_sim::SimError,
    },
    /// Bad input: a scenario that does not fit the mission, tracks that do not fit a message.
    #[error("{0}")]
    Usage(String),
    /// `records.jsonl` or `world.json` could not be opened or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// Lockstep: robots that had not answered a tick after 60 s (a peer is dead or stuck).
    #[error("timed out: no command for tick {tick} from robots {robots:?} within 60 s")]
    NoCommand {
        /// The tick waited on.
        tick: u64,
        /// The robots whose command was missing.
        robots: Vec<usize>,
    },
}

impl WorldError {
    /// The process exit code: 2 for bad input (arguments, config, mission, scenario), 1
    /// otherwise.
    pub fn exit_code(&self) -> i32 {
        match self {
            Self::Ipc(e) => e.exit_code(),
            Self::Scenario { .. } | Self::Usage(_) => 2,
            Self::Io { .. } | Self::NoCommand { .. } => 1,
        }
    }

    /// An [`WorldError::Io`] for `path`.
    pub(crate) fn io(path: &std::path::Path) -> impl FnOnce(std::io::Error) -> Self + '_ {
        move |source| Self::Io {
            path: path.to_path_buf(),
            source,
        }
    }
}
