//! Benchmarks of fonav's MPC: its SCP/Clarabel solve per tick against OpEn's PANOC (the authors'
//! solver) on the same problems, recorded from real S1–S3 episodes.
//!
//! - [`record`]: run episodes with recording controllers; instances as JSON lines.
//! - [`report`]: time distributions, cost gaps, outcome counts.
//! - [`scaling`]: how a tick's cost grows with people and robots (tables, PNG).

#![deny(missing_docs)]

pub mod record;
pub mod report;
pub mod scaling;

use fonav_mpc::{Instance, Mpc, MpcParams, PanocSettings};
use fonav_shared_types::thread_cpu_ns;
use report::Row;
use std::time::Instant;

/// Errors of the benchmark tools (I/O, configuration, JSON).
pub type Error = Box<dyn std::error::Error + Send + Sync>;

/// The shipped warehouse ENLL model that `[predictor]` picks, for the predictor benches: the
/// teacher, since the warehouse student is only a candidate (run it with `--model
/// services/predictor/models/candidates/warehouse-enll-student.onnx`).
pub fn warehouse_enll_model(cfg: &fonav_rt_config::PredictorConfig) -> std::path::PathBuf {
    let dir = fonav_predictor::energy::model_dir();
    fonav_predictor::energy::shipped_model(&dir, "warehouse", "enll", cfg)
}

/// Median of a few timings, ms.
fn median_ms(mut t: Vec<f64>) -> f64 {
    t.sort_by(f64::total_cmp);
    t[t.len() / 2]
}

/// Solves every instance with SCP (`Mpc::solve_instance`) and then PANOC, one after the other on
/// this thread, `repeat` times each (the median time is kept: on a shared machine a single
/// solve can be preempted); `progress(i)` is called after instance i.
pub fn compare(
    p: &MpcParams,
    instances: &[Instance],
    settings: &PanocSettings,
    repeat: usize,
    mut progress: impl FnMut(usize),
) -> Vec<Row> {
    let mut mpc = Mpc::new(p.clone());
    let mut rows = Vec::with_capacity(instances.len());
    for (i, inst) in instances.iter().enumerate() {
        let (mut scp_t, mut pan_t) = (Vec::new(), Vec::new());
        let (mut scp_c, mut pan_c) = (Vec::new(), Vec::new());
        let mut last = None;
        for _ in 0..repeat.max(1) {
            let (t0, c0) = (Instant::now(), thread_cpu_ns());
            let scp = mpc.solve_instance(inst);
            scp_t.push(t0.elapsed().as_secs_f64() * 1e3);
            let c1 = thread_cpu_ns();
            scp_c.push((c1 - c0) as f64 * 1e-6);
            let pan = inst.solve_panoc(p, settings);
            pan_t.push(pan.time.as_secs_f64() * 1e3);
            pan_c.push((thread_cpu_ns() - c1) as f64 * 1e-6);
            last = Some((scp, pan));
        }
        let Some((scp, pan)) = last else { continue };
        let (scp_ms, panoc_ms) = (median_ms(scp_t), median_ms(pan_t));
        let (scp_cpu_ms, panoc_cpu_ms) = (median_ms(scp_c), median_ms(pan_c));
        let mut warm = inst.warm.clone();
        fonav_mpc::clamp_inputs(p, inst.last, &mut warm);
        rows.push(Row {
            scp_ms,
            panoc_ms,
            scp_cpu_ms,
            panoc_cpu_ms,
            scp_merit: inst.merit(p, &scp.u),
            panoc_merit: inst.merit(p, &pan.u),
            warm_merit: inst.merit(p, &warm),
            scp_outcome: scp.outcome,
            scp_qps: scp.qps,
            scp_builds: scp.builds,
            panoc_exit: pan.exit,
            panoc_outer: pan.outer,
            panoc_inner: pan.inner,
        });
        progress(i);
    }
    rows
}
