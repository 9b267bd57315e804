//! fonav's MPC: one per robot, following its reference path while avoiding static polygons, the
//! predicted ellipses and the other robots' plans. Sequential convex programming on Clarabel
//! (linearised RK4 unicycle, obstacles as half-planes around the previous iterate, soft terms
//! as slacks), under a hard per-tick deadline with counted fallbacks.

pub mod controller;
pub mod detour;
pub mod dynamics;
#[cfg(test)]
mod fixtures;
pub mod instance;
pub mod lane;
pub mod neighbours;
pub mod obstacles;
pub mod params;
pub mod parked;
pub mod problem;
pub mod qp;
pub mod reference;
pub mod scp;

pub use controller::{InstanceSolution, Mpc};
pub use instance::{Instance, Recorder};
pub use params::MpcParams;
