//! The configuration of a command, built by the harness from `--preset`, `--config` and `--set`.

use crate::error::CliError;
use fonav_harness::ConfigLayers;
use fonav_rt_config::Config;
use fonav_sim::Scenario;

/// The configuration for `scenario` (none: the defaults) from the command line's layers.
pub fn build(layers: &ConfigLayers, scenario: Option<&Scenario>) -> Result<Config, CliError> {
    Ok(layers.build(scenario)?)
}
