//! Why the harness could not wire an episode.

/// Errors of the harness: bad configuration input or a learned predictor that cannot start.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A `--set` override that is not `KEY=VALUE`.
    #[error("--set `{0}`: expected KEY=VALUE, e.g. mpc.q_rpd=3")]
    BadSet(String),
    /// The configuration layers do not build.
    #[error(transparent)]
    Config(#[from] fonav_rt_config::Error),
    /// The learned predictor could not load its model.
    #[error(transparent)]
    Predictor(#[from] fonav_predictor::Error),
    /// A tick recorder was asked of a controller that is not the MPC.
    #[error("only the MPC records its ticks, not {0}")]
    RecorderNeedsMpc(&'static str),
}
