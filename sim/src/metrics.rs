//! The paper's evaluation metrics (§9 of the reference notes), computed from episode records:
//! per robot-run values, then the Table I summary over many runs.

use crate::episode::{EpisodeRecord, EpisodeTiming};
use crate::world::EndReason;
use fonav_shared_types::{RobotTask, StaticMap};
use glam::DVec2;
use serde::{Deserialize, Serialize};

/// Metrics of one robot in one episode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobotMetrics {
    /// mean |Δ²v| over the applied commands (not divided by ts², as the authors).
    pub smoothness_lin: f64,
    /// mean |Δ²ω| over the applied commands.
    pub smoothness_ang: f64,
    /// Minimum distance to any obstacle inflated by the robot radius (0 inside), metres.
    pub clearance_static_m: f64,
    /// Minimum centre distance to any person over the episode, metres (None without people).
    pub clearance_dynamic_m: Option<f64>,
    /// Mean distance to the nearest base-reference sample point, metres.
    pub deviation_mean_m: f64,
    /// Maximum distance to the nearest base-reference sample point, metres.
    pub deviation_max_m: f64,
    /// Time with |v| below the stop speed, seconds.
    pub stopped_s: f64,
}

/// mean |Δ²x| of a sequence (`np.mean(np.abs(np.diff(x, n=2)))`), 0 for fewer than 3 values.
pub fn second_difference_mean(x: &[f64]) -> f64 {
    if x.len() < 3 {
        return 0.0;
    }
    let sum: f64 = x.windows(3).map(|w| (w[2] - 2.0 * w[1] + w[0]).abs()).sum();
    sum / (x.len() - 2) as f64
}

/// Computes one robot's metrics. `clearance_map` is the map inflated by the robot radius.
pub fn robot_metrics(
    record: &EpisodeRecord,
    robot: usize,
    task: &RobotTask,
    clearance_map: &StaticMap,
    ts: f64,
    stop_speed: f64,
) -> RobotMetrics {
    let trace = &record.robots[robot];
    let v: Vec<f64> = trace.commands.iter().map(|c| c.v).collect();
    let w: Vec<f64> = trace.commands.iter().map(|c| c.omega).collect();
    let positions: Vec<DVec2> = trace.poses.iter().map(|p| p.position()).collect();
    let clearance_static_m = positions.iter().map(|p| clearance_map.obstacle_distance(*p)).fold(f64::INFINITY, f64::min);
    // The authors measure deviation to the sample points, not to the polyline between them.
    let deviations: Vec<f64> = positions
        .iter()
        .map(|p| task.reference.iter().map(|r| r.position.distance(*p)).fold(f64::INFINITY, f64::min))
        .collect();
    let deviation_mean_m = deviations.iter().sum::<f64>() / deviations.len().max(1) as f64;
    let deviation_max_m = deviations.iter().copied().fold(0.0, f64::max);
    // After each tick, against the people's new positions (poses[t] pairs with people[t]).
    let clearance_dynamic_m = positions
        .iter()
        .enumerate()
        .skip(1)
        .filter_map(|(t, p)| {
            record.people.get(t)?.iter().map(|h| DVec2::from(*h).distance(*p)).reduce(f64::min)
        })
        .reduce(f64::min);
    let stopped_s = v.iter().filter(|v| v.abs() < stop_speed).count() as f64 * ts;
    RobotMetrics {
        smoothness_lin: second_difference_mean(&v),
        smoothness_ang: second_difference_mean(&w),
        clearance_static_m,
        clearance_dynamic_m,
        deviation_mean_m,
        deviation_max_m,
        stopped_s,
    }
}

