//! `latency.png`: one percentile curve per stage on a nines scale, each stage's budget as a
//! dashed line in its colour, and a legend that names the stage, its p99 and its budget.

use crate::error::CliError;
use crate::fonts::{self, SANS};
use fonav_latency::StageSummary;
use plotters::prelude::*;
use std::path::Path;

/// Line colours (matplotlib's tab10, so that neighbouring stages stay distinguishable); they
/// repeat after ten stages, which the legend's dash pattern then tells apart.
const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// The x axis ends at 99.99 % (four nines).
pub(super) const NINES: f64 = 4.0;

/// Picture size; the legend takes the right-hand column.
const SIZE: (u32, u32) = (1200, 640);
const LEGEND_W: u32 = 400;
/// Right of the plot: the budget lines' labels.
const GUTTER_W: u32 = 64;

/// The percentile at `x` nines, as the axis labels it (1 → "90", 2 → "99", …; 0 → "0").
pub(super) fn percentile_label(x: f64) -> String {
    let k = x.round();
    if (x - k).abs() > 1e-9 || !(0.0..=NINES).contains(&k) {
        return String::new();
    }
    if k == 0.0 {
        return "0".into();
    }
    let p = 100.0 * (1.0 - 10f64.powf(-k));
    format!("{p:.*}", (k as usize).saturating_sub(2))
}

/// The y range: powers of ten around every stage's 10th percentile to its maximum, and every
/// budget (the fastest tenth of a stage sits on the bottom edge: decades of sub-µs hops
/// would squeeze the part that matters).
pub(super) fn y_range(stages: &[StageSummary]) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = 0.0f64;
    for s in stages {
        if s.count > 0 {
            lo = lo.min(s.quantile_ms(0.1));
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

/// Draws `latency.png` for `stages` of the run in `run`.
pub(super) fn draw(path: &Path, run: &str, stages: &[StageSummary]) -> Result<(), CliError> {
    fonts::register();
    let err = |e: String| CliError::Run(format!("drawing {}: {e}", path.display()));
    let root = BitMapBackend::new(path, SIZE).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    let (plot, legend) = root.split_horizontally(SIZE.0 - LEGEND_W);
    let (lo, hi) = y_range(stages);
    let mut chart = ChartBuilder::on(&plot)
        .caption(
            format!("Latency per stage: {run}"),
            (SANS, 20).into_font().style(FontStyle::Bold),
        )
        .margin(16)
        .margin_right(GUTTER_W)
        .x_label_area_size(48)
        .y_label_area_size(64)
        .build_cartesian_2d(0.0..NINES, (lo..hi).log_scale())
        .map_err(|e| err(e.to_string()))?;
    chart
        .configure_mesh()
        .x_labels(NINES as usize + 1)
        .x_label_formatter(&|x| percentile_label(*x))
        .y_label_formatter(&|y| format!("{y}"))
        .x_desc("percentile, % (nines scale: 90, 99, 99.9, 99.99)")
        .y_desc("latency, ms (log scale)")
        .label_style((SANS, 14))
        .axis_desc_style((SANS, 15))
        .light_line_style(WHITE)
        .draw()
        .map_err(|e| err(e.to_string()))?;
    let mut budgets: Vec<f64> = Vec::new();
    for (i, s) in stages.iter().enumerate() {
        let colour = PALETTE[i % PALETTE.len()];
        if let Some(b) = s.budget_ms {
            chart
                .draw_series(DashedLineSeries::new(
                    [(0.0, b), (NINES, b)],
                    10,
                    6,
                    colour.stroke_width(1),
                ))
                .map_err(|e| err(e.to_string()))?;
            if !budgets.iter().any(|&x| (x - b).abs() <= 1e-9 * b.max(1.0)) {
                budgets.push(b);
            }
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
    // One label per distinct budget in the right-hand gutter, pushed apart where they crowd.
    budgets.sort_by(|a, b| b.total_cmp(a));
    let gutter = plot.get_pixel_range().0.end - GUTTER_W as i32 + 4;
    let mut next_free = i32::MIN;
    for b in budgets {
        let y = chart.backend_coord(&(NINES, b)).1.max(next_free);
        next_free = y + 15;
        plot.draw(&Text::new(
            format!("{b} ms"),
            (gutter, y - 7),
            (SANS, 13).into_font().color(&RGBColor(90, 90, 90)),
        ))
        .map_err(|e| err(e.to_string()))?;
    }
    draw_legend(&legend, stages).map_err(|e| err(format!("{e:?}")))?;
    root.present().map_err(|e| err(e.to_string()))
}

/// The legend column: a line sample per stage and "process/stage  p99 X ms (budget Y)", in
/// bold red where the p99 is over its budget.
fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    stages: &[StageSummary],
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let head = (SANS, 15).into_font().style(FontStyle::Bold);
    area.draw(&Text::new("process/stage: p99 (budget)", (8, 56), head))?;
    let row = 22;
    for (i, s) in stages.iter().enumerate() {
        let y = 84 + row * i as i32;
        let colour = PALETTE[i % PALETTE.len()];
        area.draw(&PathElement::new(
            vec![(8, y + 7), (40, y + 7)],
            colour.stroke_width(3),
        ))?;
        let budget = s
            .budget_ms
            .map_or(String::new(), |b| format!(" (budget {b} ms)"));
        let value = if s.count == 0 {
            "no values".to_string()
        } else {
            format!("{} ms", super::ms(s.p99_ms))
        };
        let text = format!("{}/{}: {value}{budget}", s.process, s.stage);
        let style = if s.p99_over_budget() {
            (SANS, 14)
                .into_font()
                .style(FontStyle::Bold)
                .color(&RGBColor(200, 0, 0))
        } else {
            (SANS, 14).into_font().color(&BLACK)
        };
        area.draw(&Text::new(text, (48, y), style))?;
    }
    let note = (SANS, 13).into_font().color(&RGBColor(90, 90, 90));
    let y = 84 + row * stages.len() as i32 + 12;
    area.draw(&Text::new(
        "dashed: each stage's budget, in its colour, labelled on the right",
        (8, y),
        note.clone(),
    ))?;
    area.draw(&Text::new("bold red: p99 over budget", (8, y + 18), note))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_axis_names_percentiles_at_whole_nines_only() {
        let labels: Vec<String> = [0.0, 1.0, 2.0, 3.0, 4.0, 0.5]
            .iter()
            .map(|&x| percentile_label(x))
            .collect();
        assert_eq!(labels, ["0", "90", "99", "99.9", "99.99", ""]);
    }
}
