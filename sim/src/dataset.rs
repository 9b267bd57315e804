//! Training datasets for the motion predictor: the authors' simulated pedestrian datasets
//! (AUTHORS_IMPLEMENTATION.md §6.6) regenerated from a seed, cut into the paper's 5-past /
//! 20-future samples and written in fonav's CSV format (world metres).
//!
//! The authors' `all_data.csv` files are missing (§11 J), so fonav regenerates them with the
//! generators' rules from \[MSC\] (`warehouse_object.py`, `zospital_object.py`, `sid_object_v2.py`,
//! `utils_data.py`). Unlike the authors', every random draw here comes from the seed.

mod continuations;
mod generate;
mod rules;
mod samples;
mod spec;
mod write;

pub use continuations::{ContinuationCase, crossroad_continuations};
pub use generate::{SAFETY_CAP_STEPS, generate};
pub use samples::{FUTURE, PAST, Sample, samples};
pub use spec::{DatasetSpec, Scene, TS, Trajectory};
pub use write::{DatasetSummary, write_dataset};

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// The generator for one independent random stream of `seed`.
///
/// Each trajectory (and each trajectory's subsampling) gets its own ChaCha stream, so truncating
/// or reordering the plan never changes the trajectories that remain.
fn stream_rng(seed: u64, stream: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(stream);
    rng
}
