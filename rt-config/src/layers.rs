//! Layers: the built-in presets, user files, strings and `--set` flags, each
//! turned into a TOML table and merged in order, remembering which layer last
//! set each key path (so errors can name the file to fix).

use std::collections::BTreeMap;
use std::path::PathBuf;

use toml::{Table, Value};

use crate::Error;

/// Text of the documented default file, `presets/default.toml`.
pub(crate) const DEFAULT_TOML: &str = include_str!("../presets/default.toml");
const TABLE1_TOML: &str = include_str!("../presets/ral2025-table1.toml");
const S4_LONGTERM_TOML: &str = include_str!("../presets/ral2025-s4-longterm.toml");

/// Origin used in messages for values given with [`crate::ConfigBuilder::set`].
pub(crate) const SET_ORIGIN: &str = "--set";

/// The text of a built-in preset, by name.
pub(crate) fn preset_text(name: &str) -> Option<&'static str> {
    match name {
        "default" => Some(DEFAULT_TOML),
        "ral2025-table1" => Some(TABLE1_TOML),
        "ral2025-s4-longterm" => Some(S4_LONGTERM_TOML),
        _ => None,
    }
}

/// The origin shown in messages for a built-in preset.
pub(crate) fn preset_origin(name: &str) -> String {
    format!("builtin:presets/{name}.toml")
}

/// One overlay, as given to the builder; loaded only at `build()`.
#[derive(Clone, Debug)]
pub(crate) enum Source {
    /// A built-in preset by name.
    Preset(String),
    /// A user file.
    File(PathBuf),
    /// TOML text with the origin to show in messages.
    Text { origin: String, text: String },
    /// One `key.path = value` override.
    Set { key: String, value: String },
}

impl Source {
    /// Precedence class: presets < files and strings < sets.
    pub(crate) fn rank(&self) -> u8 {
        match self {
            Source::Preset(_) => 0,
            Source::File(_) | Source::Text { .. } => 1,
            Source::Set { .. } => 2,
        }
    }

    /// Reads and parses the layer: its origin name and its table.
    pub(crate) fn load(&self) -> Result<(String, Table), Error> {
        match self {
            Source::Preset(name) => {
                let text = preset_text(name).ok_or_else(|| Error::UnknownPreset {
                    name: name.clone(),
                    known: crate::PRESETS.iter().map(|s| s.to_string()).collect(),
                })?;
                let origin = preset_origin(name);
                let table = parse_table(&origin, text)?;
                Ok((origin, table))
            }
            Source::File(path) => {
                let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
                    file: path.clone(),
                    source,
                })?;
                let origin = path.display().to_string();
                let table = parse_table(&origin, &text)?;
                Ok((origin, table))
            }
            Source::Text { origin, text } => Ok((origin.clone(), parse_table(origin, text)?)),
            Source::Set { key, value } => Ok((SET_ORIGIN.to_string(), set_table(key, value)?)),
        }
    }
}

/// Parses a whole TOML document, turning a syntax error into a one-line
/// [`Error::Parse`] with line, column and the offending line's text.
pub(crate) fn parse_table(origin: &str, text: &str) -> Result<Table, Error> {
    toml::from_str::<Table>(text).map_err(|e| Error::Parse {
        file: origin.to_string(),
        message: describe_toml_error(text, &e),
    })
}

/// Longest excerpt of the offending line quoted by [`describe_toml_error`].
const MAX_LINE_CHARS: usize = 80;

/// Describes a TOML error in `text` on one line: ``line L, column C: message; in `line` ``
/// (toml's own `Display` spans several lines). The quoted line, cut after 80 characters, shows
/// the key and value at fault; it is left out when the error points at a blank line.
///
/// ```
/// let text = "[mpc]\ndeadline_s = = 1\n";
/// let err = toml::from_str::<toml::Table>(text).unwrap_err();
/// assert_eq!(
///     fonav_rt_config::describe_toml_error(text, &err),
///     "line 2, column 14: extra `=`, expected nothing; in `deadline_s = = 1`"
/// );
/// ```
pub fn describe_toml_error(text: &str, e: &toml::de::Error) -> String {
    let msg = e.message().trim().replace('\n', "; ");
    let Some(span) = e.span() else {
        return msg;
    };
    let mut start = span.start.min(text.len());
    while !text.is_char_boundary(start) {
        start -= 1;
    }
    let before = &text[..start];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let column = before[line_start..].chars().count() + 1;
    let line_text = text[line_start..].lines().next().unwrap_or("").trim();
    if line_text.is_empty() {
        format!("line {line}, column {column}: {msg}")
    } else {
        let excerpt = crate::deserialize::cut(line_text, MAX_LINE_CHARS);
        format!("line {line}, column {column}: {msg}; in `{excerpt}`")
    }
}

