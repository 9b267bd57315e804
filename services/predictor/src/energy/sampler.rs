//! [`MapSampler`]: the sampling half of the learned predictor. Draws the seeded samples CGF
//! clusters from a stack of probability maps. In-process it runs right after
//! [`MapInference`](super::MapInference); in the pipeline it runs in the grouper, on the stack
//! the predictor published in shared memory — the same code and the same random stream either
//! way, which is what makes the two modes give identical runs.

use super::maps::sample;
use fonav_shared_types::{MapStack, PersonMaps, Prediction, Track};
use glam::DVec2;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Draws samples from probability-map stacks (see the module docs).
#[derive(Debug, Clone)]
pub struct MapSampler {
    samples_per_map: usize,
    rng: ChaCha8Rng,
    cdf: Vec<f64>,
}

impl MapSampler {
    /// A sampler drawing `samples_per_map` samples per map from a ChaCha8 stream seeded with
    /// `seed`.
    pub fn new(samples_per_map: usize, seed: u64) -> Self {
        Self {
            samples_per_map,
            rng: ChaCha8Rng::seed_from_u64(seed),
            cdf: Vec::new(),
        }
    }

    /// Fills `out` for `tracks` from `people` (one per track) and `stack` (one person per
    /// [`PersonMaps::Mapped`] entry, in order); `horizon` steps per person.
    pub fn sample(
        &mut self,
        tracks: &[Track],
        people: &[PersonMaps],
        stack: MapStack<'_>,
        horizon: usize,
        out: &mut Prediction,
    ) {
        let (maps_per_person, map_len) = (stack.maps_per_person, stack.map_len);
        out.ids.clear();
        out.samples.resize_with(tracks.len(), Vec::new);
        let mut slot = 0;
        for ((track, person), steps) in tracks.iter().zip(people).zip(out.samples.iter_mut()) {
            out.ids.push(track.id);
            steps.resize_with(horizon, Vec::new);
            steps.iter_mut().for_each(Vec::clear);
            let h = &track.history;
            match person {
                PersonMaps::Dropped => {}
                PersonMaps::Standing => {
                    // As many samples as a map gives: CGF weighs people by their sample counts.
                    let now = h[h.len() - 1];
                    let n = self.samples_per_map;
                    steps.iter_mut().for_each(|s| s.extend((0..n).map(|_| now)));
                }
                PersonMaps::Mapped(grid) => {
                    for (k, s) in steps.iter_mut().enumerate() {
                        let at = (slot * maps_per_person + k) * map_len;
                        let p = &stack.maps[at..at + map_len];
                        sample(
                            p,
                            grid,
                            self.samples_per_map,
                            &mut self.rng,
                            &mut self.cdf,
                            s,
                        );
                    }
                    slot += 1;
                }
                PersonMaps::ConstantVelocity => {
                    let now = h[h.len() - 1];
                    let d = if h.len() > 1 {
                        now - h[h.len() - 2]
                    } else {
                        DVec2::ZERO
                    };
                    for (k, s) in steps.iter_mut().enumerate() {
                        s.push(now + (k as f64 + 1.0) * d);
                    }
                }
            }
        }
    }
}
