//! The supervisor as a process of its own (`fonav-supervisor --launch`, `fonav node
//! supervisor`): supervises until the main process exits or SIGTERM/SIGINT, tells systemd where
//! it stands, and logs every [`Event`] to stderr and, one JSON object per line, to
//! `<run dir>/supervisor.jsonl` (what a harness or a person reads after its death).

use crate::launch::LaunchSpec;
use crate::supervise::{Event, Supervisor};
use crate::systemd::Watchdog;
use serde::Serialize;
use std::io::Write;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, SystemTime, UNIX_EPOCH};

/// The event log's file name in the run directory.
pub const EVENT_LOG: &str = "supervisor.jsonl";

/// One line of the event log.
#[derive(Debug, Serialize)]
struct Logged<'a> {
    /// Wall-clock time, seconds since the Unix epoch.
    at_unix_s: f64,
    /// The supervisor's pid (a restarted supervisor has a new one).
    pid: u32,
    #[serde(flatten)]
    event: &'a Event,
}

/// Exit codes of a supervisor process: the main process finished with 0, or a stop was asked.
pub const EXIT_OK: i32 = 0;
/// A runtime failure, or a main process that exited otherwise than with 0.
pub const EXIT_FAILED: i32 = 1;

/// Runs `spec` until its main process exits or a stop signal; returns the exit code.
pub fn serve(spec: LaunchSpec) -> i32 {
    let stop = Arc::new(AtomicBool::new(false));
    for sig in [signal_hook::consts::SIGTERM, signal_hook::consts::SIGINT] {
        let _ = signal_hook::flag::register(sig, Arc::clone(&stop));
    }
    let log_path = spec.run_dir.join(EVENT_LOG);
    let mut sup = match Supervisor::start(spec) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("fonav-supervisor: {e}");
            return e.exit_code();
        }
    };
    let mut log = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&log_path)
        .map_err(|e| tracing::warn!("{}: {e}; events go to stderr only", log_path.display()))
        .ok();
    let mut watchdog = Watchdog::from_env();
    watchdog.ready();
    let mut code = EXIT_OK;
    'poll: while !stop.load(Ordering::Relaxed) {
        let events = match sup.poll() {
            Ok(events) => events,
            Err(e) => {
                eprintln!("fonav-supervisor: {e}");
                code = EXIT_FAILED;
                break;
            }
        };
        // Fed only from here: a loop that stops polling stops feeding.
        watchdog.feed();
        for e in &events {
            eprintln!("fonav-supervisor: {e:?}");
            if let Some(f) = log.as_mut() {
                let line = Logged {
                    at_unix_s: SystemTime::now()
                        .duration_since(UNIX_EPOCH)
                        .map_or(0.0, |d| d.as_secs_f64()),
                    pid: std::process::id(),
                    event: e,
                };
                if let Ok(text) = serde_json::to_string(&line) {
                    let _ = writeln!(f, "{text}");
                }
            }
        }
        for e in &events {
            if let Event::MainExited { code: main } = e {
                if *main != Some(0) {
                    eprintln!("fonav-supervisor: the main process exited with {main:?}");
                    code = EXIT_FAILED;
                }
                break 'poll;
            }
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    watchdog.stopping();
    sup.stop_all();
    code
}
