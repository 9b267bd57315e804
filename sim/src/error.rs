//! The simulator's error type.

/// Everything that can go wrong loading or running a simulation.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// A file could not be read.
    #[error("{file}: {source}")]
    Io {
        /// The file.
        file: String,
        /// The OS error.
        source: std::io::Error,
    },
    /// A file is not valid TOML or does not fit the format.
    #[error("{file}: {message}")]
    Parse {
        /// The file.
        file: String,
        /// The parser's message on one line: line, column, what is wrong, the line's text.
        message: String,
    },
    /// A value is well-formed but not allowed.
    #[error("{file}: key `{key}`: {message}")]
    Invalid {
        /// The file.
        file: String,
        /// Key path of the bad value.
        key: String,
        /// What is wrong and what is allowed.
        message: String,
    },
    /// No built-in map of that name (and no such file).
    #[error("unknown map `{name}`; known maps: {known} (or give a path to a map TOML file)")]
    UnknownMap {
        /// Asked-for name.
        name: String,
        /// The known names.
        known: String,
    },
    /// No built-in scenario of that name (and no such file).
    #[error(
        "unknown scenario `{name}`; known scenarios: {known} (or give a path to a scenario TOML file)"
    )]
    UnknownScenario {
        /// Asked-for name.
        name: String,
        /// The known names.
        known: String,
    },
}
