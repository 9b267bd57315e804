//! The evaluation harness: wires the simulator and the services together. It builds the
//! configuration of a scenario ([`ConfigLayers`]) and the algorithms of one episode
//! ([`AgentSpec`]: a controller on every robot, a predictor and, with predictions, the CGF
//! grouper). The `fonav` command line, the cross-crate tests and the benchmarks all run episodes
//! through it, so they run the same thing. (The simulator never depends on a service; this crate
//! is where the two meet.)
//!
//! ```
//! use fonav_harness::{AgentSpec, ConfigLayers, ControllerKind, PredictorKind};
//! use fonav_sim::{Scenario, run_seed};
//!
//! let scenario = Scenario::load("s1").unwrap();
//! let config = ConfigLayers::default().build(Some(&scenario)).unwrap();
//! assert!(!config.mpc.static_constraints); // s1 was published with preset ral2025-table1
//! let spec = AgentSpec::new(ControllerKind::Rpp, PredictorKind::None);
//! let agents = spec.build(&scenario, &config, run_seed(1, 0)).unwrap();
//! assert_eq!(agents.controllers.len(), scenario.file.robots.len());
//! ```
//!
//! The `clap` feature derives the command-line parsers (`ValueEnum` on the kinds, `Args` on
//! [`ConfigLayers`]); the `fonts` feature adds [`fonts`], the pictures' embedded typeface.

#![deny(missing_docs)]

mod agents;
mod config;
mod error;
#[cfg(feature = "fonts")]
pub mod fonts;
mod kinds;
pub mod teb_mpc;

pub use agents::AgentSpec;
pub use config::{ConfigLayers, preset_name};
pub use error::Error;
pub use kinds::{ControllerKind, PredictorKind};
pub use teb_mpc::TebMpc;
