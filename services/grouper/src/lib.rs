//! CGF: clustering and Gaussian fitting of predicted samples into weighted ellipses.
//!
//! [`Cgf`] implements the `Grouper` trait: it turns a `Prediction` (samples per person per
//! horizon step) into an `ObstacleForecast` (weighted ellipses per step) for the MPC. The pieces
//! it is built from are public for reuse and testing: [`Dbscan`] (grid-accelerated, reusable
//! buffers) and [`Moments`] (mean, population covariance, enlarged ellipse).
//!
//! ```
//! use fonav_grouper::Cgf;
//! use fonav_rt_config::Config;
//! use fonav_shared_types::{Grouper, ObstacleForecast, Prediction, Track};
//! use glam::DVec2;
//!
//! let cfg = Config::builder().build().unwrap();
//! let mut cgf = Cgf::new(&cfg.cgf, cfg.pedestrian.radius_m.get());
//! let tracks = [Track { id: 1, history: vec![DVec2::ZERO] }];
//! // One person, one step ahead, 20 samples around (1, 0).
//! let samples = (0..20).map(|i| DVec2::new(1.0 + 0.01 * i as f64, 0.0)).collect();
//! let prediction = Prediction { ids: vec![1], samples: vec![vec![samples]] };
//! let mut out = ObstacleForecast::default();
//! cgf.group(&tracks, &prediction, &mut out);
//! assert_eq!(out.slots.len(), 2); // now + one step
//! assert_eq!(out.slots[1].len(), 1);
//! assert_eq!(out.slots[1][0].weight, 1.0);
//! ```

#![deny(missing_docs)]

pub mod cgf;
pub mod dbscan;
pub mod fit;

pub use cgf::Cgf;
pub use dbscan::{Dbscan, NOISE};
pub use fit::Moments;
