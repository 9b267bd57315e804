//! One in-process point: `--eval-runs` lockstep episodes of the point's scenario through
//! `fonav eval`'s code (`AgentSpec::build` + `run_episode`, MPC + ENLL), one after the other on
//! this thread, timed per episode in wall and this thread's CPU time (ONNX Runtime runs on it
//! at `predictor.intra_threads = 1`, the default). Building the agents is left out.

use super::{Args, BoxResult};
use fonav_benches::scaling::EvalPoint;
use fonav_harness::{AgentSpec, ConfigLayers, ControllerKind, PredictorKind};
use fonav_shared_types::thread_cpu_ns;
use fonav_sim::{Scenario, run_episode, run_seed};
use std::time::Instant;

/// Runs the episodes and measures them.
pub fn measure(
    a: &Args,
    scenario: &Scenario,
    people: usize,
    robots: usize,
) -> BoxResult<EvalPoint> {
    let config = ConfigLayers::with_sets(&a.sets).build(Some(scenario))?;
    let mut spec = AgentSpec::new(ControllerKind::Mpc, PredictorKind::Enll);
    spec.model = a.model.clone();
    let (mut cpu_s, mut wall_s, mut ticks) = (0.0, 0.0, 0u64);
    let (mut predict_s, mut solve_s) = (0.0, 0.0);
    for r in 0..a.eval_runs {
        let seed = run_seed(a.seed, r);
        let mut agents = spec.build(scenario, &config, seed)?;
        let (w0, c0) = (Instant::now(), thread_cpu_ns());
        let ep = run_episode(scenario, &config, r, seed, &mut agents, None);
        cpu_s += thread_cpu_ns().saturating_sub(c0) as f64 * 1e-9;
        wall_s += w0.elapsed().as_secs_f64();
        ticks += ep.record.ticks;
        predict_s += ep.timing.predict_s.iter().sum::<f64>();
        solve_s += ep.timing.solve_s.iter().sum::<f64>();
    }
    let n = f64::from(a.eval_runs);
    let per_tick = |s: f64| s * 1e3 / ticks.max(1) as f64;
    Ok(EvalPoint {
        people,
        robots,
        episodes: a.eval_runs,
        ticks_per_episode: ticks as f64 / n,
        cpu_ms_per_episode: cpu_s * 1e3 / n,
        wall_ms_per_episode: wall_s * 1e3 / n,
        cpu_ms_per_tick: per_tick(cpu_s),
        predict_ms_per_tick: per_tick(predict_s),
        solve_ms_per_tick: per_tick(solve_s),
    })
}
