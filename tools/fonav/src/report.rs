//! `fonav report runs/<id>`: per-stage latency of a run, from the `*.hlog` interval logs its
//! processes wrote with `fonav_latency`, checked against each stage's budget; also draws the
//! percentile distribution as `<run_dir>/latency.png`.

use crate::error::CliError;
use fonav_latency::{LatencyError, StageSummary};
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// Arguments of `fonav report`.
#[derive(Debug, Clone, clap::Args)]
pub struct ReportArgs {
    /// Run directory holding the processes' `<process>.hlog` latency logs.
    pub run_dir: PathBuf,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
}

/// Line colours of the plot with the names the caption uses (matplotlib's tab10, so that
/// neighbouring stages stay distinguishable); they repeat after ten stages.
const PALETTE: [(&str, RGBColor); 10] = [
    ("blue", RGBColor(31, 119, 180)),
    ("orange", RGBColor(255, 127, 14)),
    ("green", RGBColor(44, 160, 44)),
    ("red", RGBColor(214, 39, 40)),
    ("purple", RGBColor(148, 103, 189)),
    ("brown", RGBColor(140, 86, 75)),
    ("pink", RGBColor(227, 119, 194)),
    ("grey", RGBColor(127, 127, 127)),
    ("olive", RGBColor(188, 189, 34)),
    ("cyan", RGBColor(23, 190, 207)),
];

/// The plot's x axis ends at 99.99 % (four nines).
const NINES: f64 = 4.0;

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
    draw(&plot, &stages)?;
    if args.json {
        let report = json(dir, &plot, &stages);
        let text =
            serde_json::to_string_pretty(&report).map_err(|e| CliError::Run(e.to_string()))?;
        say!("{text}");
    } else {
        print_table(dir, &stages);
        say!("{}", caption(&plot, &stages));
    }
    Ok(())
}

/// `process/stage`, the key of a stage in the JSON output and the caption.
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

/// What the plot shows, since it carries no text (plotters is built without a font backend).
fn caption(plot: &Path, stages: &[StageSummary]) -> String {
    let lines: Vec<String> = stages
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let name = PALETTE[i % PALETTE.len()].0;
            let empty = if s.count == 0 { " (no values)" } else { "" };
            format!("{name} {}{empty}", key(s))
        })
        .collect();
    format!(
        "{}: x = percentile on a nines scale (gridlines at 90, 99, 99.9 %; right edge 99.99 %), \
         y = latency in ms on a log scale (gridlines at powers of 10); dashed = each stage's \
         budget in its colour; {}",
        plot.display(),
        lines.join(", ")
    )
}

/// The y range: powers of ten around every value and budget drawn.
fn y_range(stages: &[StageSummary]) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = 0.0f64;
    for s in stages {
        if s.count > 0 {
            lo = lo.min(s.min_ms());
            hi = hi.max(s.max_ms);
        }
        if let Some(b) = s.budget_ms {
            lo = lo.min(b);
            hi = hi.max(b);
        }
    }
    // A log axis needs positive ends; 1 ns is the recorder's resolution.
    let lo = 10f64.powf(lo.max(1e-6).log10().floor());
    let hi = 10f64.powf(hi.max(lo).log10().ceil());
    (lo, if hi > lo { hi } else { lo * 10.0 })
}

/// Draws one percentile line per stage and a dashed line at each budget, without any text.
fn draw(path: &Path, stages: &[StageSummary]) -> Result<(), CliError> {
    let err = |e: String| CliError::Run(format!("drawing {}: {e}", path.display()));
    let root = BitMapBackend::new(path, (900, 560)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    let (lo, hi) = y_range(stages);
    let mut chart = ChartBuilder::on(&root)
        .margin(24)
        .build_cartesian_2d(0.0..NINES, (lo..hi).log_scale())
        .map_err(|e| err(e.to_string()))?;
    let grid = RGBColor(215, 215, 215);
    for x in 1..NINES as u32 {
        let x = f64::from(x);
        chart
            .draw_series(LineSeries::new([(x, lo), (x, hi)], grid))
            .map_err(|e| err(e.to_string()))?;
    }
    let mut decade = lo;
    while decade <= hi * 1.000_001 {
        chart
            .draw_series(LineSeries::new([(0.0, decade), (NINES, decade)], grid))
            .map_err(|e| err(e.to_string()))?;
        decade *= 10.0;
    }
    let frame = [(0.0, lo), (NINES, lo), (NINES, hi), (0.0, hi), (0.0, lo)];
    chart
        .draw_series(LineSeries::new(frame, BLACK))
        .map_err(|e| err(e.to_string()))?;
    for (i, s) in stages.iter().enumerate() {
        let colour = PALETTE[i % PALETTE.len()].1;
        if let Some(b) = s.budget_ms {
            chart
                .draw_series(DashedLineSeries::new(
                    [(0.0, b), (NINES, b)],
                    10,
                    6,
                    colour.stroke_width(1),
                ))
                .map_err(|e| err(e.to_string()))?;
        }
        if s.count == 0 {
            continue;
        }
        // x = number of nines: percentile p sits at -log10(1 - p) (90 % at 1, 99 % at 2, …).
        let curve = (0..=400).map(|k| {
            let x = f64::from(k) * NINES / 400.0;
            (x, s.quantile_ms(1.0 - 10f64.powf(-x)).max(lo))
        });
        chart
            .draw_series(LineSeries::new(curve, colour.stroke_width(2)))
            .map_err(|e| err(e.to_string()))?;
    }
    root.present().map_err(|e| err(e.to_string()))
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
