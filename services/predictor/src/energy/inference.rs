//! [`MapInference`]: the network half of the learned predictor. Turns a tick's tracks into input
//! tensors and runs one batched ONNX Runtime call whose output ORT writes straight into a
//! caller-given `f32` slice — a `Vec` in-process, the loaned shared-memory sample in the
//! predictor service — then converts that slice into probability maps in place. Nothing copies
//! a map stack between inference and the sampler.

use super::maps::to_probability_in_place;
use super::model::Model;
use crate::InputSpec;
use crate::error::{Error, Result};
use fonav_rt_config::PredictorConfig;
use fonav_shared_types::raster::Grid;
use fonav_shared_types::{PersonMaps, StaticMap, Track};
use glam::DVec2;
use hdrhistogram::Histogram;
use ort::memory::{AllocationDevice, AllocatorType, MemoryInfo, MemoryType};
use ort::session::IoBinding;
use ort::value::{Shape, Tensor, TensorRefMut};
use std::mem::MaybeUninit;
use std::path::Path;
use std::time::Instant;

/// The network half of the learned predictor (see the module docs). Its buffers grow to the
/// largest crowd seen and are then reused.
pub struct MapInference {
    model: Model,
    binding: IoBinding,
    cpu: MemoryInfo<'static>,
    spec: InputSpec,
    map: StaticMap,
    /// Metres per tick below which a history counts as standing.
    standing_step_m: f64,
    input: Vec<f32>,
    /// ONNX Runtime input tensors by batch size (made on first use, then reused).
    inputs: Vec<Option<Tensor<f32>>>,
    /// People fed to the network this tick.
    fed: usize,
    inference_us: Histogram<u64>,
    last_us: u64,
}

impl std::fmt::Debug for MapInference {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MapInference")
            .field("model", &self.model)
            .finish_non_exhaustive()
    }
}

impl MapInference {
    /// Loads `onnx` for `map`, checked against `[predictor]` and a horizon of `horizon` steps of
    /// `tick_s` seconds.
    pub fn load(
        onnx: &Path,
        cfg: &PredictorConfig,
        horizon: usize,
        tick_s: f64,
        map: StaticMap,
    ) -> Result<Self> {
        let model = Model::load(onnx, cfg, horizon)?;
        let ort_err = |e: ort::Error| Error::Inference(e.to_string());
        let binding = model.session.create_binding().map_err(ort_err)?;
        let cpu = MemoryInfo::new(
            AllocationDevice::CPU,
            0,
            AllocatorType::Device,
            MemoryType::Default,
        )
        .map_err(ort_err)?;
        Ok(Self {
            spec: InputSpec::from_config(cfg),
            model,
            binding,
            cpu,
            map,
            standing_step_m: cfg.standing_speed_m_s * tick_s,
            input: Vec::new(),
            inputs: Vec::new(),
            fed: 0,
            // 1 µs to 10 s, 3 significant digits.
            inference_us: Histogram::new_with_bounds(1, 10_000_000, 3).expect("valid bounds"),
            last_us: 0,
        })
    }

    /// The loaded model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// Maps per person in the output (the model's horizon, ≥ the configured one).
    pub fn maps_per_person(&self) -> usize {
        self.model.meta.horizon
    }

    /// Pixels per map.
    pub fn map_len(&self) -> usize {
        self.spec.crop_px * self.spec.crop_px
    }

    /// ONNX Runtime time per person per call, microseconds (the 3 ms budget's figure).
    pub fn inference_histogram(&self) -> &Histogram<u64> {
        &self.inference_us
    }

    /// ONNX Runtime time per person of the latest call, microseconds.
    pub fn last_per_person_us(&self) -> u64 {
        self.last_us
    }

    /// Decides for every track what the network does with it and writes the input tensors of
    /// the people it will run for; `people[i]` says what became of `tracks[i]`. Returns how
    /// many people [`run_into`](Self::run_into) will write maps for.
    pub fn prepare(&mut self, tracks: &[Track], people: &mut Vec<PersonMaps>) -> usize {
        people.clear();
        self.fed = 0;
        let len = self.spec.len();
        for t in tracks {
            if !usable(&self.map, &t.history) {
                tracing::warn!(
                    person = t.id,
                    "dropped from prediction: position not finite or off the map"
                );
                people.push(PersonMaps::Dropped);
                continue;
            }
            if standing(&t.history, self.spec.history, self.standing_step_m) {
                // Out of the network's training distribution (its walks never pause): its
                // maps for a standing person spread along the aisles and block goals nearby.
                people.push(PersonMaps::Standing);
                continue;
            }
            self.input.resize((self.fed + 1) * len, 0.0);
            let at = self.fed * len;
            match self
                .spec
                .write(&self.map, &t.history, &mut self.input[at..at + len])
            {
                Some(grid) => {
                    people.push(PersonMaps::Mapped(grid));
                    self.fed += 1;
                }
                None => people.push(PersonMaps::Dropped),
            }
        }
        self.fed
    }

