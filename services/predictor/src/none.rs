//! The absent predictor: for controllers that react only to people's current positions.

use fonav_shared_types::{Prediction, Predictor, Track};

/// Predicts nothing (every person gets no samples), as the authors run RPP and TEB.
#[derive(Debug, Clone, Default)]
pub struct NoPrediction;

impl Predictor for NoPrediction {
    fn name(&self) -> &str {
        "none"
    }

    fn predict(&mut self, tracks: &[Track], _horizon: usize, out: &mut Prediction) {
        out.clear();
        out.ids.extend(tracks.iter().map(|t| t.id));
        out.samples.resize_with(tracks.len(), Vec::new);
    }
}
