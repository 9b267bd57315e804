//! `fonav report runs/<id>`: per-stage latency of a run, from the `*.hlog` interval logs its
//! processes wrote with `fonav_latency`, checked against each stage's budget; also draws the
//! percentile distribution as `<run_dir>/latency.png`.

use crate::error::CliError;
use fonav_latency::{LatencyError, StageSummary};
use std::path::{Path, PathBuf};

mod plot;

/// Arguments of `fonav report`.
#[derive(Debug, Clone, clap::Args)]
pub struct ReportArgs {
    /// Run directory holding the processes' `<process>.hlog` latency logs.
    pub run_dir: PathBuf,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
}

/// Reads the run's latency logs, prints the report and writes the plot.
pub fn run(args: &ReportArgs) -> Result<(), CliError> {
    let dir = &args.run_dir;
    if !dir.is_dir() {
        let why = if dir.exists() {
            "is not a directory"
        } else {
            "does not exist"
        };
        return Err(CliError::Usage(format!(
            "run directory {} {why} (`fonav report` reads the *.hlog latency logs of a run)",
            dir.display()
        )));
    }
    let stages = fonav_latency::read_run(dir).map_err(|e| match e {
        LatencyError::Io {
            action,
            path,
            source,
        } => CliError::Io {
            context: format!("{action} {}", path.display()),
            source,
        },
        // A log that does not parse is bad input, like a bad configuration file.
        e => CliError::Usage(format!("bad latency log: {e}")),
    })?;
    if stages.is_empty() {
        return Err(CliError::Usage(format!(
            "no latency logs (*.{}) in run directory {}",
            fonav_latency::LOG_EXTENSION,
            dir.display()
        )));
    }
    let plot = dir.join("latency.png");
    let name = dir
        .canonicalize()
        .ok()
        .and_then(|d| d.file_name().map(|n| n.to_string_lossy().into_owned()))
        .unwrap_or_else(|| dir.display().to_string());
    plot::draw(&plot, &name, &stages)?;
    if args.json {
        let report = json(dir, &plot, &stages);
        let text =
            serde_json::to_string_pretty(&report).map_err(|e| CliError::Run(e.to_string()))?;
        say!("{text}");
    } else {
        print_table(dir, &stages);
        say!(
            "{}: each stage's latency by percentile against its budget",
            plot.display()
        );
    }
    Ok(())
}

/// `process/stage`, the key of a stage in the JSON output.
fn key(s: &StageSummary) -> String {
    format!("{}/{}", s.process, s.stage)
}

/// The `--json` object: `{"run_dir", "plot", "stages": {"<process>/<stage>": {…}}}`.
fn json(dir: &Path, plot: &Path, stages: &[StageSummary]) -> serde_json::Value {
    let map: serde_json::Map<String, serde_json::Value> = stages
        .iter()
        .map(|s| {
            let v = serde_json::json!({
                "count": s.count,
                "p50_ms": s.p50_ms,
                "p90_ms": s.p90_ms,
                "p99_ms": s.p99_ms,
                "p999_ms": s.p999_ms,
                "max_ms": s.max_ms,
                "budget_ms": s.budget_ms,
                "over_budget": s.over_budget,
                "p99_over_budget": s.p99_over_budget(),
                "dropped": s.dropped,
            });
            (key(s), v)
        })
        .collect();
    serde_json::json!({
        "run_dir": dir.display().to_string(),
        "plot": plot.display().to_string(),
        "stages": map,
    })
}

/// A millisecond value to four significant digits (sub-µs hops and 10 s stalls alike).
fn ms(v: f64) -> String {
    if v <= 0.0 {
        return "0".into();
    }
    let decimals = (3 - v.log10().floor() as i32).clamp(0, 7) as usize;
    format!("{v:.decimals$}")
}

fn print_table(dir: &Path, stages: &[StageSummary]) {
    say!(
        "latency of {} (ms; HdrHistogram, 3 significant digits)",
        dir.display()
    );
    let width = stages
        .iter()
        .map(|s| s.stage.len())
        .max()
        .unwrap_or(0)
        .max(5);
    let mut process = None;
    for s in stages {
        if process != Some(&s.process) {
            process = Some(&s.process);
            say!("{}", s.process);
            say!(
                "  {:<width$} {:>8} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>8} {:>8}",
                "stage",
                "count",
                "p50",
                "p90",
                "p99",
                "p99.9",
                "max",
                "budget",
                "over",
                "dropped"
            );
        }
        let budget = s.budget_ms.map_or_else(|| "-".into(), ms);
        let over = s.over_budget.map_or_else(|| "-".into(), |n| n.to_string());
        let flag = if s.p99_over_budget() {
            "  p99 OVER BUDGET"
        } else {
            ""
        };
        if s.count == 0 {
            say!(
                "  {:<width$} {:>8} {:>59} {:>8} {:>8}  (no values)",
                s.stage,
                0,
                budget,
                over,
                s.dropped
            );
            continue;
        }
        say!(
            "  {:<width$} {:>8} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>8} {:>8}{flag}",
            s.stage,
            s.count,
            ms(s.p50_ms),
            ms(s.p90_ms),
            ms(s.p99_ms),
            ms(s.p999_ms),
            ms(s.max_ms),
            budget,
            over,
            s.dropped
        );
    }
    let over = stages.iter().filter(|s| s.p99_over_budget()).count();
    let dropped: u64 = stages.iter().map(|s| s.dropped).sum();
    say!(
        "{over} of {} stages with p99 over budget; {dropped} values dropped by full recorder channels",
        stages.len()
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn milliseconds_keep_four_significant_digits() {
        assert_eq!(ms(0.500223), "0.5002");
        assert_eq!(ms(0.0043), "0.004300");
        assert_eq!(ms(19.87), "19.87");
        assert_eq!(ms(10007.6), "10008");
        assert_eq!(ms(0.0), "0");
    }
}
