//! The Table I summary over many runs, with the social metrics and collision blame beside it.

use super::{CollisionDetail, CollisionKind, RobotMetrics};
use crate::episode::{EpisodeRecord, EpisodeTiming};
use crate::world::EndReason;
use fonav_shared_types::{Intervention, Outcome};
use serde::{Deserialize, Serialize};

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
    /// Predictor CPU time per person (one tick's call over its people, on the episode's own
    /// thread: a cost, not a latency), 99th percentile, s.
    #[serde(default)]
    pub predict_per_person_p99_s: Option<f64>,
    /// Share of runs ended by a collision the robot was at fault in (static included), %.
    #[serde(default)]
    pub at_fault_collision_pct: Option<f64>,
    /// Share of runs ended by a collision the robot was not at fault in, %.
    #[serde(default)]
    pub passive_collision_pct: Option<f64>,
    /// Share of runs ended by an at-fault robot-person collision, %.
    #[serde(default)]
    pub person_at_fault_pct: Option<f64>,
    /// Share of runs ended by a passive robot-person collision, %.
    #[serde(default)]
    pub person_passive_pct: Option<f64>,
    /// Share of runs ended by an at-fault robot-robot collision, %.
    #[serde(default)]
    pub robot_robot_at_fault_pct: Option<f64>,
    /// Share of runs ended by a passive robot-robot collision, %.
    #[serde(default)]
    pub robot_robot_passive_pct: Option<f64>,
    /// Share of runs ended by a robot hitting a wall or leaving the map (always at fault), %.
    #[serde(default)]
    pub static_collision_pct: Option<f64>,
    /// Mean freezing time per robot and run, s.
    #[serde(default)]
    pub freezing_s: Option<f64>,
    /// Mean time-to-goal ratio of the robots that completed.
    #[serde(default)]
    pub time_to_goal_ratio: Option<f64>,
    /// Mean path-length ratio of the robots that completed.
    #[serde(default)]
    pub path_length_ratio: Option<f64>,
    /// Mean linear jerk over successful runs, m/s³.
    #[serde(default)]
    pub jerk_lin: Option<f64>,
    /// Least body-edge gap to any person over all runs, m.
    #[serde(default)]
    pub min_person_gap_m: Option<f64>,
    /// Mean share of active time in the intimate zone, over robot-runs with people, %.
    #[serde(default)]
    pub intimate_time_pct: Option<f64>,
    /// Mean share of active time in the personal zone, over robot-runs with people, %.
    #[serde(default)]
    pub personal_time_pct: Option<f64>,
    /// Mean share of active time in the social zone, over robot-runs with people, %.
    #[serde(default)]
    pub social_time_pct: Option<f64>,
    /// Share of the controllers' commands that the safety filter replaced, %.
    #[serde(default)]
    pub safety_replaced_pct: Option<f64>,
    /// Share of them for which no admissible command was passively safe, %.
    #[serde(default)]
    pub safety_unavoidable_pct: Option<f64>,
    /// Share of them replaced by an evasive command (`safety.evade`), %.
    #[serde(default)]
    pub safety_evaded_pct: Option<f64>,
    /// Share of the controllers' ticks cut short by the solve deadline (the best iterate sent), %.
    #[serde(default)]
    pub deadline_pct: Option<f64>,
    /// Share of runs with at least one such tick, %: how an episode goes on from a cut tick
    /// depends on the machine's load, so these runs may end differently when replayed.
    #[serde(default)]
    pub deadline_runs_pct: Option<f64>,
}

/// Share (%) of all controller ticks in `records` whose safety filter answered `what`.
fn safety_pct(records: &[EpisodeRecord], what: Intervention) -> Option<f64> {
    let traces = || records.iter().flat_map(|r| &r.robots);
    let ticks: u64 = traces().flat_map(|t| t.outcomes.values()).sum();
    let hits: u64 = traces().filter_map(|t| t.safety.get(&what)).sum();
    (ticks > 0).then(|| 100.0 * hits as f64 / ticks as f64)
}

/// Share (%) of all controller ticks in `records` that ended with `what`.
fn outcome_pct(records: &[EpisodeRecord], what: Outcome) -> Option<f64> {
    let traces = || records.iter().flat_map(|r| &r.robots);
    let ticks: u64 = traces().flat_map(|t| t.outcomes.values()).sum();
    let hits: u64 = traces().filter_map(|t| t.outcomes.get(&what)).sum();
    (ticks > 0).then(|| 100.0 * hits as f64 / ticks as f64)
}

