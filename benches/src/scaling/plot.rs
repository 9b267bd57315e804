//! `scaling.png`: two panels, against people (at a fixed number of robots) and against robots
//! (at a fixed number of people), each with tracks → command p50 and p99 and CPU per tick of the
//! real-time pipeline, CPU per tick of in-process episodes, and the tracks → command budget as
//! a dashed red line. Points off both axes (e.g. 8 people × 3 robots) are marked on the robots
//! panel with their label.

use super::Report;
use fonav_harness::fonts::{self, SANS};
use plotters::prelude::*;
use std::path::Path;

const SIZE: (u32, u32) = (1400, 620);
const BLUE: RGBColor = RGBColor(31, 119, 180);
const ORANGE: RGBColor = RGBColor(255, 127, 14);
const GREEN: RGBColor = RGBColor(44, 160, 44);
const PURPLE: RGBColor = RGBColor(148, 103, 189);
const RED: RGBColor = RGBColor(214, 39, 40);

/// A line of a panel: its points, colour and legend label.
type Series<'a> = (&'a [(f64, f64)], RGBColor, &'a str);

/// One panel's series: (x, value) points of each.
#[derive(Debug, Default, PartialEq)]
pub struct Panel {
    /// Tracks → command p50.
    pub p50: Vec<(f64, f64)>,
    /// Tracks → command p99.
    pub p99: Vec<(f64, f64)>,
    /// Pipeline CPU per tick.
    pub cpu: Vec<(f64, f64)>,
    /// In-process CPU per tick.
    pub eval_cpu: Vec<(f64, f64)>,
    /// Points off this panel's line: (x, p99, label).
    pub extra: Vec<(f64, f64, String)>,
}

/// Splits the report into the people panel and the robots panel.
pub fn panels(r: &Report) -> (Panel, Panel) {
    let (mut people, mut robots) = (Panel::default(), Panel::default());
    for p in &r.pipeline {
        let on_people = p.robots == r.people_axis_robots;
        let on_robots = p.people == r.robots_axis_people;
        if on_people {
            let x = p.people as f64;
            people.p50.push((x, p.t2c_p50_ms));
            people.p99.push((x, p.t2c_p99_ms));
            people.cpu.push((x, p.cpu_ms_per_tick));
        }
        if on_robots {
            let x = p.robots as f64;
            robots.p50.push((x, p.t2c_p50_ms));
            robots.p99.push((x, p.t2c_p99_ms));
            robots.cpu.push((x, p.cpu_ms_per_tick));
        }
        if !on_people && !on_robots {
            let label = format!("{} people × {} robots", p.people, p.robots);
            robots.extra.push((p.robots as f64, p.t2c_p99_ms, label));
        }
    }
    for e in &r.eval {
        if e.robots == r.people_axis_robots {
            people.eval_cpu.push((e.people as f64, e.cpu_ms_per_tick));
        }
        if e.people == r.robots_axis_people {
            robots.eval_cpu.push((e.robots as f64, e.cpu_ms_per_tick));
        }
    }
    for p in [&mut people, &mut robots] {
        for s in [&mut p.p50, &mut p.p99, &mut p.cpu, &mut p.eval_cpu] {
            s.sort_by(|a, b| a.0.total_cmp(&b.0));
        }
    }
    (people, robots)
}

/// Draws `scaling.png` for `r` at `path`.
pub fn draw(path: &Path, r: &Report) -> Result<(), String> {
    fonts::register();
    let root = BitMapBackend::new(path, SIZE).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let root = root
        .titled(
            &format!(
                "How a tick's cost grows (seed {}, {} s a point; {})",
                r.seed, r.duration_s, r.cpu
            ),
            (SANS, 18).into_font().style(FontStyle::Bold),
        )
        .map_err(|e| e.to_string())?;
    let (left, right) = root.split_horizontally(SIZE.0 / 2);
    let (people, robots) = panels(r);
    one(
        &left,
        &people,
        &format!("people (at {} robot(s))", r.people_axis_robots),
        r.budget_ms,
    )?;
    one(
        &right,
        &robots,
        &format!("robots (at {} people)", r.robots_axis_people),
        r.budget_ms,
    )?;
    root.present().map_err(|e| e.to_string())
}

