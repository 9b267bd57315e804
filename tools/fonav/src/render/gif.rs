//! The episode as an animated GIF: the map on the left, the side panel (time, speeds, legend)
//! on the right.

use super::panel::{self, Panel};
use super::{Scene, Snapshot, Trails, draw_frame};
use crate::error::CliError;
use fonav_shared_types::Pose;
use fonav_sim::Collision;
use plotters::prelude::*;
use std::path::Path;

/// A GIF of frames over the whole map.
pub(crate) struct Gif<'a> {
    pub(crate) path: &'a Path,
    pub(crate) scene: Scene<'a>,
    /// Pixels per metre.
    pub(crate) scale: f64,
    pub(crate) delay_ms: u32,
    /// Marked on the last frame (how the episode ended).
    pub(crate) contact: Option<Collision>,
    /// Extra copies of the last frame, so a looping viewer holds on the ending.
    pub(crate) hold_frames: usize,
}

impl Gif<'_> {
    /// Writes `frames` (trails start at `start`).
    pub(crate) fn write(&self, start: &[Pose], frames: &[Snapshot]) -> Result<(), CliError> {
        let path = self.path;
        let (min, max) = self.scene.bounds();
        let size = ((max - min) * self.scale).ceil();
        let (map_w, map_h) = (size.x as u32, size.y as u32);
        let panel = Panel {
            scene: self.scene,
            tick_s: self.scene.config.timing.tick_s.get(),
            robots: start.len(),
            // A record (what `fonav run` draws from) keeps no plans or ellipses.
            plans: frames.iter().any(|f| !f.plans.is_empty()),
            ellipses: frames.iter().any(|f| !f.ellipses.is_empty()),
        };
        let (w, h) = (map_w + panel::WIDTH, map_h.max(panel.height()));
        let root = BitMapBackend::gif(path, (w, h), self.delay_ms)
            .map_err(|e| CliError::Run(format!("{}: {e}", path.display())))?
            .into_drawing_area();
        let draw_err = |e: DrawingAreaErrorKind<_>| {
            CliError::Run(format!("drawing {}: {e:?}", path.display()))
        };
        let (left, side) = root.split_horizontally(map_w);
        let (map, below) = left.split_vertically(map_h);
        // The window is the map's bounds stretched to whole pixels, so a metre is `scale` px.
        let window = (min, min + size / self.scale);
        let mut trails = Trails::new(start);
        for (k, snap) in frames.iter().enumerate() {
            trails.push(snap);
            let last = k + 1 == frames.len();
            let contact = if last { self.contact } else { None };
            below.fill(&WHITE).map_err(draw_err)?;
            draw_frame(&map, &self.scene, window, &trails, snap, contact).map_err(draw_err)?;
            panel.draw(&side, snap, contact).map_err(draw_err)?;
            root.present().map_err(draw_err)?;
            if last {
                for _ in 0..self.hold_frames {
                    root.present().map_err(draw_err)?;
                }
            }
        }
        Ok(())
    }
}