/// Share (%) of `records` in which some robot had a tick that ended with `what`.
fn runs_with_pct(records: &[EpisodeRecord], what: Outcome) -> Option<f64> {
    let with = records
        .iter()
        .filter(|r| r.robots.iter().any(|t| t.outcomes.contains_key(&what)))
        .count();
    (!records.is_empty()).then(|| 100.0 * with as f64 / records.len() as f64)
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

/// Share of the `runs` (%) whose collision detail passes `f`; None without details.
fn blame_pct(
    details: &[Option<CollisionDetail>],
    runs: usize,
    f: impl Fn(&CollisionDetail) -> bool,
) -> Option<f64> {
    let n = details.iter().flatten().filter(|d| f(d)).count();
    (!details.is_empty()).then(|| 100.0 * n as f64 / runs.max(1) as f64)
}

/// Summarises runs: `metrics[run][robot]`, their records, collision details (one per run,
/// from [`collision_detail`](super::collision_detail); empty leaves the blame keys out) and
/// timings.
pub fn summarise(
    records: &[EpisodeRecord],
    metrics: &[Vec<RobotMetrics>],
    details: &[Option<CollisionDetail>],
    timings: &[EpisodeTiming],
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
    // Drop each run's first warm-up ticks (every robot of the run is active in them).
    let solve: Vec<f64> = timings
        .iter()
        .zip(records)
        .flat_map(|(t, r)| {
            t.solve_s
                .iter()
                .skip(warmup_ticks * r.robots.len())
                .copied()
        })
        .collect();
    let opt = |set: &[&RobotMetrics], f: fn(&RobotMetrics) -> Option<f64>| {
        set.iter().filter_map(|m| f(m)).collect::<Vec<f64>>()
    };
    let kind_pct = |kind: CollisionKind, at_fault: bool| {
        blame_pct(details, runs, |d| d.kind == kind && d.at_fault == at_fault)
    };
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
        safety_replaced_pct: safety_pct(records, Intervention::Replaced),
        safety_unavoidable_pct: safety_pct(records, Intervention::Unavoidable),
        safety_evaded_pct: safety_pct(records, Intervention::Evaded),
        deadline_pct: outcome_pct(records, Outcome::DeadlineBestIterate),
        deadline_runs_pct: runs_with_pct(records, Outcome::DeadlineBestIterate),
        at_fault_collision_pct: blame_pct(details, runs, |d| d.at_fault),
        passive_collision_pct: blame_pct(details, runs, |d| !d.at_fault),
        person_at_fault_pct: kind_pct(CollisionKind::RobotPerson, true),
        person_passive_pct: kind_pct(CollisionKind::RobotPerson, false),
        robot_robot_at_fault_pct: kind_pct(CollisionKind::RobotRobot, true),
        robot_robot_passive_pct: kind_pct(CollisionKind::RobotRobot, false),
        static_collision_pct: kind_pct(CollisionKind::RobotStatic, true),
        freezing_s: mean(&of(&all, |m| m.freezing_s)),
        time_to_goal_ratio: mean(&opt(&all, |m| m.time_to_goal_ratio)),
        path_length_ratio: mean(&opt(&all, |m| m.path_length_ratio)),
        jerk_lin: mean(&of(&successful, |m| m.jerk_lin)),
        min_person_gap_m: opt(&all, |m| m.min_person_gap_m)
            .into_iter()
            .reduce(f64::min),
        intimate_time_pct: mean(&opt(&all, |m| m.intimate_time_pct)),
        personal_time_pct: mean(&opt(&all, |m| m.personal_time_pct)),
        social_time_pct: mean(&opt(&all, |m| m.social_time_pct)),
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_support::{params, straight_run};
    use super::super::{collision_detail, robot_metrics};
    use super::*;
    use crate::world::Collision;

    #[test]
    fn quantile_is_nearest_rank() {
        let v: Vec<f64> = (1..=100).map(f64::from).collect();
        assert_eq!(quantile(&v, 0.99), Some(99.0));
        assert_eq!(quantile(&v, 1.0), Some(100.0));
        assert_eq!(quantile(&[], 0.5), None);
    }

    #[test]
    fn summary_pools_deviation_pairs_as_the_authors() {
        let (record, task, map) = straight_run();
        let m = robot_metrics(&record, 0, &task, &map, &params());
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
            &[],
            &[timing.clone(), timing],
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
        // No details given: no blame keys.
        assert_eq!(
            (s.at_fault_collision_pct, s.passive_collision_pct),
            (None, None)
        );
    }

    #[test]
    fn ticks_cut_by_the_deadline_are_counted_per_tick_and_per_run() {
        // Two runs of 10 ticks each: the first has 3 ticks cut by the deadline, the second
        // none. 3 of 20 ticks = 15 %, 1 of 2 runs = 50 %.
        let (mut cut, _, _) = straight_run();
        cut.robots[0].outcomes = [(Outcome::Solved, 7), (Outcome::DeadlineBestIterate, 3)].into();
        let mut clean = cut.clone();
        clean.robots[0].outcomes = [(Outcome::Solved, 10)].into();
        let records = [cut, clean];
        assert_eq!(
            outcome_pct(&records, Outcome::DeadlineBestIterate),
            Some(15.0)
        );
        assert_eq!(
            runs_with_pct(&records, Outcome::DeadlineBestIterate),
            Some(50.0)
        );
        assert_eq!(
            runs_with_pct(&records[1..], Outcome::DeadlineBestIterate),
            Some(0.0)
        );
        assert_eq!(runs_with_pct(&[], Outcome::DeadlineBestIterate), None);
    }

    /// The straight run ending four ways: success, the robot still at (2, 0.1) hit by the
    /// person walking +y from (2, −0.4) to (2, −0.2) (passive), the same with the robot
    /// driving +x at 1 m/s onto a person standing at (2.3, 0.1) (at fault), and a wall.
    fn four_ends() -> (Vec<EpisodeRecord>, Vec<Vec<RobotMetrics>>) {
        let (ok, task, map) = straight_run();
        let mut still = ok.clone();
        still.end = EndReason::Collision;
        still.robots[0].completed_at = None;
        still.people[3] = vec![[2.0, -0.4]];
        still.people[4] = vec![[2.0, -0.2]];
        still.collision = Some(Collision::RobotPerson {
            robot: 0,
            person: 0,
        });
        let mut driving = still.clone();
        driving.robots[0].commands[3].v = 1.0;
        driving.people[3] = vec![[2.3, 0.1]];
        driving.people[4] = vec![[2.3, 0.1]];
        let mut wall = still.clone();
        wall.collision = Some(Collision::RobotStatic { robot: 0 });
        let records = vec![ok, still, driving, wall];
        let metrics = records
            .iter()
            .map(|r| vec![robot_metrics(r, 0, &task, &map, &params())])
            .collect();
        (records, metrics)
    }

    #[test]
    fn blame_splits_the_collisions() {
        let (records, metrics) = four_ends();
        let details: Vec<_> = records
            .iter()
            .map(|r| collision_detail(r, &params()))
            .collect();
        assert_eq!(details[0], None);
        assert!(!details[1].as_ref().unwrap().at_fault);
        assert!(details[2].as_ref().unwrap().at_fault);
        let s = summarise(&records, &metrics, &details, &[], 0);
        // 3 of 4 runs collided: 1 passive (person), 2 at fault (person, static).
        assert_eq!(s.collision_pct, 75.0);
        assert_eq!(s.at_fault_collision_pct, Some(50.0));
        assert_eq!(s.passive_collision_pct, Some(25.0));
        assert_eq!(
            (s.person_at_fault_pct, s.person_passive_pct),
            (Some(25.0), Some(25.0))
        );
        assert_eq!(
            (s.robot_robot_at_fault_pct, s.robot_robot_passive_pct),
            (Some(0.0), Some(0.0))
        );
        assert_eq!(s.static_collision_pct, Some(25.0));
    }

    #[test]
    fn social_keys_average_as_documented() {
        let (records, metrics) = four_ends();
        let s = summarise(&records, &metrics, &[], &[], 0);
        // Freezing per robot-run: 0.2 s in each (k = 0), the at-fault run's k = 3 moved.
        assert!((s.freezing_s.unwrap() - 0.2).abs() < 1e-12);
        // Only the successful run completed: its ratios 0.8 / 2.1 and 2 / 2.1.
        assert!((s.time_to_goal_ratio.unwrap() - 0.8 / 2.1).abs() < 1e-12);
        assert!((s.path_length_ratio.unwrap() - 2.0 / 2.1).abs() < 1e-12);
        // Jerk over the successful run only: 25 m/s³ (the driving run's would be 12.5).
        assert!((s.jerk_lin.unwrap() - 25.0).abs() < 1e-9);
        // Least gap: the robot at (2, 0.1) with the person at (2, −0.2) → 0.3 − 0.45.
        assert!((s.min_person_gap_m.unwrap() + 0.15).abs() < 1e-12);
    }

    #[test]
    fn zone_shares_average_over_robot_runs_with_people() {
        let (records, mut metrics) = four_ends();
        // 10, 20, 30 % and one robot-run without people (None): mean 20 %, not 15 %.
        for (m, v) in metrics
            .iter_mut()
            .zip([Some(10.0), Some(20.0), Some(30.0), None])
        {
            m[0].social_time_pct = v;
        }
        let s = summarise(&records, &metrics, &[], &[], 0);
        assert!((s.social_time_pct.unwrap() - 20.0).abs() < 1e-12);
        for m in &mut metrics {
            m[0].social_time_pct = None;
        }
        let s = summarise(&records, &metrics, &[], &[], 0);
        assert_eq!(s.social_time_pct, None);
    }

    #[test]
    fn old_summaries_still_parse() {
        let (records, metrics) = four_ends();
        let s = summarise(&records, &metrics, &[], &[], 0);
        let mut v = serde_json::to_value(&s).unwrap();
        let obj = v.as_object_mut().unwrap();
        for k in [
            "at_fault_collision_pct",
            "passive_collision_pct",
            "person_at_fault_pct",
            "person_passive_pct",
            "robot_robot_at_fault_pct",
            "robot_robot_passive_pct",
            "static_collision_pct",
            "freezing_s",
            "time_to_goal_ratio",
            "path_length_ratio",
            "jerk_lin",
            "min_person_gap_m",
            "intimate_time_pct",
            "personal_time_pct",
            "social_time_pct",
        ] {
            assert!(obj.remove(k).is_some(), "{k}");
        }
        let back: Summary = serde_json::from_value(v).unwrap();
        assert_eq!(back.freezing_s, None);
        assert_eq!(back.collision_pct, s.collision_pct);
    }
}