fn one<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    p: &Panel,
    x_desc: &str,
    budget: f64,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| format!("{e:?}");
    let all = [&p.p50, &p.p99, &p.cpu, &p.eval_cpu];
    let xs = all.iter().flat_map(|s| s.iter().map(|v| v.0));
    let x_hi = xs.chain(p.extra.iter().map(|e| e.0)).fold(1.0f64, f64::max);
    let y_hi = all
        .iter()
        .flat_map(|s| s.iter().map(|v| v.1))
        .chain(p.extra.iter().map(|e| e.1))
        .filter(|v| v.is_finite())
        .fold(budget, f64::max)
        // Headroom above the highest point for the legend.
        * 1.5;
    let mut chart = ChartBuilder::on(area)
        .caption(format!("vs {x_desc}"), (SANS, 16))
        .margin(14)
        .x_label_area_size(44)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..x_hi + 1.0, 0.0..y_hi)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc(format!("number of {x_desc}"))
        .y_desc("ms per tick")
        .x_labels(x_hi as usize + 2)
        // Whole numbers only: people and robots.
        .x_label_formatter(&|x| {
            if (x - x.round()).abs() < 1e-6 {
                format!("{x:.0}")
            } else {
                String::new()
            }
        })
        .label_style((SANS, 13))
        .axis_desc_style((SANS, 14))
        .light_line_style(WHITE)
        .draw()
        .map_err(err)?;
    let series: [Series<'_>; 4] = [
        (&p.p50[..], BLUE, "tracks → command p50 (real time)"),
        (&p.p99[..], ORANGE, "tracks → command p99 (real time)"),
        (&p.cpu[..], GREEN, "CPU per tick, all processes (real time)"),
        (&p.eval_cpu[..], PURPLE, "CPU per tick, in-process episode"),
    ];
    for (points, colour, label) in series {
        if points.is_empty() {
            continue;
        }
        chart
            .draw_series(LineSeries::new(
                points.iter().copied(),
                colour.stroke_width(2),
            ))
            .map_err(err)?
            .label(label)
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 24, y)], colour.stroke_width(3)));
        chart
            .draw_series(
                points
                    .iter()
                    .map(|&(x, y)| Circle::new((x, y), 4, colour.filled())),
            )
            .map_err(err)?;
    }
    chart
        .draw_series(DashedLineSeries::new(
            [(0.0, budget), (x_hi + 1.0, budget)],
            10,
            6,
            RED.stroke_width(2),
        ))
        .map_err(err)?
        .label(format!("tracks → command budget {budget} ms"))
        .legend(|(x, y)| PathElement::new([(x, y), (x + 24, y)], RED.stroke_width(2)));
    for (x, y, label) in &p.extra {
        chart
            .draw_series([
                TriangleMarker::new((*x, *y), 7, ORANGE.filled()),
                TriangleMarker::new((*x, *y), 7, BLACK.stroke_width(1)),
            ])
            .map_err(err)?;
        chart
            .draw_series([Text::new(
                format!("{label}: p99 {y:.1} ms"),
                (*x, *y),
                (SANS, 13).into_font(),
            )])
            .map_err(err)?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(180, 180, 180))
        .label_font((SANS, 13))
        .draw()
        .map_err(err)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scaling::tests::report;

    #[test]
    fn points_go_to_their_axis_and_the_rest_are_marked() {
        let r = report();
        let (people, robots) = panels(&r);
        // 1×1 is on the people axis (1 robot); 4×2 is on the robots axis (4 people).
        assert_eq!(people.p99, vec![(1.0, 12.0)]);
        assert_eq!(robots.p99, vec![(2.0, 31.0)]);
        assert_eq!(people.eval_cpu, vec![(1.0, 10.0)]);
        assert!(people.extra.is_empty() && robots.extra.is_empty());
        let mut r = r;
        r.pipeline[1].people = 8;
        let (_, robots) = panels(&r);
        assert_eq!(
            robots.extra,
            vec![(2.0, 31.0, "8 people × 2 robots".into())]
        );
    }

    #[test]
    fn the_picture_is_written_with_text_on_it() {
        let dir = std::env::temp_dir().join(format!("fonav-scaling-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        let path = dir.join("scaling.png");
        draw(&path, &report()).expect("drawn");
        let img = image::open(&path).expect("a PNG").to_rgb8();
        assert_eq!(img.dimensions(), SIZE);
        // Dark pixels: the title, axis labels and legend text (none without a font).
        let dark = img.pixels().filter(|p| p[0] < 80 && p[1] < 80).count();
        assert!(dark > 2000, "{dark} dark pixels");
        // The red budget line is there.
        let red = img
            .pixels()
            .filter(|p| p[0] > 200 && p[1] < 60 && p[2] < 60)
            .count();
        assert!(red > 200, "{red} red pixels");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
