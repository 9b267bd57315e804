//! `fonav node <service>`: runs one service of the pipeline in this process. The supervisor of
//! `fonav run` starts its children this way, so that one `fonav` executable is all a run needs;
//! the `fonav-world`, `fonav-node` and `fonav-supervisor` binaries run the same code for
//! deployments.

use crate::error::CliError;
use fonav_node::{grouper, mpc, predictor};

/// The services.
#[derive(Debug, Clone, clap::Subcommand)]
pub enum NodeCommand {
    /// The simulated world (tracker and robot bases).
    World(fonav_world::WorldArgs),
    /// The ROS 2 bridge in the world's place: people and odometry in, cmd_vel out (`[ros2]`).
    Ros2(fonav_ros2::Ros2Args),
    /// One robot host's link to the others over Zenoh (`fonav run --hosts`).
    Link(fonav_link::LinkArgs),
    /// Tracks → probability-map stacks (ONNX Runtime).
    Predictor(predictor::PredictorArgs),
    /// Map stacks → ellipse sets.
    Grouper(fonav_node::NodeArgs),
    /// One robot's MPC.
    Mpc(mpc::MpcArgs),
    /// The supervisor of a launch file as a process of its own (what `fonav-supervisor` runs;
    /// `fonav chaos --kill supervisor` starts it this way).
    Supervisor {
        /// The launch file.
        #[arg(long)]
        launch: std::path::PathBuf,
    },
}

/// Runs the service until it is done or stopped.
pub fn run(cmd: &NodeCommand) -> Result<(), CliError> {
    iceoryx2::prelude::set_log_level(iceoryx2::prelude::LogLevel::Error);
    match cmd {
        NodeCommand::World(a) => fonav_world::run(a).map(|_| ()).map_err(CliError::from),
        NodeCommand::Ros2(a) => fonav_ros2::run(a).map(|_| ()).map_err(CliError::from),
        NodeCommand::Link(a) => fonav_link::run(a).map(|_| ()).map_err(CliError::from),
        NodeCommand::Predictor(a) => predictor::run(a).map_err(CliError::from),
        NodeCommand::Grouper(a) => grouper::run(a).map_err(CliError::from),
        NodeCommand::Mpc(a) => mpc::run(a).map_err(CliError::from),
        NodeCommand::Supervisor { launch } => {
            let spec = fonav_supervisor::LaunchSpec::load(launch)
                .map_err(|e| CliError::Usage(format!("--launch: {e}")))?;
            match fonav_supervisor::serve(spec) {
                0 => Ok(()),
                code => std::process::exit(code),
            }
        }
    }
}
