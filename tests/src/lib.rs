//! Helpers for fonav's cross-crate tests (the tests themselves live in `tests/tests/`).

use fonav_baselines::{Rpp, RppParams};
use fonav_predictor::NoPrediction;
use fonav_rt_config::Config;
use fonav_shared_types::Controller;
use fonav_sim::{Agents, Scenario};

/// RPP on every robot of `scenario`, without a predictor.
pub fn rpp_agents(scenario: &Scenario, config: &Config) -> Agents<'static> {
    Agents {
        controllers: (0..scenario.file.robots.len())
            .map(|_| Box::new(Rpp::new(config, RppParams::default())) as Box<dyn Controller>)
            .collect(),
        predictor: Box::new(NoPrediction),
        grouper: None,
    }
}

/// The configuration a scenario was published with.
pub fn scenario_config(scenario: &Scenario) -> Config {
    let mut b = Config::builder();
    if let Some(p) = &scenario.file.preset {
        b = b.preset(p);
    }
    b.build().expect("built-in presets are valid")
}

/// The MPC on every robot, CVM predictions grouped by CGF (or none when `predict` is false).
pub fn mpc_agents(scenario: &Scenario, config: &Config, predict: bool) -> Agents<'static> {
    use fonav_mpc::{Mpc, MpcParams};
    Agents {
        controllers: (0..scenario.file.robots.len())
            .map(|_| Box::new(Mpc::new(MpcParams::from_config(config))) as Box<dyn Controller>)
            .collect(),
        predictor: if predict {
            Box::new(fonav_predictor::ConstantVelocity)
        } else {
            Box::new(NoPrediction)
        },
        grouper: predict.then(|| {
            Box::new(fonav_grouper::Cgf::new(
                &config.cgf,
                config.pedestrian.radius_m.get(),
            )) as Box<dyn fonav_shared_types::Grouper>
        }),
    }
}
