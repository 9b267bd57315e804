//! The predictor's input tensor, agent-centric (ARCHITECTURE: "Predictor input is
//! agent-centric"): a square crop centred on the person's current position with
//! `history` distance-map channels and one scene channel (§6.2 of the reference notes).
//!
//! Channel i < history: D(u, v) = ‖c(u, v) − p_i‖ / max_{u,v} ‖c − p_i‖, with c(u, v) the pixel
//! centre and p_i the i-th of the last `history` positions (oldest first; a short history is
//! padded at the end with its last position, as the authors'). Channel `history`: the scene,
//! free = 1, occupied = 0, from fonav's own rasteriser (never the authors' viridis grey levels).
//! Layout C × H × W, row 0 at the top (largest y). The Python training code must build the same
//! tensor from the same definition.

use fonav_shared_types::StaticMap;
use fonav_shared_types::raster::{Grid, rasterise_into};
use glam::DVec2;

/// Size and resolution of the crop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InputSpec {
    /// Crop width and height, pixels.
    pub crop_px: usize,
    /// Metres per pixel.
    pub resolution: f64,
    /// Past positions used (distance-map channels).
    pub history: usize,
}

impl InputSpec {
    /// The crop of the configuration's `[predictor]` table.
    pub fn from_config(c: &fonav_rt_config::PredictorConfig) -> Self {
        Self {
            crop_px: c.crop_px,
            resolution: c.resolution_m_px,
            history: c.history,
        }
    }

    /// Channels of the tensor: the distance maps plus the scene.
    pub fn channels(&self) -> usize {
        self.history + 1
    }

    /// Values in one person's tensor.
    pub fn len(&self) -> usize {
        self.channels() * self.crop_px * self.crop_px
    }

    /// True for a degenerate, zero-sized crop.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The crop grid of a person now at `centre`.
    pub fn grid(&self, centre: DVec2) -> Grid {
        Grid::centred(centre, self.resolution, self.crop_px, self.crop_px)
    }

    /// Writes one person's tensor for `history` (oldest first, last = now) into `out`
    /// (`self.len()` values). Returns the crop grid, or `None` for an empty history.
    ///
    /// # Panics
    /// If `out.len() != self.len()`.
    pub fn write(&self, map: &StaticMap, history: &[DVec2], out: &mut [f32]) -> Option<Grid> {
        assert_eq!(out.len(), self.len(), "input buffer has the wrong size");
        let now = *history.last()?;
        let grid = self.grid(now);
        let hw = self.crop_px * self.crop_px;
        let from = history.len().saturating_sub(self.history);
        let recent = &history[from..];
        for i in 0..self.history {
            // Pad at the end with the latest position when the history is short.
            let p = grid.world_to_pixel(*recent.get(i).unwrap_or(&now));
            let channel = &mut out[i * hw..(i + 1) * hw];
            let mut max = 0.0f32;
            for (row, line) in channel.chunks_exact_mut(self.crop_px).enumerate() {
                for (col, v) in line.iter_mut().enumerate() {
                    let d = DVec2::new(col as f64 + 0.5, row as f64 + 0.5).distance(p) as f32;
                    *v = d;
                    max = max.max(d);
                }
            }
            if max > 0.0 {
                channel.iter_mut().for_each(|v| *v /= max);
            }
        }
        rasterise_into(map, &grid, &mut out[self.history * hw..]);
        Some(grid)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fonav_shared_types::{MapSpec, StaticMap};

    fn map() -> StaticMap {
        // 20 m square with one box [1, 3] × [−1, 1] to the right of the origin.
        StaticMap::from_spec(&MapSpec {
            name: "t".into(),
            boundary: vec![[-10.0, -10.0], [10.0, -10.0], [10.0, 10.0], [-10.0, 10.0]],
            obstacles: vec![vec![[1.0, -1.0], [3.0, -1.0], [3.0, 1.0], [1.0, 1.0]]],
        })
        .unwrap()
    }

    #[test]
    fn distance_maps_by_hand() {
        // 4×4 crop at 1 m/px around the origin: pixel centres at ±0.5, ±1.5.
        let spec = InputSpec {
            crop_px: 4,
            resolution: 1.0,
            history: 2,
        };
        let mut out = vec![0.0; spec.len()];
        let hist = [DVec2::new(-1.5, 1.5), DVec2::ZERO];
        spec.write(&map(), &hist, &mut out).unwrap();
        // Channel 0: p_0 is the top-left pixel's centre; the farthest centre (bottom-right) is
        // 3√2 away, so the top-left value is 0 and its right neighbour 1/(3√2).
        assert_eq!(out[0], 0.0);
        assert!((out[1] - 1.0 / (3.0 * 2f32.sqrt())).abs() < 1e-6);
        assert_eq!(out[15], 1.0);
        // Channel 1: now at the centre; the corners are farthest, the 4 middle pixels equal.
        let c1 = &out[16..32];
        assert_eq!(c1[0], 1.0);
        assert!((c1[5] - c1[10]).abs() < 1e-7 && (c1[5] - 1.0 / 3.0).abs() < 1e-6);
    }

    #[test]
    fn short_history_is_padded_and_scene_comes_from_the_map() {
        let spec = InputSpec {
            crop_px: 4,
            resolution: 1.0,
            history: 3,
        };
        let mut out = vec![0.0; spec.len()];
        spec.write(&map(), &[DVec2::ZERO], &mut out).unwrap();
        // All three distance channels are the same map (padded with the one position).
        assert_eq!(out[..16], out[16..32]);
        assert_eq!(out[16..32], out[32..48]);
        // Scene: the box covers pixel centres x = 1.5, y = ±0.5 (columns 3, rows 1 and 2).
        let scene = &out[48..];
        let occupied: Vec<usize> = (0..16).filter(|&i| scene[i] == 0.0).collect();
        assert_eq!(occupied, vec![7, 11]);
        assert_eq!(spec.write(&map(), &[], &mut out), None);
    }
}
