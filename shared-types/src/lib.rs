//! fonav's shared vocabulary: units, domain types (poses, tracks, ellipses, plans, commands,
//! decoded map stacks), the unicycle's kinematics, static-map geometry and its rasteriser,
//! reference-path helpers, and the `Predictor` / `Grouper` / `Controller` traits that join an
//! algorithm to a world. Every other crate builds on this one; it depends on nothing of fonav's.

#![deny(missing_docs)]

mod cpu_time;
pub mod domain;
pub mod geometry;
pub mod kinematics;
pub mod limits;
mod map_stack;
pub mod mission;
pub mod raster;
pub mod reference;
pub mod traits;
pub mod units;
pub mod watchdog;
pub mod wire;

pub use cpu_time::thread_cpu_ns;
pub use domain::{Command, Ellipse, ObstacleForecast, Plan, Pose, Prediction, Track};
pub use geometry::{MapSpec, Polygon, StaticMap};
pub use map_stack::{MapStack, PersonMaps};
pub use traits::{
    ControlOutput, Controller, Decision, Grouper, Intervention, MpcSolver, Observation, Outcome,
    Predictor, ReferenceSample, RobotTask,
};
