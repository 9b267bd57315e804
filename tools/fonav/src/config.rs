//! The configuration of a command, built by the harness from `--preset`, `--config` and `--set`.

use crate::error::CliError;
use fonav_harness::ConfigLayers;
use fonav_rt_config::Config;
use fonav_sim::Scenario;

/// The configuration for `scenario` (none: the defaults) from the command line's layers; each
/// key that has no effect under the others is warned about on stderr, one line each.
pub fn build(layers: &ConfigLayers, scenario: Option<&Scenario>) -> Result<Config, CliError> {
    let config = layers.build(scenario)?;
    for w in config.warnings() {
        tracing::warn!("{w}");
    }
    Ok(config)
}
