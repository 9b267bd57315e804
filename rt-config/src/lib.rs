//! The whole typed configuration of fonav, loaded from layered TOML.
//!
//! A [`Config`] is built from layers, merged as TOML tables in this order of
//! precedence (later wins):
//!
//! 1. the embedded, documented `presets/default.toml` (always first);
//! 2. built-in presets ([`ConfigBuilder::preset`], see [`PRESETS`]);
//! 3. user files and strings ([`ConfigBuilder::file`], [`ConfigBuilder::toml_str`]);
//! 4. single-key overrides ([`ConfigBuilder::set`], origin `--set`).
//!
//! Within one class, layers apply in call order. Tables merge recursively;
//! every other value (numbers, strings, arrays) replaces the earlier one.
//! Overlays may be partial. The merged table is deserialized into [`Config`]
//! (unknown keys and wrong types are errors) and then range-checked.
//!
//! Every [`Error`] names the origin that supplied the offending key (the file,
//! preset or `--set`), the key path, the value and what is allowed, in one line:
//!
//! ```text
//! config error: /tmp/x.toml: key `robot.v_max_m_s` = -1 is out of range; allowed: (0, 5] m/s
//! ```
//!
//! A key that is valid but has no effect under the other keys (e.g. `mpc.cvm_critical` with
//! `mpc.static_constraints = false`) is not an error: [`Config::warnings`] names it and why.
//!
//! # Example
//!
//! ```
//! use fonav_rt_config::Config;
//!
//! let cfg = Config::builder()
//!     .preset("ral2025-s4-longterm")
//!     .set("mpc.q_rpd", "3.0")
//!     .build()
//!     .unwrap();
//! assert_eq!(cfg.mpc.q_rpd, 3.0);
//! assert_eq!(cfg.robot.v_max_m_s.get(), 1.0);
//!
//! let err = Config::builder().set("timing.tick_s", "0").build().unwrap_err();
//! assert_eq!(err.exit_code(), 2);
//! assert!(err.to_string().contains("--set: key `timing.tick_s` = 0 is out of range"));
//! ```

#![deny(missing_docs)]

mod deserialize;
mod error;
mod layers;
pub mod schema;
mod validate;
mod warnings;

use std::path::Path;

pub use error::Error;
pub use layers::describe_toml_error;
pub use schema::{
    CgfConfig, CgfGrouping, Config, CovarianceModel, Deadlines, EvalConfig, MpcConfig, MpcSolver,
    PedestrianModel, PedestrianSpec, PredictorConfig, PredictorInput, PredictorNetwork, RobotSpec,
    Ros2Config, SafetyConfig, SocialForceParams, TebConfig, Timing,
};
pub use warnings::ConfigWarning;

use layers::{Origins, Source};

/// Names of the built-in presets, for [`ConfigBuilder::preset`].
///
/// - `default`: the documented defaults (`presets/default.toml`);
/// - `ral2025-table1`: Table I of Zhang et al., RA-L 2025 (authors' repo \[EBM\]);
/// - `ral2025-s4-longterm`: hospital S4 and long-term runs (authors' repo \[EBM2\]).
pub const PRESETS: &[&str] = &["default", "ral2025-table1", "ral2025-s4-longterm"];

/// The TOML text of a built-in preset (`None` for an unknown name).
///
/// `default` is complete; the other presets are partial overlays on it.
pub fn preset_toml(name: &str) -> Option<&'static str> {
    layers::preset_text(name)
}

impl Config {
    /// A builder that starts from the embedded `presets/default.toml`.
    pub fn builder() -> ConfigBuilder {
        ConfigBuilder {
            sources: Vec::new(),
        }
    }

    /// The documented default configuration (`presets/default.toml`).
    pub fn default_config() -> Config {
        Config::builder()
            .build()
            .expect("the embedded presets/default.toml is valid (tested)")
    }

    /// The whole configuration as TOML: complete, and loadable again with
    /// [`ConfigBuilder::toml_str`] or [`ConfigBuilder::file`].
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a Config always serializes to TOML")
    }
}

impl Default for Config {
    /// Same as [`Config::default_config`].
    fn default() -> Self {
        Config::default_config()
    }
}

/// Builds a [`Config`] from layers; nothing is read or checked before
/// [`ConfigBuilder::build`].
#[derive(Clone, Debug)]
#[must_use = "a ConfigBuilder does nothing until build() is called"]
pub struct ConfigBuilder {
    sources: Vec<Source>,
}

impl ConfigBuilder {
    /// Overlays a built-in preset (one of [`PRESETS`]); an unknown name is an
    /// [`Error::UnknownPreset`] at [`build`](Self::build).
    pub fn preset(mut self, name: &str) -> Self {
        self.sources.push(Source::Preset(name.to_string()));
        self
    }

    /// Overlays a user TOML file (it may set only some keys). The path is
    /// the origin named in error messages.
    pub fn file(mut self, path: impl AsRef<Path>) -> Self {
        self.sources.push(Source::File(path.as_ref().to_path_buf()));
        self
    }

    /// Overlays TOML text; `origin` names it in error messages.
    pub fn toml_str(mut self, origin: &str, text: &str) -> Self {
        self.sources.push(Source::Text {
            origin: origin.to_string(),
            text: text.to_string(),
        });
        self
    }

    /// Overrides one key, e.g. `set("mpc.q_rpd", "3.0")`, with origin `--set`.
    ///
    /// `value` is parsed as a TOML value (`3.0`, `true`, `[1.0, 2.0]`,
    /// `"minisf"`); a bare word that is not valid TOML, such as `minisf` or
    /// `full-map`, is taken as a string.
    pub fn set(mut self, key_path: &str, value: &str) -> Self {
        self.sources.push(Source::Set {
            key: key_path.to_string(),
            value: value.to_string(),
        });
        self
    }

    /// Reads, merges, deserializes and validates all layers.
    pub fn build(self) -> Result<Config, Error> {
        let mut origins = Origins::default();
        let default_origin = layers::preset_origin("default");
        let default = layers::parse_table(&default_origin, layers::DEFAULT_TOML)?;
        let layer = origins.add_layer(default_origin);
        let mut base = toml::Table::new();
        layers::merge(&mut base, default, "", layer, &mut origins);

        let mut sources = self.sources;
        sources.sort_by_key(Source::rank); // stable: call order within a class
        for source in &sources {
            let (origin, table) = source.load()?;
            let layer = origins.add_layer(origin);
            layers::merge(&mut base, table, "", layer, &mut origins);
        }

        let config = deserialize::deserialize(base, &origins)?;
        validate::validate(&config, &origins)?;
        Ok(config)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn embedded_default_builds() {
        assert!(Config::builder().build().is_ok());
        assert_eq!(Config::default(), Config::default_config());
    }

    #[test]
    fn every_listed_preset_is_embedded() {
        for name in PRESETS {
            assert!(preset_toml(name).is_some(), "{name}");
        }
        assert!(preset_toml("nope").is_none());
    }
}
