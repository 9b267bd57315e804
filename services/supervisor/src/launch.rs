//! The launch file: which processes make up a run, how each is started, pinned and restarted.
//!
//! ```toml
//! prefix = "demo"            # the run's iceoryx2 prefix
//! run_dir = "runs/demo"      # config.toml and mission.json are read from here
//! robots = 3                 # services are created for this many robots
//! grace_s = 2.0              # SIGTERM → SIGKILL after this long
//! hang_timeout_s = 2.0       # alive but no heartbeat this long → killed and restarted
//! backoff_s = [0.05, 0.2, 1.0]   # wait before the 1st, 2nd, 3rd+ restart in a row
//!
//! [[process]]
//! name = "world"
//! program = "fonav-world"    # a path, or a name found next to the supervisor's executable
//! args = ["--scenario", "long-term"]
//! core = 1                   # optional: passed as `--core 1`
//! rt_priority = 13           # optional: SCHED_FIFO priority 1..=99, passed as `--rt-priority 13`
//! main = true                # the run ends when it exits (it is never restarted)
//! ```

use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The lowest real-time priority `fonav run` gives a service (`--rt-priority`'s default): low
/// among real-time priorities, under the kernel threads that use 50 and above.
pub const DEFAULT_RT_PRIORITY: u8 = 10;

/// A whole run's launch description.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LaunchSpec {
    /// The run's service prefix.
    pub prefix: String,
    /// The run directory (logs of every process go here too).
    pub run_dir: PathBuf,
    /// Robots to create services for.
    pub robots: usize,
    /// SIGTERM → SIGKILL grace period, seconds.
    #[serde(default = "default_grace")]
    pub grace_s: f64,
    /// A process alive but silent this long is killed and restarted, seconds.
    #[serde(default = "default_hang")]
    pub hang_timeout_s: f64,
    /// Waits before consecutive restarts, seconds (the last repeats).
    #[serde(default = "default_backoff")]
    pub backoff_s: Vec<f64>,
    /// The processes, started in this order.
    #[serde(rename = "process")]
    pub processes: Vec<ProcessSpec>,
}

/// One process of a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProcessSpec {
    /// Unique name (logs: `<run dir>/<name>.log`).
    pub name: String,
    /// Program: a path, or a bare name looked up next to the supervisor's executable.
    pub program: PathBuf,
    /// Arguments.
    #[serde(default)]
    pub args: Vec<String>,
    /// CPU core to pin to (passed as `--core N`).
    pub core: Option<usize>,
    /// Real-time (SCHED_FIFO) priority 1..=99, passed as `--rt-priority N`; none: the normal
    /// scheduler. On a shared core a woken process then runs at once instead of waiting out
    /// other processes' time slices (the hops' p99).
    pub rt_priority: Option<u8>,
    /// The run ends when this process exits; it is never restarted.
    #[serde(default)]
    pub main: bool,
}

fn default_grace() -> f64 {
    2.0
}
fn default_hang() -> f64 {
    2.0
}
fn default_backoff() -> Vec<f64> {
    vec![0.05, 0.2, 1.0]
}

/// Why a launch file was refused.
#[derive(Debug, thiserror::Error)]
pub enum LaunchError {
    /// Not readable.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// Not valid TOML for a launch file.
    #[error("{origin}: {message}")]
    Parse {
        /// The file.
        origin: String,
        /// The parser's message.
        message: String,
    },
    /// Valid TOML, unusable values.
    #[error("{origin}: {message}")]
    Invalid {
        /// The file.
        origin: String,
        /// What is wrong.
        message: String,
    },
}

