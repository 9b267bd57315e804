//! The paper's evaluation metrics (§9 of the reference notes), computed from episode records:
//! per robot-run values, then the Table I summary over many runs; beside them the social
//! metrics (freezing, proxemic zones, efficiency ratios) and who was at fault in a collision.

mod collision;
mod social;
mod summary;
#[cfg(test)]
mod test_support;

pub use collision::{CollisionDetail, CollisionKind, collision_detail};
pub use social::{Zone, zone_of_gap};
pub use summary::{Summary, quantile, summarise};

use crate::episode::EpisodeRecord;
use fonav_rt_config::Config;
use fonav_shared_types::{RobotTask, StaticMap};
use glam::DVec2;
use serde::{Deserialize, Serialize};

/// The configuration values the metrics read, gathered once per evaluation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MetricParams {
    /// Tick length `ts`, seconds.
    pub tick_s: f64,
    /// Speed below which the robot counts as stopped, m/s.
    pub stop_speed: f64,
    /// Distance to the goal that counts as arrived, metres.
    pub goal_tolerance: f64,
    /// Robot body radius, metres.
    pub robot_radius: f64,
    /// Person body radius, metres.
    pub person_radius: f64,
    /// Closing speed above which a collision is the robot's fault, m/s.
    pub passive_speed: f64,
    /// The reference speed the route was planned for (`nominal_speed_ratio · v_max`), m/s.
    pub nominal_speed: f64,
}

impl MetricParams {
    /// The metric parameters of `config`.
    pub fn from_config(config: &Config) -> Self {
        Self {
            tick_s: config.timing.tick_s.get(),
            stop_speed: config.eval.stop_speed_m_s.get(),
            goal_tolerance: config.eval.goal_tolerance_m.get(),
            robot_radius: config.robot.radius_m.get(),
            person_radius: config.pedestrian.radius_m.get(),
            passive_speed: config.eval.passive_speed_m_s.get(),
            nominal_speed: config.robot.nominal_speed_ratio * config.robot.v_max_m_s.get(),
        }
    }
}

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
    /// Time with |v| below the stop speed after `start_tick` and away from the goal (farther
    /// than 3 goal tolerances after the tick), seconds.
    #[serde(default)]
    pub freezing_s: f64,
    /// Time from `start_tick` to completion ÷ the route length at the nominal speed (None if
    /// not completed).
    #[serde(default)]
    pub time_to_goal_ratio: Option<f64>,
    /// Driven path length ÷ the route length (None if not completed).
    #[serde(default)]
    pub path_length_ratio: Option<f64>,
    /// mean |Δ²v| / ts² over the applied commands, m/s³.
    #[serde(default)]
    pub jerk_lin: f64,
    /// Least gap between the robot's and a present person's body edges after tick 0, metres
    /// (negative in contact; None without people).
    #[serde(default)]
    pub min_person_gap_m: Option<f64>,
    /// Share of active ticks with the nearest person's gap in the intimate zone, % (None
    /// without people).
    #[serde(default)]
    pub intimate_time_pct: Option<f64>,
    /// Share of active ticks with the nearest person's gap in the personal zone, %.
    #[serde(default)]
    pub personal_time_pct: Option<f64>,
    /// Share of active ticks with the nearest person's gap in the social zone, %.
    #[serde(default)]
    pub social_time_pct: Option<f64>,
}

/// mean |Δ²x| of a sequence (`np.mean(np.abs(np.diff(x, n=2)))`), 0 for fewer than 3 values.
pub fn second_difference_mean(x: &[f64]) -> f64 {
    if x.len() < 3 {
        return 0.0;
    }
    let sum: f64 = x.windows(3).map(|w| (w[2] - 2.0 * w[1] + w[0]).abs()).sum();
    sum / (x.len() - 2) as f64
}

/// Length of a polyline, metres.
fn polyline_length(points: impl IntoIterator<Item = DVec2>) -> f64 {
    let mut points = points.into_iter();
    let Some(mut last) = points.next() else {
        return 0.0;
    };
    points
        .map(|p| {
            let d = p.distance(last);
            last = p;
            d
        })
        .sum()
}

/// Length of the route the robot was given, from its start pose (when that is off the first
/// node) through every node, metres.
pub fn route_length(start: DVec2, route: &[DVec2]) -> f64 {
    let lead = route
        .first()
        .filter(|r| r.distance(start) > 1e-9)
        .map(|_| start);
    polyline_length(lead.into_iter().chain(route.iter().copied()))
}

/// Every robot's metrics of one episode (`tasks` by robot id). `clearance_map` is the map
/// inflated by the robot radius.
pub fn episode_metrics(
    record: &EpisodeRecord,
    tasks: &[RobotTask],
    clearance_map: &StaticMap,
    params: &MetricParams,
) -> Vec<RobotMetrics> {
    tasks
        .iter()
        .enumerate()
        .map(|(i, task)| robot_metrics(record, i, task, clearance_map, params))
        .collect()
}

