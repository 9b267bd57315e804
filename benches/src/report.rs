//! Per-instance results of both solvers and their summary: time distributions, cost gaps and
//! outcome counts, as a printed table and as `summary.json`.

use fonav_mpc::PanocExit;
use fonav_shared_types::Outcome;
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write;

/// One instance solved by both.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// SCP wall time per tick, ms.
    pub scp_ms: f64,
    /// PANOC wall time per tick, ms.
    pub panoc_ms: f64,
    /// SCP CPU time of this thread per tick, ms (what preemption on a shared machine leaves).
    pub scp_cpu_ms: f64,
    /// PANOC CPU time per tick, ms (the call around its solve).
    pub panoc_cpu_ms: f64,
    /// Merit of SCP's inputs.
    pub scp_merit: f64,
    /// Merit of PANOC's inputs.
    pub panoc_merit: f64,
    /// Merit of the (clamped) warm start both began from.
    pub warm_merit: f64,
    /// How SCP ended.
    pub scp_outcome: Outcome,
    /// QPs SCP solved.
    pub scp_qps: usize,
    /// Clarabel solvers SCP built (its other QPs updated a kept one).
    pub scp_builds: usize,
    /// How PANOC ended.
    pub panoc_exit: PanocExit,
    /// PANOC outer iterations.
    pub panoc_outer: usize,
    /// PANOC inner iterations, all outer iterations together.
    pub panoc_inner: usize,
}

impl Row {
    /// (merit_SCP − merit_PANOC)/max(|merit_PANOC|, 1): > 0 when PANOC found the cheaper plan.
    pub fn gap(&self) -> f64 {
        (self.scp_merit - self.panoc_merit) / self.panoc_merit.abs().max(1.0)
    }
}

/// Mean, median, p90, p99 and max.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Dist {
    /// Mean.
    pub mean: f64,
    /// Median.
    pub median: f64,
    /// 90th percentile.
    pub p90: f64,
    /// 99th percentile.
    pub p99: f64,
    /// Maximum.
    pub max: f64,
}

/// Nearest-rank quantile of sorted values.
fn q(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let rank = ((q * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len());
    sorted[rank - 1]
}

impl Dist {
    /// The distribution of `values`.
    pub fn of(values: impl Iterator<Item = f64>) -> Self {
        let mut v: Vec<f64> = values.collect();
        v.sort_by(f64::total_cmp);
        Self {
            mean: v.iter().sum::<f64>() / v.len() as f64,
            median: q(&v, 0.5),
            p90: q(&v, 0.9),
            p99: q(&v, 0.99),
            max: v.last().copied().unwrap_or(f64::NAN),
        }
    }
}

/// The summary of one group of instances (a scenario, or all).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// Instances.
    pub count: usize,
    /// SCP time per tick, ms.
    pub scp_ms: Dist,
    /// PANOC time per tick, ms.
    pub panoc_ms: Dist,
    /// SCP CPU time per tick, ms.
    pub scp_cpu_ms: Dist,
    /// PANOC CPU time per tick, ms.
    pub panoc_cpu_ms: Dist,
    /// SCP/PANOC of the medians.
    pub ratio_median: f64,
    /// SCP/PANOC of the p99s.
    pub ratio_p99: f64,
    /// Median of the cost gap (see [`Row::gap`]).
    pub gap_median: f64,
    /// p90 of the cost gap.
    pub gap_p90: f64,
    /// Share of instances with SCP within 0.1 % of PANOC (or better).
    pub within_0_1pct: f64,
    /// Share within 1 % (or better).
    pub within_1pct: f64,
    /// Share where SCP is more than 1 % cheaper than PANOC.
    pub scp_better_1pct: f64,
    /// Share where PANOC ended above the warm start's merit (SCP never does: it keeps the best).
    pub panoc_worse_than_warm: f64,
    /// SCP outcomes.
    pub scp_outcomes: BTreeMap<String, usize>,
    /// PANOC exits.
    pub panoc_exits: BTreeMap<String, usize>,
    /// Mean QPs per SCP solve.
    pub scp_mean_qps: f64,
    /// Mean Clarabel solvers built per SCP solve.
    pub scp_mean_builds: f64,
    /// Mean PANOC outer iterations.
    pub panoc_mean_outer: f64,
    /// Mean PANOC inner iterations.
    pub panoc_mean_inner: f64,
}

