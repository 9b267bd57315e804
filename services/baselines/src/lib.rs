//! Baseline controllers behind the `Controller` trait, for comparison with the MPC.

pub mod rpp;

pub use rpp::{Rpp, RppParams};
