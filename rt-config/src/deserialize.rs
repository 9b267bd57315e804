//! Deserializing the merged table into [`Config`], turning serde's messages into [`Error`]
//! variants that name the origin, the full key path and the value found there.

use serde_path_to_error::{Path, Segment};
use toml::{Table, Value};

use crate::layers::Origins;
use crate::{Config, Error};

/// Longest value text quoted in a message; longer values are cut with `…`.
const MAX_VALUE_CHARS: usize = 60;

/// Deserializes the merged table, mapping serde errors to [`Error`] variants with the full key
/// path, its origin and the offending value.
pub(crate) fn deserialize(table: Table, origins: &Origins) -> Result<Config, Error> {
    let root = Value::Table(table);
    serde_path_to_error::deserialize(root.clone()).map_err(|e| {
        let path = key_path(e.path());
        let steps = steps(e.path());
        let message = e.inner().message().trim().replace('\n', "; ");
        if let Some(rest) = message.strip_prefix("unknown field ") {
            let field = first_quoted(rest).unwrap_or_default();
            let key = join_key(&path, &field);
            let expected = match rest.split_once("expected ") {
                Some((_, list)) => quoted_list(list),
                None => "(no keys)".to_string(),
            };
            let mut field_steps = steps.clone();
            if field_steps.last() != Some(&Step::Key(field.clone())) {
                field_steps.push(Step::Key(field.clone()));
            }
            Error::UnknownKey {
                file: origins.origin_of(&key).to_string(),
                key,
                value: shown(&root, &field_steps),
                expected,
            }
        } else if let Some(rest) = message.strip_prefix("unknown variant ") {
            let allowed = match rest.split_once("expected ") {
                Some((_, list)) => format!("one of: {}", quoted_list(list)),
                None => rest.to_string(),
            };
            let value = format!("\"{}\"", first_quoted(rest).unwrap_or_default());
            Error::OutOfRange {
                file: origins.origin_of(&path).to_string(),
                key: path,
                value,
                allowed,
            }
        } else if let Some(rest) = message.strip_prefix("invalid value: integer ") {
            let value = first_quoted(rest).unwrap_or_default();
            let expected = rest.split_once("expected ").map_or(rest, |(_, t)| t);
            Error::OutOfRange {
                file: origins.origin_of(&path).to_string(),
                key: path,
                value,
                allowed: format!("a non-negative integer ({expected})"),
            }
        } else {
            Error::WrongType {
                file: origins.origin_of(&path).to_string(),
                key: path,
                value: shown(&root, &steps),
                message: type_message(&message),
            }
        }
    })
}

/// One step of a key path: a table key or an array index.
#[derive(Clone, Debug, PartialEq)]
enum Step {
    Key(String),
    Index(usize),
}

fn steps(path: &Path) -> Vec<Step> {
    path.iter()
        .filter_map(|segment| match segment {
            Segment::Seq { index } => Some(Step::Index(*index)),
            Segment::Map { key } | Segment::Enum { variant: key } => Some(Step::Key(key.clone())),
            Segment::Unknown => None,
        })
        .collect()
}

/// The value at `steps` below `root`, as TOML text (cut to [`MAX_VALUE_CHARS`]), or `?` when
/// the path does not lead to a value.
fn shown(root: &Value, steps: &[Step]) -> String {
    let mut value = root;
    for step in steps {
        let next = match step {
            Step::Key(k) => value.as_table().and_then(|t| t.get(k)),
            Step::Index(i) => value.as_array().and_then(|a| a.get(*i)),
        };
        match next {
            Some(v) => value = v,
            None => return "?".to_string(),
        }
    }
    cut(&value.to_string().replace('\n', " "), MAX_VALUE_CHARS)
}

/// `text` cut to at most `max` characters, marked with `…` when cut.
pub(crate) fn cut(text: &str, max: usize) -> String {
    if text.chars().count() <= max {
        text.to_string()
    } else {
        let mut out: String = text.chars().take(max.saturating_sub(1)).collect();
        out.push('…');
        out
    }
}

