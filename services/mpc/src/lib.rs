//! fonav's MPC: one per robot, following its reference path while avoiding static polygons, the
//! predicted ellipses and the other robots' plans. Sequential convex programming on Clarabel
//! (linearised RK4 unicycle, obstacles as half-planes around the previous iterate, soft terms
//! as slacks), under a hard per-tick deadline with counted fallbacks. Near people it can solve
//! one problem per [`Decision`] (go, pass right, pass left, yield; `mpc.decisions`) and lets
//! crossing walkers go first (`mpc.gap_acceptance`).
//!
//! The tick's solver is `mpc.solver`: SCP on Clarabel, or OpEn's PANOC in its penalty loop on
//! the same cost (the authors' solver).
//!
//! The crate's surface is [`Mpc`] (the `Controller`) built from [`MpcParams`], and the recorded
//! [`Instance`]s that benchmarks re-solve with either solver; the rest is exported for the
//! benchmarks: the roll-out and its Jacobians, the input clamp, the obstacle half-planes and the
//! prices of the hard constraints.

#![deny(missing_docs)]

mod constraints;
mod controller;
mod cost;
mod crossing;
mod decisions;
mod detour;
mod dynamics;
mod encounter;
#[cfg(test)]
mod fixtures;
mod instance;
mod lane;
mod neighbours;
mod obstacles;
mod panoc;
mod params;
mod parked;
mod passing;
mod problem;
mod qp;
mod reference;
mod scp;
mod slots;
mod stall;
mod sweep;
mod turn;

pub use constraints::fleet_at;
pub use controller::{InstanceSolution, Mpc};
pub use cost::{CONTACT_GAP_M, CONTACT_PRICE, HARD_PRICE, STATIC_PRICE};
pub use decisions::Decision;
pub use dynamics::{jacobians, rollout};
pub use instance::{Instance, Recorder};
pub use lane::LaneParams;
pub use neighbours::{Lean, Neighbours, Walker};
pub use obstacles::{HalfPlane, ellipse as ellipse_half_plane, polygon as polygon_half_plane};
pub use panoc::{PanocExit, PanocSettings, PanocSolution};
pub use params::MpcParams;
pub use reference::LocalReference;
pub use scp::clamp_inputs;
pub use turn::TurnParams;
