//! Constant-velocity prediction: each person keeps the displacement of their last tick.

use fonav_shared_types::{Prediction, Predictor, Track};

/// The constant-velocity model (CVM): one sample per step, `current + k·(last − previous)`.
/// A person seen only once is predicted to stand still.
#[derive(Debug, Clone, Default)]
pub struct ConstantVelocity;

impl Predictor for ConstantVelocity {
    fn name(&self) -> &str {
        "cvm"
    }

    fn predict(&mut self, tracks: &[Track], horizon: usize, out: &mut Prediction) {
        out.ids.clear();
        out.samples.resize_with(tracks.len(), Vec::new);
        for (track, steps) in tracks.iter().zip(out.samples.iter_mut()) {
            out.ids.push(track.id);
            // A track with no position yet gets no samples (never a phantom at the origin).
            let Some(current) = track.current() else {
                steps.clear();
                continue;
            };
            let delta = track.last_step();
            steps.resize_with(horizon, Vec::new);
            for (k, s) in steps.iter_mut().enumerate() {
                s.clear();
                s.push(current + (k as f64 + 1.0) * delta);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec2;

    #[test]
    fn extrapolates_the_last_displacement() {
        let tracks = [
            Track {
                id: 7,
                history: vec![
                    DVec2::new(0.0, 0.0),
                    DVec2::new(0.2, 0.1),
                    DVec2::new(0.5, 0.1),
                ],
            },
            Track {
                id: 9,
                history: vec![DVec2::new(2.0, 2.0)],
            },
        ];
        let mut out = Prediction::default();
        ConstantVelocity.predict(&tracks, 20, &mut out);
        assert_eq!(out.ids, vec![7, 9]);
        assert_eq!(out.samples[0].len(), 20);
        // 20 steps of (0.3, 0) from (0.5, 0.1).
        assert!((out.samples[0][19][0] - DVec2::new(6.5, 0.1)).length() < 1e-12);
        assert!((out.samples[0][0][0] - DVec2::new(0.8, 0.1)).length() < 1e-12);
        assert_eq!(out.samples[1][19][0], DVec2::new(2.0, 2.0));
    }
}
