//! The algorithms of one episode: a controller on every robot, a predictor and a grouper.

use crate::teb_mpc::TebMpc;
use crate::{ControllerKind, Error, PredictorKind};
use fonav_baselines::{Dwa, DwaParams, Rpp, RppParams};
use fonav_grouper::Cgf;
use fonav_mpc::{Mpc, MpcParams, Recorder};
use fonav_predictor::{
    ConstantVelocity, EnergyPredictor, NoPrediction, NoisyConstantVelocity, SganPredictor,
    WtaPredictor,
};
use fonav_rt_config::Config;
use fonav_safety::{Guarded, SafetyFilter};
use fonav_shared_types::{Controller, Grouper, Predictor};
use fonav_sim::{Agents, Scenario};
use std::path::PathBuf;

/// What runs in an episode: the controller of every robot and the predictor, with options.
#[derive(Debug, Clone)]
pub struct AgentSpec {
    /// Controller of every robot.
    pub controller: ControllerKind,
    /// Motion predictor; with one, CGF groups its samples into ellipses.
    pub predictor: PredictorKind,
    /// ONNX model of a learned predictor (`None`: the shipped model for the scenario's map).
    pub model: Option<PathBuf>,
    /// Where every MPC appends the problem of each tick it solves (the benchmarks' recordings).
    pub recorder: Option<Recorder>,
}

impl AgentSpec {
    /// `controller` on every robot with `predictor`, the shipped model and no recorder.
    pub fn new(controller: ControllerKind, predictor: PredictorKind) -> Self {
        Self {
            controller,
            predictor,
            model: None,
            recorder: None,
        }
    }

    /// Loads a learned predictor from `path` instead of the shipped model.
    pub fn with_model(mut self, path: impl Into<PathBuf>) -> Self {
        self.model = Some(path.into());
        self
    }

    /// Every MPC records its ticks into `recorder` (only for [`ControllerKind::Mpc`]).
    pub fn with_recorder(mut self, recorder: Recorder) -> Self {
        self.recorder = Some(recorder);
        self
    }