/// The Table I summary of an evaluation (keys as `fonav eval --json` prints them).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Runs evaluated.
    pub runs: usize,
    /// Share of runs where every robot completed, %.
    pub success_pct: f64,
    /// Share of runs ended by a collision, %.
    pub collision_pct: f64,
    /// Share of runs that timed out, %.
    pub timeout_pct: f64,
    /// Mean |Δ²v| over successful runs.
    pub smoothness_lin: Option<f64>,
    /// Mean |Δ²ω| over successful runs.
    pub smoothness_ang: Option<f64>,
    /// Static clearance, mean over successful runs, m.
    pub clearance_static_m: Option<f64>,
    /// Dynamic clearance, mean over all runs, m.
    pub clearance_dynamic_m: Option<f64>,
    /// Deviation mean of the pooled [mean, max] pairs of successful runs (the paper's value), m.
    pub deviation_mean_m: Option<f64>,
    /// Deviation std (ddof 0) of the pooled pairs (the paper's value), m.
    pub deviation_std_m: Option<f64>,
    /// Deviation max of the pooled pairs (the paper's value), m.
    pub deviation_max_m: Option<f64>,
    /// Mean of the per-run mean deviations (clean statistic), m.
    pub deviation_run_mean_m: Option<f64>,
    /// Std of the per-run mean deviations (clean statistic), m.
    pub deviation_run_std_m: Option<f64>,
    /// Minimum centre distance to any person over all runs, m.
    pub min_person_distance_m: Option<f64>,
    /// Mean time stopped per robot and run, s.
    pub stopped_mean_s: Option<f64>,
    /// Controller time per tick, mean, s (after the warm-up ticks of each run).
    pub solve_mean_s: Option<f64>,
    /// Controller time per tick, 99th percentile, s.
    pub solve_p99_s: Option<f64>,
    /// Controller time per tick, maximum, s.
    pub solve_max_s: Option<f64>,
}

fn mean(x: &[f64]) -> Option<f64> {
    (!x.is_empty()).then(|| x.iter().sum::<f64>() / x.len() as f64)
}

fn std0(x: &[f64]) -> Option<f64> {
    let m = mean(x)?;
    Some((x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / x.len() as f64).sqrt())
}

/// The `q`-quantile (nearest rank) of unsorted values.
pub fn quantile(values: &[f64], q: f64) -> Option<f64> {
    if values.is_empty() {
        return None;
    }
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let rank = ((q * v.len() as f64).ceil() as usize).clamp(1, v.len());
    Some(v[rank - 1])
}

/// Summarises runs: `metrics[run][robot]`, their records and timings.
pub fn summarise(
    records: &[EpisodeRecord],
    metrics: &[Vec<RobotMetrics>],
    timings: &[EpisodeTiming],
    robots_per_run: usize,
    warmup_ticks: usize,
) -> Summary {
    let runs = records.len();
    let pct = |end: EndReason| 100.0 * records.iter().filter(|r| r.end == end).count() as f64 / runs.max(1) as f64;
    let successful: Vec<&RobotMetrics> = records
        .iter()
        .zip(metrics)
        .filter(|(r, _)| r.end == EndReason::Success)
        .flat_map(|(_, m)| m.iter())
        .collect();
    let all: Vec<&RobotMetrics> = metrics.iter().flatten().collect();
    let of = |set: &[&RobotMetrics], f: fn(&RobotMetrics) -> f64| set.iter().map(|m| f(m)).collect::<Vec<f64>>();
    let pooled: Vec<f64> = successful.iter().flat_map(|m| [m.deviation_mean_m, m.deviation_max_m]).collect();
    let run_means = of(&successful, |m| m.deviation_mean_m);
    let dynamic: Vec<f64> = all.iter().filter_map(|m| m.clearance_dynamic_m).collect();
    // Drop each run's first warm-up ticks (all robots of a tick share it).
    let solve: Vec<f64> = timings.iter().flat_map(|t| t.solve_s.iter().skip(warmup_ticks * robots_per_run).copied()).collect();
    Summary {
        runs,
        success_pct: pct(EndReason::Success),
        collision_pct: pct(EndReason::Collision),
        timeout_pct: pct(EndReason::Timeout),
        smoothness_lin: mean(&of(&successful, |m| m.smoothness_lin)),
        smoothness_ang: mean(&of(&successful, |m| m.smoothness_ang)),
        clearance_static_m: mean(&of(&successful, |m| m.clearance_static_m)),
        clearance_dynamic_m: mean(&dynamic),
        deviation_mean_m: mean(&pooled),
        deviation_std_m: std0(&pooled),
        deviation_max_m: pooled.iter().copied().reduce(f64::max),
        deviation_run_mean_m: mean(&run_means),
        deviation_run_std_m: std0(&run_means),
        min_person_distance_m: dynamic.iter().copied().reduce(f64::min),
        stopped_mean_s: mean(&of(&all, |m| m.stopped_s)),
        solve_mean_s: mean(&solve),
        solve_p99_s: quantile(&solve, 0.99),
        solve_max_s: solve.iter().copied().reduce(f64::max),
    }
}
