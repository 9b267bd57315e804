//! `fonav-supervisor --launch FILE`: runs a launch file until its main process exits or Ctrl-C.
//! Exit codes: 0 done, 1 a runtime failure, 2 a bad launch file.

use clap::Parser;
use fonav_supervisor::systemd::{self, Watchdog};
use fonav_supervisor::{Event, LaunchSpec, Supervisor};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

/// Launch and supervise fonav's services.
#[derive(Debug, Parser)]
#[command(name = "fonav-supervisor", version, about)]
struct Cli {
    /// The launch file.
    #[arg(long)]
    launch: std::path::PathBuf,
    /// Print a systemd unit that runs this launch file (Restart=always, watchdog) and exit.
    #[arg(long)]
    systemd_unit: bool,
    /// With --systemd-unit: WatchdogSec= of the unit, seconds.
    #[arg(long, default_value_t = 5, requires = "systemd_unit")]
    watchdog_s: u32,
}

fn main() {
    fonav_ipc::init_logging();
    let cli = Cli::parse();
    let spec = match LaunchSpec::load(&cli.launch) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("fonav-supervisor: {e}");
            std::process::exit(2);
        }
    };
    if cli.systemd_unit {
        let absolute = |p: &std::path::Path| std::fs::canonicalize(p).unwrap_or(p.to_path_buf());
        let exe = std::env::current_exe().unwrap_or_else(|_| "fonav-supervisor".into());
        print!(
            "{}",
            systemd::unit(&absolute(&exe), &absolute(&cli.launch), cli.watchdog_s)
        );
        return;
    }
    let stop = Arc::new(AtomicBool::new(false));
    for sig in [signal_hook::consts::SIGTERM, signal_hook::consts::SIGINT] {
        let _ = signal_hook::flag::register(sig, Arc::clone(&stop));
    }
    let mut sup = match Supervisor::start(spec) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("fonav-supervisor: {e}");
            std::process::exit(e.exit_code());
        }
    };
    let mut watchdog = Watchdog::from_env();
    watchdog.ready();
    while !stop.load(Ordering::Relaxed) {
        match sup.poll() {
            Ok(events) => {
                // Fed only from here: a loop that stops polling stops feeding.
                watchdog.feed();
                for e in &events {
                    eprintln!("fonav-supervisor: {e:?}");
                }
                if events.iter().any(|e| matches!(e, Event::MainExited { .. })) {
                    break;
                }
            }
            Err(e) => {
                eprintln!("fonav-supervisor: {e}");
                sup.stop_all();
                std::process::exit(1);
            }
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    watchdog.stopping();
    sup.stop_all();
}