impl Summary {
    /// Summarises `rows` (empty rows give NaNs and zero counts).
    pub fn of(rows: &[Row]) -> Self {
        let n = rows.len();
        let share = |f: &dyn Fn(&Row) -> bool| {
            rows.iter().filter(|r| f(r)).count() as f64 / n.max(1) as f64
        };
        let mean =
            |f: &dyn Fn(&Row) -> usize| rows.iter().map(f).sum::<usize>() as f64 / n.max(1) as f64;
        let scp_ms = Dist::of(rows.iter().map(|r| r.scp_ms));
        let panoc_ms = Dist::of(rows.iter().map(|r| r.panoc_ms));
        let scp_cpu_ms = Dist::of(rows.iter().map(|r| r.scp_cpu_ms));
        let panoc_cpu_ms = Dist::of(rows.iter().map(|r| r.panoc_cpu_ms));
        let gap = Dist::of(rows.iter().map(Row::gap));
        let mut scp_outcomes = BTreeMap::new();
        let mut panoc_exits = BTreeMap::new();
        for r in rows {
            *scp_outcomes
                .entry(format!("{:?}", r.scp_outcome))
                .or_default() += 1;
            *panoc_exits
                .entry(format!("{:?}", r.panoc_exit))
                .or_default() += 1;
        }
        let mut gaps: Vec<f64> = rows.iter().map(Row::gap).collect();
        gaps.sort_by(f64::total_cmp);
        Self {
            count: n,
            scp_ms,
            panoc_ms,
            scp_cpu_ms,
            panoc_cpu_ms,
            ratio_median: scp_ms.median / panoc_ms.median,
            ratio_p99: scp_ms.p99 / panoc_ms.p99,
            gap_median: gap.median,
            gap_p90: q(&gaps, 0.9),
            within_0_1pct: share(&|r| r.gap() <= 1e-3),
            within_1pct: share(&|r| r.gap() <= 1e-2),
            scp_better_1pct: share(&|r| r.gap() < -1e-2),
            panoc_worse_than_warm: share(&|r| r.panoc_merit > r.warm_merit * (1.0 + 1e-9) + 1e-12),
            scp_outcomes,
            panoc_exits,
            scp_mean_qps: mean(&|r| r.scp_qps),
            scp_mean_builds: mean(&|r| r.scp_builds),
            panoc_mean_outer: mean(&|r| r.panoc_outer),
            panoc_mean_inner: mean(&|r| r.panoc_inner),
        }
    }
}

fn counts(m: &BTreeMap<String, usize>) -> String {
    m.iter()
        .map(|(k, v)| format!("{k} {v}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The printed table: one block per group, in the order given.
pub fn table(groups: &[(String, Summary)]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{:<6} {:>6} | {:>30} | {:>30} | {:>5} {:>5} | {:>9} {:>9} {:>6} {:>6}",
        "group",
        "count",
        "SCP ms mean/med/p90/p99/max",
        "PANOC ms mean/med/p90/p99/max",
        "r.med",
        "r.p99",
        "gap med",
        "gap p90",
        "≤0.1%",
        "≤1%"
    );
    for (name, m) in groups {
        let d = |d: &Dist| {
            format!(
                "{:.2}/{:.2}/{:.2}/{:.2}/{:.1}",
                d.mean, d.median, d.p90, d.p99, d.max
            )
        };
        let _ = writeln!(
            s,
            "{:<6} {:>6} | {:>30} | {:>30} | {:>5.2} {:>5.2} | {:>9.2e} {:>9.2e} {:>5.1}% {:>5.1}%",
            name,
            m.count,
            d(&m.scp_ms),
            d(&m.panoc_ms),
            m.ratio_median,
            m.ratio_p99,
            m.gap_median,
            m.gap_p90,
            100.0 * m.within_0_1pct,
            100.0 * m.within_1pct
        );
    }
    let _ = writeln!(s);
    for (name, m) in groups {
        let _ = writeln!(
            s,
            "{name}: SCP [{}], {:.2} QPs/tick, {:.2} solver builds/tick; PANOC [{}], {:.2} outer / {:.1} inner iterations; \
             SCP >1% cheaper {:.1}%; PANOC above warm start {:.1}%; CPU ms mean/med/p99 SCP \
             {:.2}/{:.2}/{:.2}, PANOC {:.2}/{:.2}/{:.2}",
            counts(&m.scp_outcomes),
            m.scp_mean_qps,
            m.scp_mean_builds,
            counts(&m.panoc_exits),
            m.panoc_mean_outer,
            m.panoc_mean_inner,
            100.0 * m.scp_better_1pct,
            100.0 * m.panoc_worse_than_warm,
            m.scp_cpu_ms.mean,
            m.scp_cpu_ms.median,
            m.scp_cpu_ms.p99,
            m.panoc_cpu_ms.mean,
            m.panoc_cpu_ms.median,
            m.panoc_cpu_ms.p99
        );
    }
    s
}
