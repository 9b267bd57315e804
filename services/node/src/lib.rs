//! fonav's on-robot service shells. The algorithms live in `fonav-predictor`, `fonav-grouper`
//! and `fonav-mpc` with no IPC in them, the iceoryx2 layer in `fonav-ipc`; this crate binds them:
//! [`predictor`], [`grouper`], [`mpc`]: one service loop each.
//!
//! The world (which carries the simulator) is `fonav-world`; the supervisor that launches all of
//! them is `fonav-supervisor`.

#![deny(missing_docs)]

mod error;
pub mod grouper;
pub mod mpc;
pub mod predictor;

pub use error::{NodeError, Result};
pub use fonav_ipc::{NodeArgs, init_logging};
