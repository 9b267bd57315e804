//! Reading a pipeline run back from its directory: the episode records, the world's totals,
//! and the eval summary of the records.

use crate::error::CliError;
use fonav_sim::metrics::{self, MetricParams, Summary};
use fonav_sim::{EpisodeRecord, Scenario};
use std::path::Path;

/// The episode records of `records.jsonl`, one per line.
pub(crate) fn read_records(path: &Path) -> Result<Vec<EpisodeRecord>, CliError> {
    let text = std::fs::read_to_string(path)
        .map_err(CliError::io(format!("reading {}", path.display())))?;
    text.lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            serde_json::from_str(l).map_err(|e| CliError::Run(format!("{}: {e}", path.display())))
        })
        .collect()
}

/// A JSON file such as `world.json`.
pub(crate) fn read_json<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T, CliError> {
    let text = std::fs::read_to_string(path)
        .map_err(CliError::io(format!("reading {}", path.display())))?;
    serde_json::from_str(&text).map_err(|e| CliError::Run(format!("{}: {e}", path.display())))
}

/// The eval summary of the run's episodes (solve times are in the latency report instead).
pub(crate) fn summarise(
    records: &[EpisodeRecord],
    tasks: &[fonav_shared_types::RobotTask],
    scenario: &Scenario,
    config: &fonav_rt_config::Config,
) -> Summary {
    let clearance_map = scenario.map.geometry.inflated(config.robot.radius_m.get());
    let params = MetricParams::from_config(config);
    let per_run: Vec<Vec<_>> = records
        .iter()
        .map(|r| metrics::episode_metrics(r, tasks, &clearance_map, &params))
        .collect();
    let details: Vec<_> = records
        .iter()
        .map(|r| metrics::collision_detail(r, &params))
        .collect();
    metrics::summarise(records, &per_run, &details, &[], config.eval.warmup_ticks)
}
