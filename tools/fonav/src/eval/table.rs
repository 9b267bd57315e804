//! The evaluation's tables: the paper's Table I row for one scenario, one row per family for a
//! suite.

use super::EvalArgs;
use crate::paper;
use fonav_sim::metrics::Summary;
use std::collections::BTreeMap;
use std::path::Path;

fn cell(v: Option<f64>, digits: usize) -> String {
    v.map_or("-".into(), |x| format!("{x:.digits$}"))
}

pub(super) fn print_table(
    scenario: &str,
    args: &EvalArgs,
    s: &Summary,
    dir: &Path,
    solver: Option<&str>,
) {
    let method = paper::method_name(args.controller.name(), args.predictor.name());
    let solver = solver.map(|n| format!(", solver {n}")).unwrap_or_default();
    say!(
        "{scenario}: {} runs, seed {}{solver}: success {:.0} %, collision {:.0} %, timeout {:.0} %",
        s.runs,
        args.seed,
        s.success_pct,
        s.collision_pct,
        s.timeout_pct
    );
    say!(
        "{:<16} {:>6} {:>6} {:>7} {:>6} {:>8} {:>7} {:>7} {:>10} {:>10} {:>8}",
        "method",
        "lin",
        "ang",
        "static",
        "dyn",
        "dev mean",
        "dev std",
        "dev max",
        "solve mean",
        "solve max",
        "success"
    );
    let ours = [
        s.smoothness_lin,
        s.smoothness_ang,
        s.clearance_static_m,
        s.clearance_dynamic_m,
        s.deviation_mean_m,
        s.deviation_std_m,
        s.deviation_max_m,
        s.solve_mean_s,
        s.solve_max_s,
        Some(s.success_pct),
    ];
    print_row(&format!("fonav {method}"), &ours);
    if let Some(p) = paper::lookup(scenario, &method) {
        print_row(&format!("paper {method}"), &p.values);
    }
    say!(
        "per-run deviation mean {} ± {} m; closest person {} m; stopped {} s per run; solve p99 {} ms",
        cell(s.deviation_run_mean_m, 3),
        cell(s.deviation_run_std_m, 3),
        cell(s.min_person_distance_m, 3),
        cell(s.stopped_mean_s, 1),
        cell(s.solve_p99_s.map(|x| x * 1e3), 3),
    );
    print_social(s);
    say!("records, summary and config in {}", dir.display());
}

/// The social-navigation line: who was at fault, freezing, time to goal, personal space.
fn print_social(s: &Summary) {
    say!(
        "collisions at fault {} % / passive {} %; frozen {} s per robot; time to goal \
         {}x nominal, path {}x route; closest gap {} m; intimate {} % / personal {} % / social {} %",
        cell(s.at_fault_collision_pct, 0),
        cell(s.passive_collision_pct, 0),
        cell(s.freezing_s, 1),
        cell(s.time_to_goal_ratio, 2),
        cell(s.path_length_ratio, 2),
        cell(s.min_person_gap_m, 2),
        cell(s.intimate_time_pct, 1),
        cell(s.personal_time_pct, 1),
        cell(s.social_time_pct, 1),
    );
}

/// One row per family and the total of a suite.
pub(super) fn print_families(
    suite: &str,
    args: &EvalArgs,
    per_family: &BTreeMap<String, Summary>,
    total: &Summary,
    dir: &Path,
) {
    say!(
        "suite {suite}, {}/{}, seed {}: {} episodes",
        args.controller.name(),
        args.predictor.name(),
        args.seed,
        total.runs
    );
    say!(
        "{:<16} {:>5} {:>8} {:>9} {:>8} {:>8} {:>8} {:>7} {:>7} {:>8} {:>10} {:>9}",
        "family",
        "runs",
        "success",
        "at-fault",
        "passive",
        "timeout",
        "frozen s",
        "t/goal",
        "path",
        "gap m",
        "intimate %",
        "solve p99"
    );
    let row = |name: &str, s: &Summary| {
        say!(
            "{:<16} {:>5} {:>7.0}% {:>8}% {:>7}% {:>7.0}% {:>8} {:>7} {:>7} {:>8} {:>10} {:>7}ms",
            name,
            s.runs,
            s.success_pct,
            cell(s.at_fault_collision_pct, 0),
            cell(s.passive_collision_pct, 0),
            s.timeout_pct,
            cell(s.freezing_s, 1),
            cell(s.time_to_goal_ratio, 2),
            cell(s.path_length_ratio, 2),
            cell(s.min_person_gap_m, 2),
            cell(s.intimate_time_pct, 1),
            cell(s.solve_p99_s.map(|x| x * 1e3), 1),
        );
    };
    for (f, s) in per_family {
        row(f, s);
    }
    row("total", total);
    say!(
        "records, summaries, scenarios and configs in {}",
        dir.display()
    );
}

/// Ticks cut by `mpc.deadline_s` make a run's outcome depend on this machine's load (a run
/// replayed alone, or beside other work, can end differently): said on stderr, with the cure
/// for comparisons between variants.
pub(super) fn warn_deadline(s: &Summary) {
    if let (Some(ticks), Some(runs)) = (s.deadline_pct, s.deadline_runs_pct)
        && runs > 0.0
    {
        eprintln!(
            "warning: {runs:.1} % of the runs had controller ticks cut by the solve deadline \
             ({ticks:.2} % of ticks); their outcomes depend on this machine's load. To compare \
             variants on a busy machine, lift it for both (--set mpc.deadline_s=1)"
        );
    }
}

fn print_row(label: &str, v: &[Option<f64>; 10]) {
    say!(
        "{:<16} {:>6} {:>6} {:>7} {:>6} {:>8} {:>7} {:>7} {:>10} {:>10} {:>7}%",
        label,
        cell(v[0], 3),
        cell(v[1], 3),
        cell(v[2], 3),
        cell(v[3], 3),
        cell(v[4], 3),
        cell(v[5], 3),
        cell(v[6], 3),
        cell(v[7], 4),
        cell(v[8], 4),
        cell(v[9], 0),
    );
}