    /// Like [`prepare`](Self::prepare) but feeds every history to the network, standing or not
    /// (for evaluating the network itself); returns the crop grids. Every history must be
    /// non-empty.
    pub fn prepare_all(&mut self, histories: &[&[DVec2]]) -> Result<Vec<Grid>> {
        let len = self.spec.len();
        self.input.resize(histories.len() * len, 0.0);
        let mut grids = Vec::with_capacity(histories.len());
        for (i, h) in histories.iter().enumerate() {
            let grid = self
                .spec
                .write(&self.map, h, &mut self.input[i * len..(i + 1) * len])
                .ok_or_else(|| Error::Inference(format!("history {i} is empty")))?;
            grids.push(grid);
        }
        self.fed = histories.len();
        Ok(grids)
    }

    /// Output length [`run_into`](Self::run_into) needs for the prepared people: person-major,
    /// then [`maps_per_person`](Self::maps_per_person) maps, then row-major pixels.
    pub fn output_len(&self) -> usize {
        self.fed * self.maps_per_person() * self.map_len()
    }

    /// Runs the network for the prepared people, ORT writing into `out` (exactly
    /// [`output_len`](Self::output_len) long), and turns the first `horizon` maps of each person
    /// into probability maps in place. On error `out` holds no usable maps.
    pub fn run_into(
        &mut self,
        horizon: usize,
        threshold_ratio: f64,
        out: &mut [f32],
    ) -> Result<()> {
        // SAFETY: `[f32]` and `[MaybeUninit<f32>]` have the same layout, and `infer` only writes.
        let uninit = unsafe { &mut *(std::ptr::from_mut(out) as *mut [MaybeUninit<f32>]) };
        self.infer(uninit)?;
        self.to_probabilities(horizon, threshold_ratio, out);
        Ok(())
    }

    /// Runs the network for the prepared people with ORT writing its output straight into `out`
    /// (exactly [`output_len`](Self::output_len) long; typically a loaned shared-memory sample).
    /// When it returns `Ok`, every element of `out` has been written.
    pub fn infer(&mut self, out: &mut [MaybeUninit<f32>]) -> Result<()> {
        let k = self.fed;
        if k == 0 {
            return Ok(());
        }
        if out.len() != self.output_len() {
            return Err(Error::Inference(format!(
                "output buffer holds {} values, the model writes {}",
                out.len(),
                self.output_len()
            )));
        }
        let (c, n, steps) = (
            self.spec.channels(),
            self.spec.crop_px,
            self.maps_per_person(),
        );
        let ort_err = |e: ort::Error| Error::Inference(e.to_string());
        let t0 = Instant::now();
        let in_shape = Shape::new([k as i64, c as i64, n as i64, n as i64]);
        let out_shape = Shape::new([k as i64, steps as i64, n as i64, n as i64]);
        // The input is an owned tensor per batch size, made once: ort 2.0.0-rc.15 deadlocks
        // binding a borrowed input (its aliasing guard re-enters its own lock).
        if self.inputs.len() <= k {
            self.inputs.resize_with(k + 1, || None);
        }
        let len = k * c * n * n;
        if self.inputs[k].is_none() {
            let t = Tensor::from_array((in_shape, vec![0.0f32; len])).map_err(ort_err)?;
            self.inputs[k] = Some(t);
        }
        let input = self.inputs[k].as_mut().expect("made above");
        input
            .extract_tensor_mut()
            .1
            .copy_from_slice(&self.input[..len]);
        // SAFETY: the output tensor views `out`, which outlives the call below and has exactly
        // the shape's element count (checked above); ORT is its only writer during the call.
        let output = unsafe {
            TensorRefMut::<f32>::from_raw(self.cpu.clone(), out.as_mut_ptr().cast(), out_shape)
                .map_err(ort_err)?
        };
        let m = &mut self.model;
        self.binding
            .bind_input(m.meta.input_name.as_str(), input)
            .map_err(ort_err)?;
        self.binding
            .bind_output(m.meta.output_name.as_str(), output)
            .map_err(ort_err)?;
        m.session.run_binding(&self.binding).map_err(ort_err)?;
        let per_person = t0.elapsed().as_micros() as u64 / k as u64;
        let _ = self.inference_us.record(per_person.max(1));
        self.last_us = per_person;
        Ok(())
    }

    /// Turns the first `horizon` output maps of each prepared person in `out` (as written by
    /// [`infer`](Self::infer)) into probability maps, in place.
    pub fn to_probabilities(&self, horizon: usize, threshold_ratio: f64, out: &mut [f32]) {
        let (steps, hw) = (self.maps_per_person(), self.map_len());
        for person in 0..self.fed {
            for step in 0..horizon.min(steps) {
                let at = (person * steps + step) * hw;
                to_probability_in_place(self.model.kind, &mut out[at..at + hw], threshold_ratio);
            }
        }
    }
}

/// True when the last `n` positions moved less than `step_m` per tick on average.
pub(crate) fn standing(h: &[DVec2], n: usize, step_m: f64) -> bool {
    let recent = &h[h.len().saturating_sub(n)..];
    recent.len() >= 2
        && recent[0].distance(recent[recent.len() - 1]) < step_m * (recent.len() - 1) as f64
}

/// A person the network can be given: a non-empty, finite history whose current position lies
/// on the map.
pub(crate) fn usable(map: &StaticMap, h: &[DVec2]) -> bool {
    h.last().is_some_and(|now| map.boundary.contains(*now)) && h.iter().all(|p| p.is_finite())
}
