//! [`EnergyPredictor`]: tracks → input tensors → one batched ONNX Runtime call → probability
//! maps → samples.

use super::maps::{sample, to_probability};
use super::model::Model;
use crate::InputSpec;
use crate::error::{Error, Result};
use fonav_rt_config::PredictorConfig;
use fonav_shared_types::raster::Grid;
use fonav_shared_types::{Prediction, Predictor, StaticMap, Track};
use glam::DVec2;
use hdrhistogram::Histogram;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::path::Path;
use std::time::Instant;

/// The learned predictor. Buffers grow to the largest crowd seen and are then reused, so a
/// warm tick allocates nothing of its own (ONNX Runtime's output comes from its arena).
pub struct EnergyPredictor {
    name: String,
    model: Model,
    spec: InputSpec,
    map: StaticMap,
    samples_per_map: usize,
    threshold_ratio: f64,
    /// Metres per tick below which a history counts as standing.
    standing_step_m: f64,
    rng: ChaCha8Rng,
    input: Vec<f32>,
    grids: Vec<Grid>,
    /// Indices (into the tick's tracks) of the people fed to the network.
    fed: Vec<usize>,
    prob: Vec<f32>,
    cdf: Vec<f64>,
    inference_us: Histogram<u64>,
    failures: u64,
}

impl std::fmt::Debug for EnergyPredictor {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("EnergyPredictor")
            .field("name", &self.name)
            .field("model", &self.model)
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
        let model = Model::load(onnx, cfg, horizon)?;
        Ok(Self {
            name: model.meta.loss.clone(),
            spec: InputSpec::from_config(cfg),
            model,
            map,
            samples_per_map: cfg.samples_per_map,
            threshold_ratio: cfg.threshold_ratio,
            standing_step_m: cfg.standing_speed_m_s * tick_s,
            rng: ChaCha8Rng::seed_from_u64(seed),
            input: Vec::new(),
            grids: Vec::new(),
            fed: Vec::new(),
            prob: Vec::new(),
            cdf: Vec::new(),
            // 1 µs to 10 s, 3 significant digits.
            inference_us: Histogram::new_with_bounds(1, 10_000_000, 3).expect("valid bounds"),
            failures: 0,
        })
    }

    /// The loaded model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// ONNX Runtime time per person per call, microseconds (the 3 ms budget's figure).
    pub fn inference_histogram(&self) -> &Histogram<u64> {
        &self.inference_us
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
        self.fed.clear();
        self.grids.clear();
        let len = self.spec.len();
        self.input.resize(histories.len() * len, 0.0);
        for (i, h) in histories.iter().enumerate() {
            let grid = self
                .spec
                .write(&self.map, h, &mut self.input[i * len..(i + 1) * len])
                .ok_or_else(|| Error::Inference(format!("history {i} is empty")))?;
            self.grids.push(grid);
        }
        let hw = self.spec.crop_px * self.spec.crop_px;
        maps.resize(histories.len() * horizon * hw, 0.0);
        self.run(histories.len(), horizon, |person, step, p| {
            let at = (person * horizon + step) * hw;
            maps[at..at + hw].copy_from_slice(p);
        })?;
        Ok(self.grids.clone())
    }

    /// One batched call for the first `k` tensors in `self.input`; `each(person, step, map)`
    /// sees every probability map.
    fn run(
        &mut self,
        k: usize,
        horizon: usize,
        mut each: impl FnMut(usize, usize, &[f32]),
    ) -> Result<()> {
        if k == 0 {
            return Ok(());
        }
        let (c, n) = (self.spec.channels(), self.spec.crop_px);
        let hw = n * n;
        let t0 = Instant::now();
        let input =
            ort::value::TensorRef::from_array_view(([k, c, n, n], &self.input[..k * c * hw]))
                .map_err(|e| Error::Inference(e.to_string()))?;
        let m = &mut self.model;
        let outputs = m
            .session
            .run(ort::inputs![m.meta.input_name.as_str() => input])
            .map_err(|e| Error::Inference(e.to_string()))?;
        let (_, energy) = outputs[m.meta.output_name.as_str()]
            .try_extract_tensor::<f32>()
            .map_err(|e| Error::Inference(e.to_string()))?;
        let per_person = t0.elapsed().as_micros() as u64 / k as u64;
        let _ = self.inference_us.record(per_person.max(1));
        let steps = m.meta.horizon;
        self.prob.resize(hw, 0.0);
        for person in 0..k {
            for step in 0..horizon {
                let at = (person * steps + step) * hw;
                to_probability(
                    m.kind,
                    &energy[at..at + hw],
                    &mut self.prob,
                    self.threshold_ratio,
                );
                each(person, step, &self.prob);
            }
        }
        Ok(())
    }
}

