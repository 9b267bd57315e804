//! Wires simulator and services together: builds the configuration for a scenario and the
//! controllers and predictor named on the command line.

use crate::error::CliError;
use fonav_baselines::{Dwa, DwaParams, Rpp, RppParams};
use fonav_grouper::Cgf;
use fonav_mpc::{Mpc, MpcParams};
use fonav_predictor::{ConstantVelocity, EnergyPredictor, NoPrediction, NoisyConstantVelocity};
use fonav_rt_config::Config;
use fonav_sim::{Agents, Scenario};
use std::path::{Path, PathBuf};

/// Controllers `fonav` can run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ControllerKind {
    /// Regulated Pure Pursuit, the paper's stop-and-wait baseline.
    Rpp,
    /// fonav's MPC (SCP on Clarabel) with CGF ellipses from the predictor.
    Mpc,
    /// The dynamic window approach (the paper's DWA-CVM baseline with `--predictor cvm`).
    Dwa,
}

impl ControllerKind {
    /// Name used in reports.
    pub fn name(self) -> &'static str {
        match self {
            Self::Rpp => "rpp",
            Self::Mpc => "mpc",
            Self::Dwa => "dwa",
        }
    }
}

/// Predictors `fonav` can run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum PredictorKind {
    /// No prediction: controllers see the people's current positions only.
    None,
    /// Constant velocity (last displacement).
    Cvm,
    /// Noisy constant velocity: 20 samples with N(0, 10°) heading noise (the paper's nCVM).
    Ncvm,
    /// The energy-based U-Net trained with ENLL (PELU output): the paper's method.
    Enll,
    /// The U-Net trained with the NLL loss.
    Nll,
    /// The U-Net trained with the KLD loss.
    Kld,
    /// The U-Net trained with binary cross-entropy.
    Bce,
}

impl PredictorKind {
    /// Name used in reports.
    pub fn name(self) -> &'static str {
        match self {
            Self::None => "none",
            Self::Cvm => "cvm",
            Self::Ncvm => "ncvm",
            Self::Enll => "enll",
            Self::Nll => "nll",
            Self::Kld => "kld",
            Self::Bce => "bce",
        }
    }

    /// The shipped model for `map`: `<model dir>/<map>-<loss>[-int8].onnx`.
    pub fn shipped_model(self, map: &str, quantized: bool) -> PathBuf {
        let suffix = if quantized { "-int8" } else { "" };
        fonav_predictor::energy::model_dir().join(format!("{map}-{}{suffix}.onnx", self.name()))
    }
}

/// How the configuration is put together from the command line.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct ConfigArgs {
    /// Configuration preset (default: the one the scenario was published with, else `default`).
    #[arg(long)]
    pub preset: Option<String>,
    /// A TOML configuration overlay (may be partial); repeatable, applied in order.
    #[arg(long = "config", value_name = "FILE")]
    pub configs: Vec<PathBuf>,
    /// Set one key, e.g. `--set mpc.q_rpd=3`; repeatable, applied last.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
}

impl ConfigArgs {
    /// The configuration for `scenario`: its preset (or `--preset`), then files, then `--set`s.
    pub fn build(&self, scenario: &Scenario) -> Result<Config, CliError> {
        let mut b = Config::builder();
        if let Some(p) = self.preset.as_deref().or(scenario.file.preset.as_deref()) {
            b = b.preset(p);
        }
        for f in &self.configs {
            b = b.file(f);
        }
        b = apply_sets(b, &self.sets)?;
        Ok(b.build()?)
    }
}

/// Applies `--set KEY=VALUE` overrides, in order, to a configuration builder.
pub fn apply_sets(
    mut b: fonav_rt_config::ConfigBuilder,
    sets: &[String],
) -> Result<fonav_rt_config::ConfigBuilder, CliError> {
    for s in sets {
        let (k, v) = s.split_once('=').ok_or_else(|| {
            CliError::Usage(format!("--set `{s}`: expected KEY=VALUE, e.g. mpc.q_rpd=3"))
        })?;
        b = b.set(k.trim(), v.trim());
    }
    Ok(b)
}

/// Fresh algorithms for one episode; `seed` drives the predictor's sampling. A learned
/// predictor loads `model` (default: the shipped model for the scenario's map).
pub fn agents(
    scenario: &Scenario,
    config: &Config,
    controller: ControllerKind,
    predictor: PredictorKind,
    model: Option<&Path>,
    seed: u64,
) -> Result<Agents<'static>, CliError> {
    let controllers = (0..scenario.file.robots.len())
        .map(|_| match controller {
            ControllerKind::Rpp => Box::new(Rpp::new(config, RppParams::default()))
                as Box<dyn fonav_shared_types::Controller>,
            ControllerKind::Mpc => Box::new(Mpc::new(MpcParams::from_config(config))),
            ControllerKind::Dwa => Box::new(Dwa::new(config, DwaParams::default())),
        })
        .collect();
    let grouped = predictor != PredictorKind::None;
    let predictor: Box<dyn fonav_shared_types::Predictor> = match predictor {
        PredictorKind::None => Box::new(NoPrediction),
        PredictorKind::Cvm => Box::new(ConstantVelocity),
        PredictorKind::Ncvm => {
            Box::new(NoisyConstantVelocity::from_config(&config.predictor, seed))
        }
        PredictorKind::Enll | PredictorKind::Nll | PredictorKind::Kld | PredictorKind::Bce => {
            let path = model.map_or_else(
                || predictor.shipped_model(&scenario.file.map, config.predictor.quantized),
                Path::to_path_buf,
            );
            Box::new(EnergyPredictor::load(
                &path,
                &config.predictor,
                config.timing.horizon_steps,
                config.timing.tick_s.get(),
                scenario.map.geometry.clone(),
                seed,
            )?)
        }
    };
    // Without predictions the forecast holds the people now (the episode's default); with them,
    // CGF turns the samples into ellipses.
    let grouper: Option<Box<dyn fonav_shared_types::Grouper>> = grouped.then(|| {
        Box::new(Cgf::new(&config.cgf, config.pedestrian.radius_m.get()))
            as Box<dyn fonav_shared_types::Grouper>
    });
    Ok(Agents {
        controllers,
        predictor,
        grouper,
    })
}