    /// Fresh algorithms for one episode of `scenario`; `seed` drives the predictor's sampling.
    pub fn build(
        &self,
        scenario: &Scenario,
        config: &Config,
        seed: u64,
    ) -> Result<Agents<'static>, Error> {
        if self.recorder.is_some() && self.controller != ControllerKind::Mpc {
            return Err(Error::RecorderNeedsMpc(self.controller.name()));
        }
        let controllers = (0..scenario.file.robots.len())
            .map(|_| self.controller(config))
            .collect();
        Ok(Agents {
            controllers,
            predictor: self.predictor(scenario, config, seed)?,
            grouper: self.grouper(config),
        })
    }

    fn controller(&self, config: &Config) -> Box<dyn Controller> {
        match self.controller {
            ControllerKind::Rpp => Box::new(Rpp::new(config, RppParams::default())),
            ControllerKind::Mpc => {
                let mut mpc = Mpc::new(MpcParams::from_config(config));
                if let Some(rec) = &self.recorder {
                    mpc = mpc.with_recorder(rec.clone());
                }
                Box::new(Guarded::new(mpc, SafetyFilter::from_config(config)))
            }
            ControllerKind::Dwa => Box::new(Dwa::new(config, DwaParams::default())),
            ControllerKind::TebMpc => Box::new(Guarded::new(
                TebMpc::new(config),
                SafetyFilter::from_config(config),
            )),
        }
    }

    fn predictor(
        &self,
        scenario: &Scenario,
        config: &Config,
        seed: u64,
    ) -> Result<Box<dyn Predictor>, Error> {
        // `--model`, else the shipped model of this kind for the map (learned kinds only).
        let path = || {
            self.model.clone().unwrap_or_else(|| {
                self.predictor
                    .shipped_model(&scenario.file.map, &config.predictor)
            })
        };
        Ok(match self.predictor {
            PredictorKind::None => Box::new(NoPrediction),
            PredictorKind::Cvm => Box::new(ConstantVelocity),
            PredictorKind::Ncvm => {
                Box::new(NoisyConstantVelocity::from_config(&config.predictor, seed))
            }
            PredictorKind::Enll | PredictorKind::Nll | PredictorKind::Kld | PredictorKind::Bce => {
                Box::new(EnergyPredictor::load(
                    &path(),
                    &config.predictor,
                    config.timing.horizon_steps,
                    config.timing.tick_s.get(),
                    scenario.map.geometry.clone(),
                    seed,
                )?)
            }
            PredictorKind::Wta => Box::new(WtaPredictor::load(
                &path(),
                &config.predictor,
                config.timing.horizon_steps,
                config.timing.tick_s.get(),
                scenario.map.geometry.clone(),
            )?),
            PredictorKind::Sgan => Box::new(SganPredictor::load(
                &path(),
                &config.predictor,
                config.timing.horizon_steps,
                config.timing.tick_s.get(),
                scenario.map.geometry.clone(),
                seed,
            )?),
        })
    }

    /// Without predictions the forecast holds the people now (the episode's default); with
    /// them, CGF turns the samples into ellipses.
    fn grouper(&self, config: &Config) -> Option<Box<dyn Grouper>> {
        (self.predictor != PredictorKind::None).then(|| {
            Box::new(Cgf::new(&config.cgf, config.pedestrian.radius_m.get())) as Box<dyn Grouper>
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::{Arc, Mutex};

    fn s2() -> (Scenario, Config) {
        let s = Scenario::load("s2").unwrap();
        let c = crate::ConfigLayers::default().build(Some(&s)).unwrap();
        (s, c)
    }

    #[test]
    fn one_controller_per_robot_and_a_grouper_only_with_predictions() {
        let (s, c) = s2();
        let none = AgentSpec::new(ControllerKind::Rpp, PredictorKind::None);
        let agents = none.build(&s, &c, 1).unwrap();
        assert_eq!(agents.controllers.len(), s.file.robots.len());
        assert!(agents.controllers.iter().all(|c| c.name() == "rpp"));
        assert!(agents.grouper.is_none());
        let cvm = AgentSpec::new(ControllerKind::Mpc, PredictorKind::Cvm);
        let agents = cvm.build(&s, &c, 1).unwrap();
        assert!(agents.controllers.iter().all(|c| c.name() == "mpc"));
        assert!(agents.grouper.is_some());
    }

    #[test]
    fn a_recorder_needs_the_mpc() {
        let (s, c) = s2();
        let rec: Recorder = Arc::new(Mutex::new(Vec::new()));
        let dwa = AgentSpec::new(ControllerKind::Dwa, PredictorKind::Cvm).with_recorder(rec);
        let Err(err) = dwa.build(&s, &c, 1) else {
            panic!("a DWA with a recorder was built");
        };
        assert_eq!(err.to_string(), "only the MPC records its ticks, not dwa");
    }

    #[test]
    fn a_missing_model_is_a_predictor_error() {
        let (s, c) = s2();
        let spec = AgentSpec::new(ControllerKind::Mpc, PredictorKind::Enll)
            .with_model("/nonexistent/model.onnx");
        assert!(matches!(spec.build(&s, &c, 1), Err(Error::Predictor(_))));
    }

    #[test]
    fn wta_and_sgan_load_the_shipped_warehouse_models() {
        let (s, c) = s2();
        for (kind, file) in [
            (PredictorKind::Wta, "warehouse-wta.onnx"),
            (PredictorKind::Sgan, "warehouse-sgan.onnx"),
        ] {
            let path = kind.shipped_model(&s.file.map, &c.predictor);
            assert_eq!(path.file_name().unwrap().to_string_lossy(), file);
            let agents = AgentSpec::new(ControllerKind::Mpc, kind)
                .build(&s, &c, 1)
                .unwrap();
            assert_eq!(agents.predictor.name(), kind.name());
            assert!(agents.grouper.is_some());
        }
    }
}
