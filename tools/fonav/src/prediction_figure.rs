//! The Table II picture: for one crossroad history, the true distribution of the next 4 s (all
//! 20 steps summed) beside each predictor's, on the predictor's crop with the scene greyed.

use crate::error::CliError;
use plotters::prelude::*;
use std::path::Path;

/// Pixels per crop pixel in the figure.
const ZOOM: u32 = 4;

/// One panel: a name and a row-major `side × side` intensity (any scale).
pub struct Panel {
    /// What it shows (for the caller's caption).
    pub title: String,
    /// Intensity per crop pixel, row 0 at the top.
    pub values: Vec<f64>,
}

/// A perceptual-ish ramp from dark blue through green to yellow (viridis' end points).
fn ramp(t: f64) -> RGBColor {
    let t = t.clamp(0.0, 1.0);
    let lerp = |a: f64, b: f64, c: f64| {
        if t < 0.5 {
            a + (b - a) * t * 2.0
        } else {
            b + (c - b) * (t - 0.5) * 2.0
        }
    };
    RGBColor(
        lerp(68.0, 33.0, 253.0) as u8,
        lerp(1.0, 145.0, 231.0) as u8,
        lerp(84.0, 140.0, 37.0) as u8,
    )
}

/// Writes the panels side by side as a PNG; `scene` (1 free, 0 occupied) is drawn grey where
/// occupied and the history as white dots (`history_px`: continuous crop pixels).
pub fn write(
    path: &Path,
    side: usize,
    scene: &[f32],
    history_px: &[(f64, f64)],
    panels: &[Panel],
) -> Result<(), CliError> {
    let panel = side as u32 * ZOOM;
    // No titles: plotters is built without a font backend here; callers list the panel order.
    let (title_h, gap) = (8u32, 8u32);
    let w = panels.len() as u32 * (panel + gap) + gap;
    let h = panel + title_h + gap;
    let err = |e: String| CliError::Run(format!("drawing {}: {e}", path.display()));
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)
            .map_err(CliError::io(format!("creating {}", dir.display())))?;
    }
    let root = BitMapBackend::new(path, (w, h)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    for (i, p) in panels.iter().enumerate() {
        let x0 = gap as i32 + i as i32 * (panel + gap) as i32;
        let y0 = title_h as i32;
        // Square root: the far tails of a 4 s forecast would vanish on a linear scale.
        let max = p.values.iter().copied().fold(0.0, f64::max).max(1e-300);
        for r in 0..side {
            for c in 0..side {
                let v = (p.values[r * side + c] / max).sqrt();
                let colour = if scene[r * side + c] == 0.0 && v < 0.05 {
                    RGBColor(150, 150, 150)
                } else {
                    ramp(v)
                };
                let (x, y) = (x0 + (c as u32 * ZOOM) as i32, y0 + (r as u32 * ZOOM) as i32);
                root.draw(&Rectangle::new(
                    [(x, y), (x + ZOOM as i32, y + ZOOM as i32)],
                    colour.filled(),
                ))
                .map_err(|e| err(e.to_string()))?;
            }
        }
        for &(u, v) in history_px {
            let at = (x0 + (u * ZOOM as f64) as i32, y0 + (v * ZOOM as f64) as i32);
            root.draw(&Circle::new(at, 3, WHITE.filled()))
                .map_err(|e| err(e.to_string()))?;
        }
    }
    root.present().map_err(|e| err(e.to_string()))
}
