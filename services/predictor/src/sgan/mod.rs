//! MPC-SGAN's predictor: a Social-GAN-style generator (LSTM encoder of the past displacements,
//! no pooling, gaussian noise, LSTM decoder; `tools/train/fonav_train/sgan.py`) in ONNX Runtime.
//! Each tick it draws `predictor.sgan_samples` noise vectors per person from a seeded ChaCha8
//! generator, runs every person in one batched call, and gives each step's predicted positions
//! to CGF as samples, as nCVM's are. It predicts the full horizon at the tick rate (4 s), not
//! the authors' 2.6 s padded to 20 steps.

pub mod model;

pub use model::{SCHEMA, SganMetadata};

use crate::batch::{BatchedRun, Port};
use crate::energy::inference::{standing, usable};
use crate::energy::model::open_session;
use crate::error::Result;
use fonav_rt_config::PredictorConfig;
use fonav_shared_types::{Prediction, Predictor, StaticMap, Track};
use glam::DVec2;
use hdrhistogram::Histogram;
use ort::session::Session;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use std::path::{Path, PathBuf};

/// The MPC-SGAN predictor (see the module docs). Buffers grow to the largest crowd seen and are
/// then reused.
pub struct SganPredictor {
    path: PathBuf,
    meta: SganMetadata,
    session: Session,
    run: BatchedRun,
    samples: usize,
    rng: ChaCha8Rng,
    map: StaticMap,
    standing_step_m: f64,
    /// Per track: fed to the network (else standing, or dropped when `None`).
    people: Vec<Option<bool>>,
    displacements: Vec<f32>,
    noise: Vec<f32>,
    output: Vec<f32>,
    failures: u64,
}

impl std::fmt::Debug for SganPredictor {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SganPredictor")
            .field("path", &self.path)
            .field("samples", &self.samples)
            .finish_non_exhaustive()
    }
}

impl SganPredictor {
    /// Loads `onnx` for `map`, checked against `[predictor]` and a horizon of `horizon` steps of
    /// `tick_s` seconds; the noise comes from a ChaCha8 generator seeded with `seed`.
    pub fn load(
        onnx: &Path,
        cfg: &PredictorConfig,
        horizon: usize,
        tick_s: f64,
        map: StaticMap,
        seed: u64,
    ) -> Result<Self> {
        let meta = model::read_metadata(onnx, cfg, horizon, tick_s)?;
        let session = open_session(onnx, cfg)?;
        let s = cfg.sgan_samples as i64;
        let inputs = vec![
            Port {
                name: meta.input_names[0].clone(),
                dims: vec![meta.history as i64 - 1, 2],
            },
            Port {
                name: meta.input_names[1].clone(),
                dims: vec![s, meta.noise_dim as i64],
            },
        ];
        let output = Port {
            name: meta.output_name.clone(),
            dims: vec![s, meta.horizon as i64, 2],
        };
        let run = BatchedRun::new(&session, onnx, inputs, output)?;
        Ok(Self {
            path: onnx.to_path_buf(),
            meta,
            session,
            run,
            samples: cfg.sgan_samples,
            rng: ChaCha8Rng::seed_from_u64(seed),
            map,
            standing_step_m: cfg.standing_speed_m_s * tick_s,
            people: Vec::new(),
            displacements: Vec::new(),
            noise: Vec::new(),
            output: Vec::new(),
            failures: 0,
        })
    }

    /// The model's metadata.
    pub fn metadata(&self) -> &SganMetadata {
        &self.meta
    }

    /// Futures drawn per person and tick.
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// ONNX Runtime time per person per call, microseconds.
    pub fn inference_histogram(&self) -> &Histogram<u64> {
        self.run.inference_histogram()
    }

    /// Ticks whose inference failed (their people fell back to constant velocity).
    pub fn failures(&self) -> u64 {
        self.failures
    }

    /// Writes the displacements and draws the noise of the people fed to the network.
    fn prepare(&mut self, tracks: &[Track]) -> usize {
        let h = self.meta.history;
        let per_noise = self.samples * self.meta.noise_dim;
        self.people.clear();
        let mut fed = 0;
        for t in tracks {
            if !usable(&self.map, &t.history) {
                self.people.push(None);
                continue;
            }
            if standing(&t.history, h, self.standing_step_m) {
                self.people.push(Some(false));
                continue;
            }
            self.people.push(Some(true));
            // The last `h` positions, front-padded with the oldest (zero displacements).
            let recent = &t.history[t.history.len().saturating_sub(h)..];
            let pad = h - recent.len();
            let at = |i: usize| recent[i.saturating_sub(pad)];
            self.displacements.resize((fed + 1) * (h - 1) * 2, 0.0);
            let d = &mut self.displacements[fed * (h - 1) * 2..];
            for i in 0..h - 1 {
                let step = at(i + 1) - at(i);
                d[2 * i] = step.x as f32;
                d[2 * i + 1] = step.y as f32;
            }
            self.noise.resize((fed + 1) * per_noise, 0.0);
            for z in &mut self.noise[fed * per_noise..] {
                *z = StandardNormal.sample(&mut self.rng);
            }
            fed += 1;
        }
        fed
    }
}

impl Predictor for SganPredictor {
    fn name(&self) -> &str {
        "sgan"
    }

    fn predict(&mut self, tracks: &[Track], horizon: usize, out: &mut Prediction) {
        let fed = self.prepare(tracks);
        self.output.resize(fed * self.run.output().len(), 0.0);
        let per_disp = (self.meta.history - 1) * 2;
        let per_noise = self.samples * self.meta.noise_dim;
        let ok = match self.run.run(
            &mut self.session,
            fed,
            &[
                &self.displacements[..fed * per_disp],
                &self.noise[..fed * per_noise],
            ],
            &mut self.output,
        ) {
            Ok(()) => true,
            Err(e) => {
                // A failed call must not leave the MPC blind: constant velocity for this tick.
                self.failures += 1;
                tracing::error!("predictor sgan: {e}; constant velocity this tick");
                false
            }
        };
        let (s_n, steps) = (self.samples, self.meta.horizon);
        out.ids.clear();
        out.samples.resize_with(tracks.len(), Vec::new);
        let mut slot = 0;
        for ((track, person), samples) in tracks.iter().zip(&self.people).zip(&mut out.samples) {
            out.ids.push(track.id);
            samples.resize_with(horizon, Vec::new);
            samples.iter_mut().for_each(Vec::clear);
            let Some(fed) = *person else { continue };
            let now = track.history[track.history.len() - 1];
            if !fed {
                samples
                    .iter_mut()
                    .for_each(|s| s.extend((0..s_n).map(|_| now)));
                continue;
            }
            for (k, s) in samples.iter_mut().enumerate() {
                if ok {
                    s.extend((0..s_n).map(|j| {
                        let at = ((slot * s_n + j) * steps + k) * 2;
                        let xy = &self.output[at..at + 2];
                        now + DVec2::new(f64::from(xy[0]), f64::from(xy[1]))
                    }));
                } else {
                    s.push(now + (k as f64 + 1.0) * track.last_step());
                }
            }
            slot += 1;
        }
    }
}

#[cfg(test)]
mod tests;