impl LaunchSpec {
    /// Reads and checks a launch file.
    pub fn load(path: &Path) -> Result<Self, LaunchError> {
        let text = std::fs::read_to_string(path).map_err(|source| LaunchError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_toml(&path.display().to_string(), &text)
    }

    /// Parses and checks launch TOML; `origin` names it in errors.
    pub fn from_toml(origin: &str, text: &str) -> Result<Self, LaunchError> {
        let spec: Self = toml::from_str(text).map_err(|e| LaunchError::Parse {
            origin: origin.into(),
            message: e.to_string(),
        })?;
        spec.check(origin)?;
        Ok(spec)
    }

    /// The launch file's text.
    pub fn to_toml(&self) -> String {
        toml::to_string_pretty(self).unwrap_or_default()
    }

    fn check(&self, origin: &str) -> Result<(), LaunchError> {
        let bad = |message: String| LaunchError::Invalid {
            origin: origin.into(),
            message,
        };
        if self.processes.is_empty() {
            return Err(bad("no [[process]]".into()));
        }
        for (i, p) in self.processes.iter().enumerate() {
            if self.processes[..i].iter().any(|q| q.name == p.name) {
                return Err(bad(format!("process[{i}].name `{}` is used twice", p.name)));
            }
            let ok = !p.name.is_empty()
                && p.name
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_'));
            if !ok {
                return Err(bad(format!(
                    "process[{i}].name `{}`: use letters, digits, '-' and '_'",
                    p.name
                )));
            }
        }
        if let Some(p) = self
            .processes
            .iter()
            .find(|p| p.rt_priority.is_some_and(|r| !(1..=99).contains(&r)))
        {
            return Err(bad(format!(
                "process {}: rt_priority = {:?}: must be 1..=99 (SCHED_FIFO)",
                p.name, p.rt_priority
            )));
        }
        if self.processes.iter().filter(|p| p.main).count() > 1 {
            return Err(bad("more than one process has main = true".into()));
        }
        for (key, v) in [
            ("grace_s", self.grace_s),
            ("hang_timeout_s", self.hang_timeout_s),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(bad(format!("{key} = {v}: must be > 0 s")));
            }
        }
        if self.backoff_s.is_empty() || self.backoff_s.iter().any(|b| !(b.is_finite() && *b >= 0.0))
        {
            return Err(bad(format!(
                "backoff_s = {:?}: needs at least one value, each ≥ 0 s",
                self.backoff_s
            )));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = r#"
prefix = "t"
run_dir = "/tmp/x"
robots = 1
[[process]]
name = "world"
program = "fonav-world"
main = true
[[process]]
name = "mpc-0"
program = "fonav-node"
args = ["mpc", "--robot-id", "0"]
core = 1
rt_priority = 12
"#;

    #[test]
    fn a_priority_outside_fifo_range_is_refused() {
        for bad in ["0", "100"] {
            let text = GOOD.replace("rt_priority = 12", &format!("rt_priority = {bad}"));
            let e = LaunchSpec::from_toml("f.toml", &text)
                .unwrap_err()
                .to_string();
            assert!(e.contains("mpc-0") && e.contains("1..=99"), "{e}");
        }
    }

    #[test]
    fn parses_with_defaults() {
        let s = LaunchSpec::from_toml("good", GOOD).unwrap();
        assert_eq!(s.processes.len(), 2);
        assert_eq!(s.grace_s, 2.0);
        assert_eq!(s.backoff_s, [0.05, 0.2, 1.0]);
        assert_eq!(s.processes[1].core, Some(1));
        assert_eq!(s.processes[1].rt_priority, Some(12));
        assert_eq!(s.processes[0].rt_priority, None);
        assert!(s.processes[0].main && !s.processes[1].main);
        assert_eq!(LaunchSpec::from_toml("again", &s.to_toml()).unwrap(), s);
    }

    #[test]
    fn refuses_bad_files_with_the_field() {
        let twice = GOOD.replace("mpc-0", "world");
        let e = LaunchSpec::from_toml("f.toml", &twice)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("f.toml") && e.contains("`world` is used twice"),
            "{e}"
        );
        let e = LaunchSpec::from_toml("f.toml", &format!("grace_s = -1.0\n{GOOD}"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("grace_s = -1: must be > 0 s"), "{e}");
        let e = LaunchSpec::from_toml("f.toml", &GOOD.replace("core = 1", "cores = 1"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("unknown field `cores`"), "{e}");
    }
}