/// True when the last `n` positions moved less than `step_m` per tick on average.
fn standing(h: &[DVec2], n: usize, step_m: f64) -> bool {
    let recent = &h[h.len().saturating_sub(n)..];
    recent.len() >= 2
        && recent[0].distance(recent[recent.len() - 1]) < step_m * (recent.len() - 1) as f64
}

/// A person the network can be given: a non-empty, finite history whose current position lies
/// on the map.
fn usable(map: &StaticMap, h: &[DVec2]) -> bool {
    h.last().is_some_and(|now| map.boundary.contains(*now)) && h.iter().all(|p| p.is_finite())
}

impl Predictor for EnergyPredictor {
    fn name(&self) -> &str {
        &self.name
    }

    fn predict(&mut self, tracks: &[Track], horizon: usize, out: &mut Prediction) {
        out.ids.clear();
        out.samples.resize_with(tracks.len(), Vec::new);
        for (track, steps) in tracks.iter().zip(out.samples.iter_mut()) {
            out.ids.push(track.id);
            steps.resize_with(horizon, Vec::new);
            steps.iter_mut().for_each(Vec::clear);
        }
        self.fed.clear();
        let len = self.spec.len();
        for (i, t) in tracks.iter().enumerate() {
            if !usable(&self.map, &t.history) {
                tracing::warn!(
                    person = t.id,
                    "dropped from prediction: position not finite or off the map"
                );
                continue;
            }
            if standing(&t.history, self.spec.history, self.standing_step_m) {
                // Out of the network's training distribution (its walks never pause): its
                // maps for a standing person spread along the aisles and block goals nearby.
                // As many samples as a map gives: CGF weighs people by their sample counts.
                let now = t.history[t.history.len() - 1];
                let n = self.samples_per_map;
                out.samples[i]
                    .iter_mut()
                    .for_each(|s| s.extend((0..n).map(|_| now)));
                continue;
            }
            self.input.resize((self.fed.len() + 1) * len, 0.0);
            let at = self.fed.len() * len;
            let grid = self
                .spec
                .write(&self.map, &t.history, &mut self.input[at..at + len]);
            if let Some(grid) = grid {
                if self.grids.len() <= self.fed.len() {
                    self.grids.push(grid);
                } else {
                    self.grids[self.fed.len()] = grid;
                }
                self.fed.push(i);
            }
        }
        let fed = std::mem::take(&mut self.fed);
        let grids = std::mem::take(&mut self.grids);
        let (mut rng, mut cdf) = (self.rng.clone(), std::mem::take(&mut self.cdf));
        let n = self.samples_per_map;
        let result = self.run(fed.len(), horizon, |person, step, p| {
            let s = &mut out.samples[fed[person]][step];
            sample(p, &grids[person], n, &mut rng, &mut cdf, s);
        });
        self.rng = rng;
        (self.fed, self.grids, self.cdf) = (fed, grids, cdf);
        if let Err(e) = result {
            // A failed call must not leave the MPC blind: constant velocity for this tick.
            self.failures += 1;
            tracing::error!("predictor {}: {e}; constant velocity this tick", self.name);
            for &i in &self.fed {
                let h = &tracks[i].history;
                let now = h[h.len() - 1];
                let d = if h.len() > 1 {
                    now - h[h.len() - 2]
                } else {
                    DVec2::ZERO
                };
                for (k, s) in out.samples[i].iter_mut().enumerate() {
                    s.clear();
                    s.push(now + (k as f64 + 1.0) * d);
                }
            }
        }
    }
}
