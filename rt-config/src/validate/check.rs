//! The building blocks of validation: allowed intervals, number formatting
//! and the [`Check`] helper that builds [`Error::OutOfRange`] with origins.

use std::fmt;

use crate::Error;
use crate::layers::Origins;

/// An interval of allowed real values; `None` means unbounded on that side.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Interval {
    /// Lower bound and whether it is included.
    lo: Option<(f64, bool)>,
    /// Upper bound and whether it is included.
    hi: Option<(f64, bool)>,
}

impl Interval {
    /// `(lo, hi]`
    pub(crate) const fn oc(lo: f64, hi: f64) -> Self {
        Interval {
            lo: Some((lo, false)),
            hi: Some((hi, true)),
        }
    }
    /// `[lo, hi]`
    pub(crate) const fn cc(lo: f64, hi: f64) -> Self {
        Interval {
            lo: Some((lo, true)),
            hi: Some((hi, true)),
        }
    }
    /// `[lo, hi)`
    pub(crate) const fn co(lo: f64, hi: f64) -> Self {
        Interval {
            lo: Some((lo, true)),
            hi: Some((hi, false)),
        }
    }
    /// `> lo`
    pub(crate) const fn gt(lo: f64) -> Self {
        Interval {
            lo: Some((lo, false)),
            hi: None,
        }
    }
    /// `>= lo`
    pub(crate) const fn ge(lo: f64) -> Self {
        Interval {
            lo: Some((lo, true)),
            hi: None,
        }
    }
    /// `< hi`
    pub(crate) const fn lt(hi: f64) -> Self {
        Interval {
            lo: None,
            hi: Some((hi, false)),
        }
    }
    /// `<= hi`
    pub(crate) const fn le(hi: f64) -> Self {
        Interval {
            lo: None,
            hi: Some((hi, true)),
        }
    }

    pub(crate) fn contains(&self, v: f64) -> bool {
        let lo_ok = match self.lo {
            Some((lo, true)) => v >= lo,
            Some((lo, false)) => v > lo,
            None => true,
        };
        let hi_ok = match self.hi {
            Some((hi, true)) => v <= hi,
            Some((hi, false)) => v < hi,
            None => true,
        };
        v.is_finite() && lo_ok && hi_ok
    }
}

impl fmt::Display for Interval {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (self.lo, self.hi) {
            (Some((lo, lc)), Some((hi, hc))) => {
                let open = if lc { '[' } else { '(' };
                let close = if hc { ']' } else { ')' };
                write!(f, "{open}{}, {}{close}", num(lo), num(hi))
            }
            (Some((lo, c)), None) => {
                write!(f, "finite and {} {}", if c { ">=" } else { ">" }, num(lo))
            }
            (None, Some((hi, c))) => {
                write!(f, "finite and {} {}", if c { "<=" } else { "<" }, num(hi))
            }
            (None, None) => write!(f, "any finite number"),
        }
    }
}

/// A number as a user would write it in TOML (`-1`, `0.2`, `1e-6`, `nan`).
pub(crate) fn num(v: f64) -> String {
    if v.is_nan() {
        "nan".to_string()
    } else if v.is_infinite() {
        if v > 0.0 { "inf" } else { "-inf" }.to_string()
    } else if v != 0.0 && (v.abs() < 1e-4 || v.abs() >= 1e15) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// Appends a unit to an allowed-range description, if there is one.
fn with_unit(allowed: impl fmt::Display, unit: &str) -> String {
    if unit.is_empty() {
        allowed.to_string()
    } else {
        format!("{allowed} {unit}")
    }
}

/// One side of a two-key constraint: the key, its value and what would be
/// allowed for it given the other key (`note` says which).
pub(crate) struct Side<'k> {
    pub(crate) key: &'k str,
    pub(crate) value: String,
    /// The allowed range, e.g. `0..=20`.
    pub(crate) allowed: String,
    /// Which other key implies it, e.g. `at most timing.horizon_steps = 20`.
    pub(crate) note: String,
}

/// Builds errors that name the origin of each key.
pub(crate) struct Check<'a> {
    pub(crate) origins: &'a Origins,
}

