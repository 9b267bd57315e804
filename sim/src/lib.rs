//! fonav's simulator: maps and route graphs, reference paths, pedestrians (noisy path follower
//! and modified social force), RK4 unicycle robots, scenarios, the episode loop with the paper's
//! collision/completion rules, the Table I metrics, scene rasterisation and training datasets.
//!
//! It knows algorithms only through the `Predictor`, `Grouper` and `Controller` traits of
//! `fonav-shared-types`; the harness in `tools/` wires it to the services.

#![deny(missing_docs)]

pub mod dataset;
pub mod episode;
pub mod error;
pub mod map;
pub mod metrics;
pub mod pedestrian;
/// The scene rasteriser lives in `fonav-shared-types` so the predictor can use it without the
/// simulator; re-exported here where the simulator's users look for it.
pub use fonav_shared_types::raster;

pub mod robot;
pub mod scenario;
pub mod suite;
pub mod world;

pub use episode::{
    Agents, Episode, EpisodeRecord, EpisodeTiming, Frame, Stepper, current_positions_only,
    run_episode, run_seed,
};
pub use error::SimError;
pub use map::{Graph, Map, MapFile};
pub use scenario::Scenario;
pub use world::{Collision, EndReason, World};
