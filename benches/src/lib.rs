//! Benchmarks of fonav's MPC: its SCP/Clarabel solve per tick against OpEn's PANOC (the authors'
//! solver) on the same problems, recorded from real S1–S3 episodes.
//!
//! - [`record`]: run episodes with recording controllers; instances as JSON lines.
//! - [`gradient`]: the tick cost, its rate and hard-constraint mappings and adjoint gradients.
//! - [`panoc`]: the OpEn solve (PANOC inside the ALM/penalty loop, opengen's defaults).
//! - [`report`]: time distributions, cost gaps, outcome counts.

pub mod gradient;
pub mod panoc;
pub mod record;
pub mod report;

use fonav_mpc::{Instance, Mpc, MpcParams};
use panoc::PanocSettings;
use report::Row;
use std::time::Instant;

/// Errors of the benchmark tools (I/O, configuration, JSON).
pub type Error = Box<dyn std::error::Error + Send + Sync>;

/// Solves every instance with SCP (`Mpc::solve_instance`) and then PANOC, one after the other on
/// this thread, timing each; `progress(i)` is called after instance i.
pub fn compare(
    p: &MpcParams,
    instances: &[Instance],
    settings: &PanocSettings,
    mut progress: impl FnMut(usize),
) -> Vec<Row> {
    let mut mpc = Mpc::new(p.clone());
    let mut rows = Vec::with_capacity(instances.len());
    for (i, inst) in instances.iter().enumerate() {
        let t0 = Instant::now();
        let scp = mpc.solve_instance(inst);
        let scp_ms = t0.elapsed().as_secs_f64() * 1e3;
        let pan = panoc::solve(p, inst, settings);
        let mut warm = inst.warm.clone();
        fonav_mpc::scp::clamp_inputs(p, inst.last, &mut warm);
        rows.push(Row {
            scp_ms,
            panoc_ms: pan.time.as_secs_f64() * 1e3,
            scp_merit: panoc::merit_of(p, inst, &scp.u),
            panoc_merit: panoc::merit_of(p, inst, &pan.u),
            warm_merit: panoc::merit_of(p, inst, &warm),
            scp_outcome: scp.outcome,
            scp_qps: scp.qps,
            panoc_exit: pan.exit,
            panoc_outer: pan.outer,
            panoc_inner: pan.inner,
        });
        progress(i);
    }
    rows
}
