//! `fonav`: run the pipeline, evaluate, render and generate datasets for future-oriented
//! navigation.
//!
//! Exit codes: 0 success; 1 a failure while running (I/O…); 2 bad input (usage, configuration,
//! scenario or map).

/// `println!` that ignores a closed stdout (e.g. `fonav eval | head`) instead of panicking.
macro_rules! say {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($t)*);
    }};
}

mod bridge;
mod chaos;
mod config;
mod dataset;
mod distribution;
mod error;
mod eval;
mod eval_prediction;
mod fonts;
mod gallery;
mod node;
mod paper;
mod precision;
mod prediction_figure;
mod record;
mod records;
mod render;
mod report;
mod run;
mod suite;

use clap::{Parser, Subcommand};

/// Future-oriented navigation: robots among people, planned around predicted futures.
#[derive(Debug, Parser)]
#[command(name = "fonav", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run the whole pipeline as separate processes (world, predictor, grouper, one MPC per
    /// robot) over shared memory, in real time or lockstep; report metrics and latency.
    Run(run::RunArgs),
    /// Fault injection: run the real-time pipeline and SIGKILL services on a seeded schedule;
    /// report recovery times, degraded ticks, brakes, collisions and leftover shared memory.
    Chaos(chaos::ChaosArgs),
    /// Run many seeded episodes of a scenario in-process and print the paper's Table I row
    /// with the social-navigation metrics, or of a whole suite (`--suite`), one row per family.
    Eval(eval::EvalArgs),
    /// Generated scenario suites: write them as files, list the built-in ones.
    #[command(subcommand)]
    Suite(suite::SuiteCommand),
    /// Run one episode and write it as an animated GIF.
    Render(render::RenderArgs),
    /// Generate a training dataset of simulated pedestrian trajectories.
    Dataset(dataset::DatasetArgs),
    /// Compare predicted distributions with simulated ground truth (the paper's Table II).
    EvalPrediction(eval_prediction::EvalPredictionArgs),
    /// Per-stage latency of a run (p50…max against each budget) and its percentile plot.
    Report(report::ReportArgs),
    /// Run one pipeline service in this process (what `fonav run`'s supervisor starts).
    #[command(subcommand, hide = true)]
    Node(node::NodeCommand),
}

fn main() {
    // Log lines go to stderr; RUST_LOG=debug (or e.g. fonav_mpc=debug) shows more.
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env()
                .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("warn")),
        )
        .with_writer(std::io::stderr)
        .init();
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Eval(a) => eval::run(a),
        Command::Suite(a) => suite::run(a),
        Command::Render(a) => render::run(a),
        Command::Dataset(a) => dataset::run(a),
        Command::EvalPrediction(a) => eval_prediction::run(a),
        Command::Report(a) => report::run(a),
        Command::Run(a) => run::run(a),
        Command::Chaos(a) => chaos::run(a),
        Command::Node(a) => node::run(a),
    };
    if let Err(e) = result {
        eprintln!("fonav: {e}");
        std::process::exit(e.exit_code());
    }
}