impl Check<'_> {
    pub(crate) fn fail(
        &self,
        key: &str,
        value: impl fmt::Display,
        allowed: impl Into<String>,
    ) -> Error {
        Error::OutOfRange {
            file: self.origins.origin_of(key).to_string(),
            key: key.to_string(),
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }

    /// `, set in <origin>` when `other` came from a different layer than `key`.
    pub(crate) fn other_origin(&self, key: &str, other: &str) -> String {
        let (a, b) = (self.origins.origin_of(key), self.origins.origin_of(other));
        if a == b {
            String::new()
        } else {
            format!(", set in {b}")
        }
    }

    /// A violated constraint between two keys: names the one set by the later
    /// layer (the likelier edit), `a` on a tie. The note says where the other
    /// key was set, if elsewhere.
    pub(crate) fn conflict(&self, a: Side<'_>, b: Side<'_>) -> Error {
        let (this, other) = if self.origins.layer_of(b.key) > self.origins.layer_of(a.key) {
            (b, a)
        } else {
            (a, b)
        };
        let origin = self.other_origin(this.key, other.key);
        let allowed = format!("{} ({}{origin})", this.allowed, this.note);
        self.fail(this.key, this.value, allowed)
    }

    /// Two lengths, each in [0, `max`] `unit`, with `lower` ≤ `upper` (a near/far or
    /// critical/safe pair): `(key, value)` each.
    pub(crate) fn ordered(
        &self,
        (lo_key, lo): (&str, f64),
        (hi_key, hi): (&str, f64),
        max: f64,
        unit: &str,
    ) -> Result<(), Error> {
        self.real(lo_key, lo, Interval::cc(0.0, max), unit)?;
        self.real(hi_key, hi, Interval::cc(0.0, max), unit)?;
        if hi >= lo {
            return Ok(());
        }
        Err(self.conflict(
            Side {
                key: hi_key,
                value: num(hi),
                allowed: with_unit(format!("[{}, {}]", num(lo), num(max)), unit),
                note: format!("at least {lo_key} = {}", num(lo)),
            },
            Side {
                key: lo_key,
                value: num(lo),
                allowed: with_unit(format!("[0, {}]", num(hi)), unit),
                note: format!("at most {hi_key} = {}", num(hi)),
            },
        ))
    }

    pub(crate) fn real(
        &self,
        key: &str,
        v: f64,
        allowed: Interval,
        unit: &str,
    ) -> Result<(), Error> {
        if allowed.contains(v) {
            Ok(())
        } else {
            Err(self.fail(key, num(v), with_unit(allowed, unit)))
        }
    }

    /// A dimensionless weight: finite and >= 0.
    pub(crate) fn weight(&self, key: &str, v: f64) -> Result<(), Error> {
        self.real(key, v, Interval::ge(0.0), "")
    }

    pub(crate) fn count(&self, key: &str, v: usize, lo: usize, hi: usize) -> Result<(), Error> {
        if (lo..=hi).contains(&v) {
            Ok(())
        } else {
            Err(self.fail(key, v, format!("{lo}..={hi}")))
        }
    }

    pub(crate) fn at_least(&self, key: &str, v: usize, lo: usize) -> Result<(), Error> {
        if v >= lo {
            Ok(())
        } else {
            Err(self.fail(key, v, format!(">= {lo}")))
        }
    }

    /// A ROS 2 name: ASCII letters, digits, `_` and `/`, not starting with a digit, no `//`, no
    /// trailing `/`; `absolute` asks for a leading `/` (topics), otherwise none (frame ids).
    pub(crate) fn ros_name(&self, key: &str, v: &str, absolute: bool) -> Result<(), Error> {
        let body = if absolute {
            v.strip_prefix('/')
        } else {
            Some(v)
        };
        let ok = body.is_some_and(|b| {
            !b.is_empty()
                && !b.starts_with(|c: char| c.is_ascii_digit() || c == '/')
                && !b.ends_with('/')
                && !b.contains("//")
                && b.chars()
                    .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '/')
        });
        if ok {
            Ok(())
        } else {
            let what = if absolute {
                "an absolute ROS 2 topic name, e.g. \"/cmd_vel\""
            } else {
                "a frame id, e.g. \"map\""
            };
            Err(self.fail(key, format!("{v:?}"), what))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn intervals_render_like_the_docs() {
        assert_eq!(Interval::oc(0.0, 5.0).to_string(), "(0, 5]");
        assert_eq!(Interval::cc(0.0, 2.0).to_string(), "[0, 2]");
        assert_eq!(Interval::co(0.0, 1.0).to_string(), "[0, 1)");
        assert_eq!(Interval::gt(0.0).to_string(), "finite and > 0");
        assert_eq!(Interval::le(0.0).to_string(), "finite and <= 0");
        assert_eq!(Interval::oc(0.0, 1e-2).to_string(), "(0, 0.01]");
    }

    #[test]
    fn intervals_exclude_open_ends_and_non_finite() {
        let iv = Interval::oc(0.0, 1.0);
        assert!(!iv.contains(0.0) && iv.contains(1.0) && iv.contains(0.5));
        assert!(!Interval::co(0.0, 1.0).contains(1.0));
        assert!(!Interval::ge(0.0).contains(f64::INFINITY));
        assert!(!Interval::le(0.0).contains(f64::NEG_INFINITY));
        assert!(!Interval::cc(0.0, 1.0).contains(f64::NAN));
    }

    #[test]
    fn numbers_print_as_toml() {
        assert_eq!(num(-1.0), "-1");
        assert_eq!(num(0.2), "0.2");
        assert_eq!(num(1e-6), "1e-6");
        assert_eq!(num(f64::NAN), "nan");
        assert_eq!(num(f64::NEG_INFINITY), "-inf");
    }
}
