//! fonav's passive-safety filter: the last decision on the robot before its base. A command
//! passes if, applied for one tick and followed by braking at the robot's limits, the robot
//! stops before it could close on anyone's reachable set or touch a wall; otherwise the
//! admissible command nearest to it that does is sent (see the crate README for the model).
//!
//! [`SafetyFilter`] is the algorithm, [`Guarded`] wraps any `Controller` with it.

#![deny(missing_docs)]

mod bodies;
mod filter;
mod guarded;
mod params;
mod path;

pub use bodies::Body;
pub use filter::{Assessment, SafetyFilter};
pub use guarded::Guarded;
pub use params::SafetyParams;
pub use path::{BrakingPath, Sample, Steer};
