//! `fonav-supervisor --launch FILE`: runs a launch file until its main process exits or Ctrl-C.
//! Exit codes: 0 done (the main process exited with 0, or a stop was asked), 1 a runtime
//! failure or a main process that failed, 2 a bad launch file.

use clap::Parser;
use fonav_supervisor::LaunchSpec;
use fonav_supervisor::systemd;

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
    std::process::exit(fonav_supervisor::serve(spec));
}
