//! `fonav dataset`: simulated pedestrian trajectories and the paper's sample table for training.

use crate::error::CliError;
use fonav_sim::dataset::{self, DatasetSpec, Scene};
use std::path::PathBuf;

/// Arguments of `fonav dataset`.
#[derive(Debug, Clone, clap::Args)]
pub struct DatasetArgs {
    /// Scene: warehouse (580 trajectories), hospital (660) or crossroad (300).
    #[arg(long, default_value = "warehouse")]
    pub scene: Scene,
    /// Seed of every random draw.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Output directory (trajectories/*.csv, samples.csv, dataset.json).
    #[arg(long)]
    pub out: PathBuf,
    /// Only the first N trajectories of the paper's plan (for quick runs).
    #[arg(long)]
    pub trajectories: Option<usize>,
    /// Probability of keeping each window as a sample (the authors keep half).
    #[arg(long, default_value_t = 0.5)]
    pub keep: f64,
}

/// Generates and writes the dataset.
pub fn run(args: &DatasetArgs) -> Result<(), CliError> {
    let spec = DatasetSpec {
        trajectories: args.trajectories,
        keep_probability: args.keep,
        ..DatasetSpec::paper(args.scene, args.seed)
    };
    let trajs = dataset::generate(&spec)?;
    let samples = dataset::samples(&trajs, spec.keep_probability, spec.seed);
    let summary = dataset::write_dataset(&args.out, &spec, &trajs, &samples).map_err(
        CliError::io(format!("writing the dataset to {}", args.out.display())),
    )?;
    say!(
        "{}: {} trajectories, {} position rows, {} samples in {}",
        args.scene,
        summary.trajectories,
        summary.rows,
        summary.samples,
        args.out.display()
    );
    Ok(())
}
