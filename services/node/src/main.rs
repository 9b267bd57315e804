//! `fonav-node`: runs one on-robot service (predictor, grouper or an MPC). Normally started by
//! the supervisor; exit codes: 0 after SIGTERM/SIGINT, 1 a runtime failure, 2 bad input.

use clap::{Parser, Subcommand};
use fonav_node::{grouper, mpc, predictor};

/// One fonav service process.
#[derive(Debug, Parser)]
#[command(name = "fonav-node", version, about)]
struct Cli {
    #[command(subcommand)]
    service: Service,
}

#[derive(Debug, Subcommand)]
enum Service {
    /// Tracks → probability-map stacks (ONNX Runtime).
    Predictor(predictor::PredictorArgs),
    /// Map stacks → ellipse sets (sampling, DBSCAN, Gaussian fits).
    Grouper(fonav_node::NodeArgs),
    /// One robot's MPC: state + ellipses → command and plan.
    Mpc(mpc::MpcArgs),
}

fn main() {
    fonav_node::init_logging();
    let result = match &Cli::parse().service {
        Service::Predictor(a) => predictor::run(a),
        Service::Grouper(a) => grouper::run(a),
        Service::Mpc(a) => mpc::run(a),
    };
    if let Err(e) = result {
        eprintln!("fonav-node: {e}");
        std::process::exit(e.exit_code());
    }
}
