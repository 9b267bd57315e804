//! Baseline controllers behind the `Controller` trait, for comparison with the MPC.

#![deny(missing_docs)]

pub mod dwa;
pub mod rpp;

pub use dwa::{Dwa, DwaParams};
pub use rpp::{Rpp, RppParams};
