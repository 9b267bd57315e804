//! [`EnergyPredictor`]: the learned predictor in-process — [`MapInference`] into a buffer it
//! owns, then [`MapSampler`] on that buffer.

use super::inference::MapInference;
use super::model::Model;
use super::sampler::MapSampler;
use crate::error::Result;
use fonav_rt_config::PredictorConfig;
use fonav_shared_types::raster::Grid;
use fonav_shared_types::{MapStack, PersonMaps, Prediction, Predictor, StaticMap, Track};
use glam::DVec2;
use hdrhistogram::Histogram;
use std::path::Path;

/// The learned predictor. Buffers grow to the largest crowd seen and are then reused, so a
/// warm tick allocates nothing of its own.
pub struct EnergyPredictor {
    name: String,
    inference: MapInference,
    sampler: MapSampler,
    threshold_ratio: f64,
    people: Vec<PersonMaps>,
    maps: Vec<f32>,
    failures: u64,
}

impl std::fmt::Debug for EnergyPredictor {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("EnergyPredictor")
            .field("name", &self.name)
            .field("inference", &self.inference)
            .finish_non_exhaustive()
    }
}

impl EnergyPredictor {
    /// Loads `onnx` for `map`, checked against `[predictor]` and a horizon of `horizon` steps
    /// of `tick_s` seconds; samples are drawn from a ChaCha8 generator seeded with `seed`.
    pub fn load(
        onnx: &Path,
        cfg: &PredictorConfig,
        horizon: usize,
        tick_s: f64,
        map: StaticMap,
        seed: u64,
    ) -> Result<Self> {
        let inference = MapInference::load(onnx, cfg, horizon, tick_s, map)?;
        Ok(Self {
            name: inference.model().meta.loss.clone(),
            inference,
            sampler: MapSampler::new(cfg.samples_per_map, seed),
            threshold_ratio: cfg.threshold_ratio,
            people: Vec::new(),
            maps: Vec::new(),
            failures: 0,
        })
    }

    /// The loaded model.
    pub fn model(&self) -> &Model {
        self.inference.model()
    }

    /// ONNX Runtime time per person per call, microseconds (the 3 ms budget's figure).
    pub fn inference_histogram(&self) -> &Histogram<u64> {
        self.inference.inference_histogram()
    }

    /// Ticks whose inference failed (their people fell back to constant velocity).
    pub fn failures(&self) -> u64 {
        self.failures
    }

    /// Runs the network for `histories` (each oldest first, last = now) and writes each
    /// person's `horizon` probability maps (person-major, then step, then row-major pixels)
    /// into `maps`, returning the crop grids. Every history must be non-empty and finite.
    pub fn probability_maps(
        &mut self,
        histories: &[&[DVec2]],
        horizon: usize,
        maps: &mut Vec<f32>,
    ) -> Result<Vec<Grid>> {
        let grids = self.inference.prepare_all(histories)?;
        let (steps, hw) = (self.inference.maps_per_person(), self.inference.map_len());
        self.maps.resize(self.inference.output_len(), 0.0);
        self.inference
            .run_into(horizon, self.threshold_ratio, &mut self.maps)?;
        maps.clear();
        for person in 0..histories.len() {
            let at = person * steps * hw;
            maps.extend_from_slice(&self.maps[at..at + horizon * hw]);
        }
        Ok(grids)
    }
}

impl Predictor for EnergyPredictor {
    fn name(&self) -> &str {
        &self.name
    }

    fn predict(&mut self, tracks: &[Track], horizon: usize, out: &mut Prediction) {
        self.inference.prepare(tracks, &mut self.people);
        self.maps.resize(self.inference.output_len(), 0.0);
        if let Err(e) = self
            .inference
            .run_into(horizon, self.threshold_ratio, &mut self.maps)
        {
            // A failed call must not leave the MPC blind: constant velocity for this tick.
            self.failures += 1;
            tracing::error!("predictor {}: {e}; constant velocity this tick", self.name);
            for p in &mut self.people {
                *p = p.without_maps();
            }
        }
        let stack = MapStack {
            maps: &self.maps,
            maps_per_person: self.inference.maps_per_person(),
            map_len: self.inference.map_len(),
        };
        self.sampler
            .sample(tracks, &self.people, stack, horizon, out);
    }
}
