//! MPC-WTA's predictor (the authors' RA-L 2023 baseline): a convolutional multi-hypothesis
//! network trained with the evolving winner-takes-all loss (`tools/train/fonav_train/wta.py`).
//! It sees the U-Net's input crop ([`InputSpec`]) and gives, per future step, M world-metre
//! offsets from the person's current position; those M points are the step's samples for CGF,
//! as nCVM's are. One batched ONNX Runtime call per tick for every person; no randomness.

pub mod model;

pub use model::{HypothesesMetadata, SCHEMA};

use crate::InputSpec;
use crate::batch::{BatchedRun, Port};
use crate::energy::inference::{standing, usable};
use crate::energy::model::open_session;
use crate::error::Result;
use fonav_rt_config::PredictorConfig;
use fonav_shared_types::{Prediction, Predictor, StaticMap, Track};
use glam::DVec2;
use hdrhistogram::Histogram;
use ort::session::Session;
use std::path::{Path, PathBuf};

/// What a tick does with one track.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Person {
    /// No usable position: no samples.
    Dropped,
    /// Slower than `standing_speed_m_s`: kept in place (out of the training distribution, as for
    /// the U-Net).
    Standing,
    /// Fed to the network.
    Fed,
}

/// The MPC-WTA predictor (see the module docs). Buffers grow to the largest crowd seen and are
/// then reused.
pub struct WtaPredictor {
    path: PathBuf,
    meta: HypothesesMetadata,
    session: Session,
    run: BatchedRun,
    spec: InputSpec,
    map: StaticMap,
    standing_step_m: f64,
    people: Vec<Person>,
    input: Vec<f32>,
    output: Vec<f32>,
    failures: u64,
}

impl std::fmt::Debug for WtaPredictor {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("WtaPredictor")
            .field("path", &self.path)
            .field("hypotheses", &self.meta.hypotheses)
            .finish_non_exhaustive()
    }
}

impl WtaPredictor {
    /// Loads `onnx` for `map`, checked against `[predictor]` and a horizon of `horizon` steps of
    /// `tick_s` seconds.
    pub fn load(
        onnx: &Path,
        cfg: &PredictorConfig,
        horizon: usize,
        tick_s: f64,
        map: StaticMap,
    ) -> Result<Self> {
        let meta = model::read_metadata(onnx, cfg, horizon)?;
        let session = open_session(onnx, cfg)?;
        let spec = InputSpec::from_config(cfg);
        let n = spec.crop_px as i64;
        let input = Port {
            name: meta.input_name.clone(),
            dims: vec![spec.channels() as i64, n, n],
        };
        let output = Port {
            name: meta.output_name.clone(),
            dims: vec![meta.horizon as i64, meta.hypotheses as i64, 2],
        };
        let run = BatchedRun::new(&session, onnx, vec![input], output)?;
        Ok(Self {
            path: onnx.to_path_buf(),
            meta,
            session,
            run,
            spec,
            map,
            standing_step_m: cfg.standing_speed_m_s * tick_s,
            people: Vec::new(),
            input: Vec::new(),
            output: Vec::new(),
            failures: 0,
        })
    }

    /// The model's metadata.
    pub fn metadata(&self) -> &HypothesesMetadata {
        &self.meta
    }

    /// Hypotheses (samples) per person and step.
    pub fn hypotheses(&self) -> usize {
        self.meta.hypotheses
    }

    /// ONNX Runtime time per person per call, microseconds.
    pub fn inference_histogram(&self) -> &Histogram<u64> {
        self.run.inference_histogram()
    }

    /// Ticks whose inference failed (their people fell back to constant velocity).
    pub fn failures(&self) -> u64 {
        self.failures
    }

    /// Writes the input tensors of the tracks the network runs for; returns how many.
    fn prepare(&mut self, tracks: &[Track]) -> usize {
        self.people.clear();
        let len = self.spec.len();
        let mut fed = 0;
        for t in tracks {
            let person = if !usable(&self.map, &t.history) {
                Person::Dropped
            } else if standing(&t.history, self.spec.history, self.standing_step_m) {
                Person::Standing
            } else {
                self.input.resize((fed + 1) * len, 0.0);
                let at = fed * len;
                match self
                    .spec
                    .write(&self.map, &t.history, &mut self.input[at..at + len])
                {
                    Some(_) => {
                        fed += 1;
                        Person::Fed
                    }
                    None => Person::Dropped,
                }
            };
            self.people.push(person);
        }
        fed
    }
}

impl Predictor for WtaPredictor {
    fn name(&self) -> &str {
        "wta"
    }

    fn predict(&mut self, tracks: &[Track], horizon: usize, out: &mut Prediction) {
        let fed = self.prepare(tracks);
        self.output.resize(fed * self.run.output().len(), 0.0);
        let ok = match self
            .run
            .run(&mut self.session, fed, &[&self.input], &mut self.output)
        {
            Ok(()) => true,
            Err(e) => {
                // A failed call must not leave the MPC blind: constant velocity for this tick.
                self.failures += 1;
                tracing::error!("predictor wta: {e}; constant velocity this tick");
                false
            }
        };
        let (steps, m) = (self.meta.horizon, self.meta.hypotheses);
        out.ids.clear();
        out.samples.resize_with(tracks.len(), Vec::new);
        let mut slot = 0;
        for ((track, person), samples) in tracks.iter().zip(&self.people).zip(&mut out.samples) {
            out.ids.push(track.id);
            samples.resize_with(horizon, Vec::new);
            samples.iter_mut().for_each(Vec::clear);
            let h = &track.history;
            match person {
                Person::Dropped => {}
                Person::Standing => {
                    let now = h[h.len() - 1];
                    samples
                        .iter_mut()
                        .for_each(|s| s.extend((0..m).map(|_| now)));
                }
                Person::Fed if ok => {
                    let now = h[h.len() - 1];
                    for (k, s) in samples.iter_mut().enumerate() {
                        let at = (slot * steps + k) * m * 2;
                        s.extend(
                            self.output[at..at + m * 2]
                                .chunks_exact(2)
                                .map(|xy| now + DVec2::new(f64::from(xy[0]), f64::from(xy[1]))),
                        );
                    }
                    slot += 1;
                }
                Person::Fed => {
                    let now = h[h.len() - 1];
                    let d = track.last_step();
                    for (k, s) in samples.iter_mut().enumerate() {
                        s.push(now + (k as f64 + 1.0) * d);
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests;