/// Builds the one-key nested table for `set(key, value)`.
///
/// `value` is parsed as a TOML value; a bare word such as `minisf` or
/// `full-map` that is not valid TOML is taken as a string.
fn set_table(key: &str, value: &str) -> Result<Table, Error> {
    let segments: Vec<&str> = key.split('.').collect();
    let valid_segment = |s: &&str| {
        !s.is_empty()
            && s.chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
    };
    if !segments.iter().all(valid_segment) {
        return Err(Error::Parse {
            file: SET_ORIGIN.to_string(),
            message: format!(
                "invalid key path `{key}`; expected dotted bare keys like `mpc.q_rpd`"
            ),
        });
    }
    let mut value = parse_value(key, value)?;
    for segment in segments.iter().rev() {
        let mut table = Table::new();
        table.insert((*segment).to_string(), value);
        value = Value::Table(table);
    }
    match value {
        Value::Table(table) => Ok(table),
        _ => unreachable!("a key path has at least one segment"),
    }
}

fn parse_value(key: &str, text: &str) -> Result<Value, Error> {
    let doc = format!("v = {text}");
    match toml::from_str::<Table>(&doc) {
        Ok(mut table) if table.len() == 1 && table.contains_key("v") => {
            Ok(table.remove("v").expect("checked above"))
        }
        Ok(_) => Err(set_parse_error(key, text, "more than one value")),
        Err(_) if is_bare_word(text) => Ok(Value::String(text.to_string())),
        Err(e) => Err(set_parse_error(key, text, e.message().trim())),
    }
}

fn is_bare_word(text: &str) -> bool {
    !text.is_empty()
        && text
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.' | '+'))
}

fn set_parse_error(key: &str, text: &str, why: &str) -> Error {
    Error::Parse {
        file: SET_ORIGIN.to_string(),
        message: format!(
            "value `{text}` for `{key}` is not a TOML value: {}",
            why.replace('\n', "; ")
        ),
    }
}

/// Which layer last set each key path.
#[derive(Clone, Debug, Default)]
pub(crate) struct Origins {
    names: Vec<String>,
    by_key: BTreeMap<String, usize>,
}

impl Origins {
    /// Registers a layer's origin name and returns its index.
    pub(crate) fn add_layer(&mut self, name: String) -> usize {
        self.names.push(name);
        self.names.len() - 1
    }

    /// The origin of the layer that last set `key` (or, for a key no layer
    /// set, of the nearest enclosing table). `mpc.beta[3]` looks up `mpc.beta`.
    pub(crate) fn origin_of(&self, key: &str) -> &str {
        self.names
            .get(self.layer_of(key))
            .map_or("<none>", String::as_str)
    }

    /// The index of the layer that last set `key` (see [`Self::origin_of`]);
    /// later layers have larger indices.
    pub(crate) fn layer_of(&self, key: &str) -> usize {
        let mut path = key.split('[').next().unwrap_or(key);
        loop {
            if let Some(&layer) = self.by_key.get(path) {
                return layer;
            }
            match path.rfind('.') {
                Some(i) => path = &path[..i],
                None => return 0,
            }
        }
    }

    fn record(&mut self, path: &str, layer: usize) {
        self.by_key.insert(path.to_string(), layer);
    }

    /// Forgets every key below `path` (the table there was replaced).
    fn forget_below(&mut self, path: &str) {
        let prefix = format!("{path}.");
        let below: Vec<String> = self
            .by_key
            .range(prefix.clone()..)
            .take_while(|(k, _)| k.starts_with(&prefix))
            .map(|(k, _)| k.clone())
            .collect();
        for k in below {
            self.by_key.remove(&k);
        }
    }
}

/// Merges `overlay` into `base`: tables merge recursively, other values
/// replace. Every key path the overlay mentions is recorded as set by `layer`.
pub(crate) fn merge(
    base: &mut Table,
    overlay: Table,
    prefix: &str,
    layer: usize,
    origins: &mut Origins,
) {
    for (key, value) in overlay {
        let path = if prefix.is_empty() {
            key.clone()
        } else {
            format!("{prefix}.{key}")
        };
        origins.record(&path, layer);
        match value {
            Value::Table(sub) => {
                let slot = base
                    .entry(key)
                    .or_insert_with(|| Value::Table(Table::new()));
                if !slot.is_table() {
                    *slot = Value::Table(Table::new());
                }
                if let Value::Table(slot) = slot {
                    merge(slot, sub, &path, layer, origins);
                }
            }
            other => {
                origins.forget_below(&path);
                base.insert(key, other);
            }
        }
    }
}
