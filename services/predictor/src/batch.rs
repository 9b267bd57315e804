//! [`BatchedRun`]: one batched ONNX Runtime call for a tick's people, with float inputs of fixed
//! per-person shapes and one float output that ORT writes straight into a caller's slice. The
//! sample-based learned predictors (MPC-WTA's hypotheses, SGAN's generator) run through it.
//! Input tensors are owned and made once per batch size (ort 2.0.0-rc.15 deadlocks binding a
//! borrowed input), so a warm tick allocates nothing.

use crate::error::{Error, Result};
use hdrhistogram::Histogram;
use ort::memory::{AllocationDevice, AllocatorType, MemoryInfo, MemoryType};
use ort::session::{IoBinding, Session};
use ort::value::{Shape, Tensor, TensorRefMut};
use std::path::Path;
use std::time::Instant;

/// A graph input or output: its name and its shape without the batch dimension.
#[derive(Debug, Clone, PartialEq)]
pub struct Port {
    /// Name in the graph.
    pub name: String,
    /// Dimensions after the batch one.
    pub dims: Vec<i64>,
}

impl Port {
    /// Values per person.
    pub fn len(&self) -> usize {
        self.dims.iter().product::<i64>().max(0) as usize
    }

    /// True when a person has no values.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    fn shape(&self, batch: usize) -> Shape {
        Shape::new(std::iter::once(batch as i64).chain(self.dims.iter().copied()))
    }
}

/// Runs a session for batches of people (see the module docs).
pub struct BatchedRun {
    binding: IoBinding,
    cpu: MemoryInfo<'static>,
    inputs: Vec<Port>,
    output: Port,
    /// Owned input tensors, by input and then by batch size.
    tensors: Vec<Vec<Option<Tensor<f32>>>>,
    inference_us: Histogram<u64>,
}

impl std::fmt::Debug for BatchedRun {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("BatchedRun")
            .field("inputs", &self.inputs)
            .field("output", &self.output)
            .finish_non_exhaustive()
    }
}

impl BatchedRun {
    /// Checks that `session` (loaded from `path`) has float `inputs` and `output` of these
    /// shapes (batch dimension dynamic or positive) and prepares to run it.
    pub fn new(session: &Session, path: &Path, inputs: Vec<Port>, output: Port) -> Result<Self> {
        for (outlets, port) in inputs
            .iter()
            .map(|p| (session.inputs(), p))
            .chain(std::iter::once((session.outputs(), &output)))
        {
            let shape = outlets
                .iter()
                .find(|o| o.name() == port.name.as_str())
                .and_then(|o| o.dtype().tensor_shape().map(|s| s.to_vec()));
            let ok = shape.as_ref().is_some_and(|s| {
                // -1: a dimension the graph leaves free (the batch; SGAN's sample count).
                s.len() == port.dims.len() + 1
                    && s[1..]
                        .iter()
                        .zip(&port.dims)
                        .all(|(g, d)| *g == -1 || g == d)
                    && (s[0] == -1 || s[0] > 0)
            });
            if !ok {
                return Err(Error::Mismatch {
                    path: path.to_path_buf(),
                    field: "graph",
                    found: format!("`{}` with shape {shape:?}", port.name),
                    expected: format!(
                        "a float tensor `{}` of shape [-1, {:?}] (-1: batch)",
                        port.name, port.dims
                    ),
                });
            }
        }
        let ort_err = |e: ort::Error| Error::Inference(e.to_string());
        let binding = session.create_binding().map_err(ort_err)?;
        let cpu = MemoryInfo::new(
            AllocationDevice::CPU,
            0,
            AllocatorType::Device,
            MemoryType::Default,
        )
        .map_err(ort_err)?;
        Ok(Self {
            binding,
            cpu,
            tensors: inputs.iter().map(|_| Vec::new()).collect(),
            inputs,
            output,
            // 1 µs to 10 s, 3 significant digits.
            inference_us: Histogram::new_with_bounds(1, 10_000_000, 3).expect("valid bounds"),
        })
    }

    /// The output port (values per person: `output().len()`).
    pub fn output(&self) -> &Port {
        &self.output
    }

    /// ONNX Runtime time per person per call, microseconds.
    pub fn inference_histogram(&self) -> &Histogram<u64> {
        &self.inference_us
    }

    /// Runs `batch` people: `inputs[i]` holds at least `batch × inputs()[i].len()` values,
    /// `out` exactly `batch × output().len()`.
    pub fn run(
        &mut self,
        session: &mut Session,
        batch: usize,
        inputs: &[&[f32]],
        out: &mut [f32],
    ) -> Result<()> {
        if batch == 0 {
            return Ok(());
        }
        let want = batch * self.output.len();
        if out.len() != want || inputs.len() != self.inputs.len() {
            return Err(Error::Inference(format!(
                "{} inputs and {} output values given, the model takes {} and writes {want}",
                inputs.len(),
                out.len(),
                self.inputs.len()
            )));
        }
        let ort_err = |e: ort::Error| Error::Inference(e.to_string());
        let t0 = Instant::now();
        for ((port, by_batch), data) in self.inputs.iter().zip(&mut self.tensors).zip(inputs) {
            let len = batch * port.len();
            if data.len() < len {
                return Err(Error::Inference(format!(
                    "input `{}` holds {} values, {batch} people need {len}",
                    port.name,
                    data.len()
                )));
            }
            if by_batch.len() <= batch {
                by_batch.resize_with(batch + 1, || None);
            }
            let tensor = match &mut by_batch[batch] {
                Some(t) => t,
                empty => empty.insert(
                    Tensor::from_array((port.shape(batch), vec![0.0f32; len])).map_err(ort_err)?,
                ),
            };
            tensor.extract_tensor_mut().1.copy_from_slice(&data[..len]);
            self.binding
                .bind_input(port.name.as_str(), &*tensor)
                .map_err(ort_err)?;
        }
        // SAFETY: the output tensor views `out`, which outlives the call below and has exactly
        // the shape's element count (checked above); ORT is its only writer during the call.
        let output = unsafe {
            TensorRefMut::<f32>::from_raw(
                self.cpu.clone(),
                out.as_mut_ptr().cast(),
                self.output.shape(batch),
            )
            .map_err(ort_err)?
        };
        self.binding
            .bind_output(self.output.name.as_str(), output)
            .map_err(ort_err)?;
        session.run_binding(&self.binding).map_err(ort_err)?;
        let per_person = t0.elapsed().as_micros() as u64 / batch as u64;
        let _ = self.inference_us.record(per_person.max(1));
        Ok(())
    }
}
