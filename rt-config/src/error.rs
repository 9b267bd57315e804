//! The one error type of the crate.
//!
//! Every variant names the *origin* (the file, preset or `--set` flag) that
//! supplied the offending key, so a user can go straight to the line to fix.

use std::path::PathBuf;

/// A configuration error: the file, the key path, the value and what is allowed.
///
/// `Display` renders one line starting with `config error:`, e.g.
///
/// ```text
/// config error: /tmp/x.toml: key `robot.v_max_m_s` = -1 is out of range; allowed: (0, 5] m/s
/// ```
///
/// At the CLI every configuration error exits with status 2 (see [`Error::exit_code`]).
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A configuration file could not be read.
    #[error("config error: {}: cannot read file: {source}", .file.display())]
    Io {
        /// The file that was asked for.
        file: PathBuf,
        /// The underlying I/O error.
        #[source]
        source: std::io::Error,
    },

    /// A layer is not valid TOML (the message carries line, column and the line's text).
    #[error("config error: {file}: invalid TOML: {message}")]
    Parse {
        /// The origin of the layer (file path, preset file or `--set`).
        file: String,
        /// One-line description, e.g.
        /// ``line 2, column 14: extra `=`, expected nothing; in `deadline_s = = 1` ``.
        message: String,
    },

    /// A key that the schema does not know.
    #[error("config error: {file}: unknown key `{key}` = {value}; expected one of: {expected}")]
    UnknownKey {
        /// The layer that contains the unknown key.
        file: String,
        /// Full dotted key path, e.g. `mpc.q_foo`.
        key: String,
        /// The value given for it, as TOML text (cut after 60 characters).
        value: String,
        /// Comma-separated list of the valid keys of that table.
        expected: String,
    },

    /// A value of the wrong TOML type (e.g. a string where a float is expected).
    #[error("config error: {file}: key `{key}` = {value} has the wrong type: {message}")]
    WrongType {
        /// The layer that last set the key.
        file: String,
        /// Full dotted key path.
        key: String,
        /// The value found there, as TOML text (cut after 60 characters; `?` if unknown).
        value: String,
        /// What was expected and what was found, e.g. `expected f64, found string`.
        message: String,
    },

    /// A value of the right type but outside its allowed range or set.
    #[error("config error: {file}: key `{key}` = {value} is out of range; allowed: {allowed}")]
    OutOfRange {
        /// The layer that last set the key.
        file: String,
        /// Full dotted key path.
        key: String,
        /// The offending value, as written in TOML.
        value: String,
        /// The allowed range or set, with the unit.
        allowed: String,
    },

    /// [`ConfigBuilder::preset`](crate::ConfigBuilder::preset) was given an unknown name.
    #[error("config error: unknown preset `{name}`; known presets: {}", .known.join(", "))]
    UnknownPreset {
        /// The name that was asked for.
        name: String,
        /// The names of the built-in presets.
        known: Vec<String>,
    },
}

impl Error {
    /// The process exit status for this error: always 2.
    ///
    /// Configuration errors exit with status 2 at the CLI (like usage errors),
    /// whatever the variant.
    pub fn exit_code(&self) -> i32 {
        2
    }

    /// The origin (file, preset file or `--set`) the error points at, if any.
    pub fn origin(&self) -> Option<String> {
        match self {
            Error::Io { file, .. } => Some(file.display().to_string()),
            Error::Parse { file, .. }
            | Error::UnknownKey { file, .. }
            | Error::WrongType { file, .. }
            | Error::OutOfRange { file, .. } => Some(file.clone()),
            Error::UnknownPreset { .. } => None,
        }
    }

    /// The full dotted key path the error is about, if any.
    pub fn key(&self) -> Option<&str> {
        match self {
            Error::UnknownKey { key, .. }
            | Error::WrongType { key, .. }
            | Error::OutOfRange { key, .. } => Some(key),
            _ => None,
        }
    }

    /// The offending value as TOML text, if the error is about one key's value.
    pub fn value(&self) -> Option<&str> {
        match self {
            Error::UnknownKey { value, .. }
            | Error::WrongType { value, .. }
            | Error::OutOfRange { value, .. } => Some(value),
            _ => None,
        }
    }
}
