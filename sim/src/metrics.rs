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
    let clearance_static_m = positions
        .iter()
        .map(|p| clearance_map.obstacle_distance(*p))
        .fold(f64::INFINITY, f64::min);
    // The authors measure deviation to the sample points, not to the polyline between them.
    let deviations: Vec<f64> = positions
        .iter()
        .map(|p| {
            task.reference
                .iter()
                .map(|r| r.position.distance(*p))
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    let deviation_mean_m = deviations.iter().sum::<f64>() / deviations.len().max(1) as f64;
    let deviation_max_m = deviations.iter().copied().fold(0.0, f64::max);
    // After each tick, against the people's new positions (poses[t] pairs with people[t]).
    let clearance_dynamic_m = positions
        .iter()
        .enumerate()
        .skip(1)
        .filter_map(|(t, p)| {
            record
                .people
                .get(t)?
                .iter()
                .map(|h| DVec2::from(*h).distance(*p))
                .reduce(f64::min)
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
    /// Predictor time per person (one tick's call over its people), 99th percentile, s.
    #[serde(default)]
    pub predict_per_person_p99_s: Option<f64>,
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
    let pct = |end: EndReason| {
        100.0 * records.iter().filter(|r| r.end == end).count() as f64 / runs.max(1) as f64
    };
    let successful: Vec<&RobotMetrics> = records
        .iter()
        .zip(metrics)
        .filter(|(r, _)| r.end == EndReason::Success)
        .flat_map(|(_, m)| m.iter())
        .collect();
    let all: Vec<&RobotMetrics> = metrics.iter().flatten().collect();
    let of = |set: &[&RobotMetrics], f: fn(&RobotMetrics) -> f64| {
        set.iter().map(|m| f(m)).collect::<Vec<f64>>()
    };
    let pooled: Vec<f64> = successful
        .iter()
        .flat_map(|m| [m.deviation_mean_m, m.deviation_max_m])
        .collect();
    let run_means = of(&successful, |m| m.deviation_mean_m);
    let dynamic: Vec<f64> = all.iter().filter_map(|m| m.clearance_dynamic_m).collect();
    // Drop each run's first warm-up ticks (all robots of a tick share it).
    let solve: Vec<f64> = timings
        .iter()
        .flat_map(|t| {
            t.solve_s
                .iter()
                .skip(warmup_ticks * robots_per_run)
                .copied()
        })
        .collect();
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
        predict_per_person_p99_s: quantile(
            &timings
                .iter()
                .flat_map(|t| t.predict_per_person_s.iter().skip(warmup_ticks).copied())
                .collect::<Vec<_>>(),
            0.99,
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::episode::RobotTrace;
    use fonav_shared_types::geometry::Polygon;
    use fonav_shared_types::{Command, Pose, ReferenceSample};
    use std::collections::BTreeMap;

    #[test]
    fn second_differences_of_squares_are_two() {
        assert_eq!(second_difference_mean(&[0.0, 1.0, 4.0, 9.0]), 2.0);
        assert_eq!(second_difference_mean(&[1.0, 1.0]), 0.0);
    }

    #[test]
    fn quantile_is_nearest_rank() {
        let v: Vec<f64> = (1..=100).map(f64::from).collect();
        assert_eq!(quantile(&v, 0.99), Some(99.0));
        assert_eq!(quantile(&v, 1.0), Some(100.0));
        assert_eq!(quantile(&[], 0.5), None);
    }

    fn straight_run() -> (EpisodeRecord, RobotTask, StaticMap) {
        // Robot along y = 0.1 from x = 0 to 2 past a reference on y = 0 sampled at x = 0, 1, 2;
        // a person stands at (1, 1); a box [0, 2]×[−2, −1] lies below the path.
        let poses: Vec<Pose> = (0..=4)
            .map(|i| Pose::new(0.5 * f64::from(i), 0.1, 0.0))
            .collect();
        let commands = vec![
            Command::new(0.0, 0.0),
            Command::new(1.0, 0.1),
            Command::new(1.0, 0.0),
            Command::new(0.0, 0.0),
        ];
        let record = EpisodeRecord {
            run: 0,
            seed: 0,
            end: EndReason::Success,
            collision: None,
            ticks: 4,
            robots: vec![RobotTrace {
                poses,
                commands,
                completed_at: Some(4),
                outcomes: BTreeMap::new(),
                start_tick: 0,
            }],
            people: vec![vec![[1.0, 1.0]]; 5],
            people_appear: vec![],
        };
        let reference = (0..3)
            .map(|i| ReferenceSample {
                position: DVec2::new(f64::from(i), 0.0),
                heading: 0.0,
                target_node: 1,
            })
            .collect();
        let task = RobotTask {
            robot_id: 0,
            route: vec![DVec2::ZERO, DVec2::new(2.0, 0.0)],
            reference,
            goal: Pose::new(2.0, 0.0, 0.0),
        };
        let map = StaticMap {
            name: "t".into(),
            boundary: Polygon::rectangle(DVec2::splat(-5.0), DVec2::splat(5.0)).unwrap(),
            obstacles: vec![
                Polygon::rectangle(DVec2::new(0.0, -2.0), DVec2::new(2.0, -1.0)).unwrap(),
            ],
        };
        (record, task, map)
    }

    #[test]
    fn robot_metrics_by_hand() {
        let (record, task, map) = straight_run();
        let m = robot_metrics(&record, 0, &task, &map, 0.2, 0.1);
        // v = [0, 1, 1, 0]: Δ² = [−1, −1] → 1; ω = [0, .1, 0, 0]: Δ² = [−.2, .1] → .15.
        assert!((m.smoothness_lin - 1.0).abs() < 1e-12);
        assert!((m.smoothness_ang - 0.15).abs() < 1e-12);
        // 1.1 m above the box all the way.
        assert!((m.clearance_static_m - 1.1).abs() < 1e-12);
        // Nearest sample points: x = 0, .5, 1, 1.5, 2 → 0.1, √0.26, 0.1, √0.26, 0.1.
        let s = 0.26f64.sqrt();
        assert!((m.deviation_mean_m - (0.3 + 2.0 * s) / 5.0).abs() < 1e-12);
        assert!((m.deviation_max_m - s).abs() < 1e-12);
        // Closest to the person at (1, 0.1): 0.9 m.
        assert!((m.clearance_dynamic_m.unwrap() - 0.9).abs() < 1e-12);
        // Two of the four commands are below 0.1 m/s.
        assert!((m.stopped_s - 0.4).abs() < 1e-12);
    }

    #[test]
    fn summary_pools_deviation_pairs_as_the_authors() {
        let (record, task, map) = straight_run();
        let m = robot_metrics(&record, 0, &task, &map, 0.2, 0.1);
        let mut failed = record.clone();
        failed.end = EndReason::Collision;
        let timing = EpisodeTiming {
            solve_s: vec![1.0; 10],
            predict_s: vec![],
            predict_per_person_s: vec![],
        };
        let s = summarise(
            &[record, failed],
            &[vec![m.clone()], vec![m.clone()]],
            &[timing.clone(), timing],
            1,
            5,
        );
        assert_eq!(
            (s.success_pct, s.collision_pct, s.timeout_pct),
            (50.0, 50.0, 0.0)
        );
        // Pooled [mean, max] of the one successful run.
        let pair = [m.deviation_mean_m, m.deviation_max_m];
        assert!((s.deviation_mean_m.unwrap() - (pair[0] + pair[1]) / 2.0).abs() < 1e-12);
        assert!((s.deviation_std_m.unwrap() - (pair[1] - pair[0]) / 2.0).abs() < 1e-12);
        assert_eq!(s.deviation_max_m, Some(pair[1]));
        // Dynamic clearance over all runs; 5 warm-up ticks dropped from each run's 10.
        assert!((s.clearance_dynamic_m.unwrap() - 0.9).abs() < 1e-12);
        assert_eq!(s.solve_mean_s, Some(1.0));
    }
}
