//! `fonav-supervisor --launch FILE`: runs a launch file until its main process exits or Ctrl-C.
//! Exit codes: 0 done, 1 a runtime failure, 2 a bad launch file.

use clap::Parser;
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
    while !stop.load(Ordering::Relaxed) {
        match sup.poll() {
            Ok(events) => {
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
    sup.stop_all();
}