/// Computes one robot's metrics. `clearance_map` is the map inflated by the robot radius.
pub fn robot_metrics(
    record: &EpisodeRecord,
    robot: usize,
    task: &RobotTask,
    clearance_map: &StaticMap,
    params: &MetricParams,
) -> RobotMetrics {
    let ts = params.tick_s;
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
        .filter_map(|(t, p)| social::nearest_person(record, t, *p))
        .reduce(f64::min);
    let stop_speed = params.stop_speed;
    let stopped_s = v.iter().filter(|v| v.abs() < stop_speed).count() as f64 * ts;
    // commands[k] moved poses[k] → poses[k + 1]; the pose after decides "at the goal".
    let near_goal = 3.0 * params.goal_tolerance;
    let goal = task.goal.position();
    let freezing_ticks = v
        .iter()
        .enumerate()
        .filter(|&(k, v)| {
            k as u64 >= trace.start_tick
                && v.abs() < stop_speed
                && positions[k + 1].distance(goal) > near_goal
        })
        .count();
    let route_m = positions
        .first()
        .map_or(0.0, |&s| route_length(s, &task.route));
    let completed = trace.completed_at.filter(|_| route_m > 0.0);
    let time_to_goal_ratio = completed.map(|c| {
        let taken_s = c.saturating_sub(trace.start_tick) as f64 * ts;
        taken_s / (route_m / params.nominal_speed)
    });
    let path_length_ratio = completed.map(|_| polyline_length(positions.iter().copied()) / route_m);
    let social = social::social_metrics(record, robot, params);
    RobotMetrics {
        smoothness_lin: second_difference_mean(&v),
        smoothness_ang: second_difference_mean(&w),
        clearance_static_m,
        clearance_dynamic_m,
        deviation_mean_m,
        deviation_max_m,
        stopped_s,
        freezing_s: freezing_ticks as f64 * ts,
        time_to_goal_ratio,
        path_length_ratio,
        jerk_lin: second_difference_mean(&v) / (ts * ts),
        min_person_gap_m: social.min_gap_m,
        intimate_time_pct: social.zone_pct.map(|z| z[0]),
        personal_time_pct: social.zone_pct.map(|z| z[1]),
        social_time_pct: social.zone_pct.map(|z| z[2]),
    }
}

#[cfg(test)]
mod tests {
    use super::test_support::{params, straight_run};
    use super::*;

    #[test]
    fn second_differences_of_squares_are_two() {
        assert_eq!(second_difference_mean(&[0.0, 1.0, 4.0, 9.0]), 2.0);
        assert_eq!(second_difference_mean(&[1.0, 1.0]), 0.0);
    }

    #[test]
    fn robot_metrics_by_hand() {
        let (record, task, map) = straight_run();
        let m = robot_metrics(&record, 0, &task, &map, &params());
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
    fn freezing_leaves_out_the_wait_and_the_arrival() {
        let (mut record, task, map) = straight_run();
        // Stopped commands k = 0 (ending at (0.5, 0.1), 1.5 m from the goal (2, 0)) and k = 3
        // (ending at (2, 0.1), 0.1 m from it, inside 3 · 0.1): only k = 0 freezes, 0.2 s.
        let m = robot_metrics(&record, 0, &task, &map, &params());
        assert!((m.freezing_s - 0.2).abs() < 1e-12);
        // Waiting for its start tick 1 is not freezing either.
        record.robots[0].start_tick = 1;
        let m = robot_metrics(&record, 0, &task, &map, &params());
        assert_eq!(m.freezing_s, 0.0);
        // With the goal tolerance at 0.01 m the arrival (0.1 m > 0.03 m) freezes too.
        let tight = MetricParams {
            goal_tolerance: 0.01,
            ..params()
        };
        record.robots[0].start_tick = 0;
        let m = robot_metrics(&record, 0, &task, &map, &tight);
        assert!((m.freezing_s - 0.4).abs() < 1e-12);
    }

    #[test]
    fn efficiency_ratios_and_jerk_by_hand() {
        let (mut record, task, map) = straight_run();
        let m = robot_metrics(&record, 0, &task, &map, &params());
        // Route from the start (0, 0.1) to node (0, 0) then (2, 0): 0.1 + 2 = 2.1 m, 2.1 s at
        // the nominal 1 m/s; completed at tick 4 = 0.8 s → 0.8 / 2.1.
        assert!((m.time_to_goal_ratio.unwrap() - 0.8 / 2.1).abs() < 1e-12);
        // Driven 4 × 0.5 = 2 m.
        assert!((m.path_length_ratio.unwrap() - 2.0 / 2.1).abs() < 1e-12);
        // smoothness 1 / ts² = 1 / 0.04.
        assert!((m.jerk_lin - 25.0).abs() < 1e-9);
        // A start delay of 2 ticks is not the controller's time: (4 − 2) · 0.2 = 0.4 s.
        record.robots[0].start_tick = 2;
        let m = robot_metrics(&record, 0, &task, &map, &params());
        assert!((m.time_to_goal_ratio.unwrap() - 0.4 / 2.1).abs() < 1e-12);
        record.robots[0].completed_at = None;
        let m = robot_metrics(&record, 0, &task, &map, &params());
        assert_eq!((m.time_to_goal_ratio, m.path_length_ratio), (None, None));
    }

    #[test]
    fn route_length_skips_a_start_on_the_first_node() {
        let route = [DVec2::ZERO, DVec2::new(3.0, 4.0)];
        assert_eq!(route_length(DVec2::ZERO, &route), 5.0);
        assert_eq!(route_length(DVec2::new(0.0, -1.0), &route), 6.0);
        assert_eq!(route_length(DVec2::ZERO, &[]), 0.0);
    }

    #[test]
    fn params_come_from_the_config() {
        let p = MetricParams::from_config(&Config::default_config());
        // default.toml: ts 0.2, stop 0.1, tolerance 0.1, radii 0.25 / 0.2, passive 0.05,
        // nominal 0.8 · 1.5 = 1.2 m/s.
        assert_eq!((p.tick_s, p.stop_speed, p.goal_tolerance), (0.2, 0.1, 0.1));
        assert_eq!((p.robot_radius, p.person_radius), (0.25, 0.2));
        assert_eq!(p.passive_speed, 0.05);
        assert!((p.nominal_speed - 1.2).abs() < 1e-12);
    }
}
