//! The configuration of a scenario: preset, then files, then single-key overrides.

use crate::Error;
use fonav_rt_config::{Config, ConfigBuilder};
use fonav_sim::Scenario;
use std::path::PathBuf;

/// The preset a run uses: the one named (`--preset`), else the one the scenario was published
/// with, else `default`.
pub fn preset_name<'a>(explicit: Option<&'a str>, scenario: Option<&'a Scenario>) -> &'a str {
    explicit
        .or_else(|| scenario.and_then(|s| s.file.preset.as_deref()))
        .unwrap_or("default")
}

/// How a configuration is put together: a preset, TOML overlays, then `KEY=VALUE` overrides
/// (the command line's `--preset`, `--config` and `--set`).
#[derive(Debug, Clone, Default)]
#[cfg_attr(feature = "clap", derive(clap::Args))]
pub struct ConfigLayers {
    /// Configuration preset (default: the one the scenario was published with, else `default`).
    #[cfg_attr(feature = "clap", arg(long))]
    pub preset: Option<String>,
    /// A TOML configuration overlay (may be partial); repeatable, applied in order.
    #[cfg_attr(feature = "clap", arg(long = "config", value_name = "FILE"))]
    pub configs: Vec<PathBuf>,
    /// Set one key, e.g. `--set mpc.q_rpd=3`; repeatable, applied last.
    #[cfg_attr(feature = "clap", arg(long = "set", value_name = "KEY=VALUE"))]
    pub sets: Vec<String>,
}

impl ConfigLayers {
    /// Only `KEY=VALUE` overrides, on the scenario's preset.
    pub fn with_sets(sets: &[String]) -> Self {
        Self {
            sets: sets.to_vec(),
            ..Self::default()
        }
    }

    /// The configuration for `scenario` (none: the defaults): [`preset_name`], then the files,
    /// then the overrides.
    pub fn build(&self, scenario: Option<&Scenario>) -> Result<Config, Error> {
        let mut b = Config::builder().preset(preset_name(self.preset.as_deref(), scenario));
        for f in &self.configs {
            b = b.file(f);
        }
        b = apply_sets(b, &self.sets)?;
        Ok(b.build()?)
    }
}

/// Applies `KEY=VALUE` overrides, in order.
fn apply_sets(mut b: ConfigBuilder, sets: &[String]) -> Result<ConfigBuilder, Error> {
    for s in sets {
        let (k, v) = s.split_once('=').ok_or_else(|| Error::BadSet(s.clone()))?;
        b = b.set(k.trim(), v.trim());
    }
    Ok(b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_named_preset_beats_the_scenarios_which_beats_default() {
        let s1 = Scenario::load("s1").unwrap();
        assert_eq!(s1.file.preset.as_deref(), Some("ral2025-table1"));
        assert_eq!(preset_name(None, Some(&s1)), "ral2025-table1");
        assert_eq!(
            preset_name(Some("ral2025-s4-longterm"), Some(&s1)),
            "ral2025-s4-longterm"
        );
        assert_eq!(preset_name(None, None), "default");
        let mut own = s1.clone();
        own.file.preset = None;
        assert_eq!(preset_name(None, Some(&own)), "default");
    }

    #[test]
    fn layers_apply_preset_then_files_then_sets() {
        let s4 = Scenario::load("s4").unwrap();
        // ral2025-s4-longterm: v_max 1.0 (default 1.5), q_rpd 2.0 (default 10.0).
        let cfg = ConfigLayers::with_sets(&["mpc.q_rpd = 3".into()])
            .build(Some(&s4))
            .unwrap();
        assert_eq!(cfg.robot.v_max_m_s.get(), 1.0);
        assert_eq!(cfg.mpc.q_rpd, 3.0);
        let cfg = ConfigLayers {
            preset: Some("default".into()),
            ..ConfigLayers::default()
        }
        .build(Some(&s4))
        .unwrap();
        assert_eq!(cfg.robot.v_max_m_s.get(), 1.5);
        assert_eq!(
            ConfigLayers::default().build(None).unwrap(),
            Config::default()
        );
    }

    #[test]
    fn a_set_without_equals_is_refused() {
        let err = ConfigLayers::with_sets(&["mpc.q_rpd".into()])
            .build(None)
            .unwrap_err();
        assert_eq!(
            err.to_string(),
            "--set `mpc.q_rpd`: expected KEY=VALUE, e.g. mpc.q_rpd=3"
        );
    }
}
