//! Baseline controllers behind the `Controller` trait, for comparison with the MPC, and the
//! timed elastic band that is the reference of the TEB-MPC baseline.

#![deny(missing_docs)]

pub mod dwa;
pub mod rpp;
pub mod teb;

pub use dwa::{Dwa, DwaParams};
pub use rpp::{Rpp, RppParams};
pub use teb::{Band, Person, Teb, TebInput, TebParams};
