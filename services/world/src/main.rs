//! `fonav-world`: the simulated world service. Exit codes: 0 when its episodes are done or after
//! SIGTERM, 1 a runtime failure (e.g. a peer that never answered in lockstep, a run-directory
//! file that cannot be written), 2 bad input.

use clap::Parser;

/// The simulated warehouse, standing in for the tracker and the robot bases.
#[derive(Debug, Parser)]
#[command(name = "fonav-world", version, about)]
struct Cli {
    #[command(flatten)]
    args: fonav_world::WorldArgs,
}

fn main() {
    fonav_ipc::init_logging();
    if let Err(e) = fonav_world::run(&Cli::parse().args) {
        eprintln!("fonav-world: {e}");
        std::process::exit(e.exit_code());
    }
}
