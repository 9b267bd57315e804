//! fonav's iceoryx2 layer, shared by every process and free of algorithms (so the world and the
//! supervisor link neither ONNX Runtime nor Clarabel):
//! - [`ports`]: every topic's service with its QoS, opened the same way by everyone;
//! - [`NodeContext`]: arguments, run directory, shutdown flag, pinning, heartbeats;
//! - [`waitset`], [`wait_once`], [`drain`], [`attach`]: the wait loop;
//! - [`wait_for_peers`]: the start barrier of whoever publishes tick 0;
//! - [`BaseLatency`]: the stages of the world or a bridge in its place;
//! - [`ByTick`]: pairs inputs of the same tick that arrive on different topics.

#![deny(missing_docs)]

mod base_latency;
mod by_tick;
mod context;
mod error;
pub mod ports;
mod ready;

pub use base_latency::BaseLatency;
pub use by_tick::ByTick;
pub use context::{
    NodeArgs, NodeContext, attach, drain, kind_name, read_tracks, wait_once, waitset,
};
pub use error::{Error, Result, ipc};
pub use ports::Ipc;
pub use ready::wait_for_peers;

/// Logging for a service process: stderr, `RUST_LOG` (default `warn`), and iceoryx2's own log
/// quietened to errors.
pub fn init_logging() {
    let _ = tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env()
                .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("warn")),
        )
        .with_writer(std::io::stderr)
        .try_init();
    iceoryx2::prelude::set_log_level(iceoryx2::prelude::LogLevel::Error);
}