/// `expected f64, found string` from serde's `invalid type: string "abc", expected f64`;
/// other messages are kept as they are.
fn type_message(message: &str) -> String {
    let Some(rest) = message.strip_prefix("invalid type: ") else {
        return message.to_string();
    };
    let Some((found, expected)) = rest.split_once(", expected ") else {
        return message.to_string();
    };
    // `string "abc"`, `integer `3``: the kind is what comes before the quoted value.
    let kind = found
        .split_once(" \"")
        .or_else(|| found.split_once(" `"))
        .map_or(found, |(kind, _)| kind);
    format!("expected {expected}, found {kind}")
}

/// `mpc.beta[3]` from a serde_path_to_error path.
fn key_path(path: &Path) -> String {
    let mut out = String::new();
    for segment in path.iter() {
        match segment {
            Segment::Seq { index } => out.push_str(&format!("[{index}]")),
            Segment::Map { key } | Segment::Enum { variant: key } => {
                if !out.is_empty() {
                    out.push('.');
                }
                out.push_str(key);
            }
            Segment::Unknown => {}
        }
    }
    out
}

/// `parent.field`, or `field` at the top level; avoids doubling the field
/// if the path already ends with it.
fn join_key(parent: &str, field: &str) -> String {
    if parent.is_empty() {
        field.to_string()
    } else if parent == field || parent.ends_with(&format!(".{field}")) {
        parent.to_string()
    } else {
        format!("{parent}.{field}")
    }
}

/// The text inside the first pair of backticks.
fn first_quoted(text: &str) -> Option<String> {
    let start = text.find('`')? + 1;
    let len = text[start..].find('`')?;
    Some(text[start..start + len].to_string())
}

/// `q_rpd, q_vel` from serde's "one of `q_rpd`, `q_vel`" / "`a` or `b`".
fn quoted_list(text: &str) -> String {
    let names: Vec<&str> = text.split('`').skip(1).step_by(2).collect();
    if names.is_empty() {
        text.to_string()
    } else {
        names.join(", ")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quoted_helpers() {
        assert_eq!(
            first_quoted("`q_foo`, expected `a`").as_deref(),
            Some("q_foo")
        );
        assert_eq!(quoted_list("one of `a`, `b`, `c`"), "a, b, c");
        assert_eq!(quoted_list("`a` or `b`"), "a, b");
        assert_eq!(join_key("mpc", "q_foo"), "mpc.q_foo");
        assert_eq!(join_key("mpc.q_foo", "q_foo"), "mpc.q_foo");
        assert_eq!(join_key("", "foo"), "foo");
    }

    #[test]
    fn type_messages_say_expected_and_found() {
        assert_eq!(
            type_message("invalid type: string \"abc\", expected f64"),
            "expected f64, found string"
        );
        assert_eq!(
            type_message("invalid type: floating point `1.5`, expected usize"),
            "expected usize, found floating point"
        );
        assert_eq!(
            type_message("invalid type: sequence, expected f64"),
            "expected f64, found sequence"
        );
        assert_eq!(
            type_message("missing field `q_rpd`"),
            "missing field `q_rpd`"
        );
    }

    #[test]
    fn values_are_found_and_cut() {
        let root: Value = toml::from_str::<Table>("[mpc]\nbeta = [1.0, \"x\"]\n")
            .map(Value::Table)
            .unwrap();
        let beta1 = [
            Step::Key("mpc".into()),
            Step::Key("beta".into()),
            Step::Index(1),
        ];
        assert_eq!(shown(&root, &beta1), "\"x\"");
        assert_eq!(shown(&root, &[Step::Key("nope".into())]), "?");
        assert_eq!(cut("abcdef", 4), "abc…");
        assert_eq!(cut("abcd", 4), "abcd");
    }
}
