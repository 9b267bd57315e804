//! fonav's iceoryx2 shells. The algorithms live in `fonav-predictor`, `fonav-grouper` and
//! `fonav-mpc` with no IPC in them; this crate binds them to shared memory:
//! - [`ports`]: every topic's service with its QoS, opened the same way by everyone;
//! - [`context`]: arguments, run directory, shutdown flag, heartbeats and the wait loop;
//! - [`predictor`], [`grouper`], [`mpc`]: one service loop each.
//!
//! The world (which carries the simulator) is `fonav-world`; the supervisor that launches all of
//! them is `fonav-supervisor`.

#![warn(missing_docs)]

pub mod by_tick;
pub mod context;
pub mod error;
pub mod grouper;
pub mod mpc;
pub mod ports;
pub mod predictor;

pub use context::{NodeArgs, NodeContext};
pub use error::{NodeError, Result};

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
