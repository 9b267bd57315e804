//! Noisy constant-velocity prediction (nCVM, the authors' sampling baseline, reference §8).

use fonav_rt_config::PredictorConfig;
use fonav_shared_types::{Prediction, Predictor, Track};
use glam::DVec2;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// The noisy constant-velocity model: `samples` futures per person, each keeping the last
/// displacement `Δ = last − second-last` (per tick) but with its heading turned by one angle
/// φ ~ N(0, σ) held for the whole horizon.
///
/// Sample 0 is always the pure CVM future `current + k·Δ` (φ = 0), as in the authors' code, so
/// the most likely future is never lost to noise. Every sample keeps the speed |Δ|: the model
/// spreads headings, not speeds. A person seen fewer than two times cannot be extrapolated and
/// is predicted to stand still (every sample at the current position); a track with no position
/// at all gets no samples, rather than a phantom at the origin.
///
/// The generator is seeded and owned by the predictor, so a run is reproducible from its seed
/// and its sequence of calls.
#[derive(Debug, Clone)]
pub struct NoisyConstantVelocity {
    samples: usize,
    sigma_deg: f64,
    heading: Normal<f64>,
    rng: ChaCha8Rng,
}

impl NoisyConstantVelocity {
    /// `samples` futures per person (0 acts as 1: sample 0 always exists) with heading noise
    /// σ = `sigma_deg` degrees, drawn from a ChaCha8 generator seeded with `seed`.
    ///
    /// # Panics
    /// If `sigma_deg` is negative or not finite.
    pub fn new(samples: usize, sigma_deg: f64, seed: u64) -> Self {
        assert!(
            sigma_deg.is_finite() && sigma_deg >= 0.0,
            "nCVM heading noise must be finite and >= 0 degrees, got {sigma_deg}"
        );
        let heading = Normal::new(0.0, sigma_deg.to_radians()).expect("finite sigma");
        Self {
            samples: samples.max(1),
            sigma_deg,
            heading,
            rng: ChaCha8Rng::seed_from_u64(seed),
        }
    }

    /// The model configured by `[predictor]` (`ncvm_samples`, `ncvm_sigma_deg`).
    pub fn from_config(cfg: &PredictorConfig, seed: u64) -> Self {
        Self::new(cfg.ncvm_samples, cfg.ncvm_sigma_deg, seed)
    }

    /// Restarts the generator, e.g. at the start of an episode, so that episodes do not depend
    /// on how many ticks earlier ones ran.
    pub fn reseed(&mut self, seed: u64) {
        self.rng = ChaCha8Rng::seed_from_u64(seed);
    }

    /// Samples per person and step.
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// Heading noise σ in degrees.
    pub fn sigma_deg(&self) -> f64 {
        self.sigma_deg
    }
}

impl Predictor for NoisyConstantVelocity {
    fn name(&self) -> &str {
        "ncvm"
    }

    fn predict(&mut self, tracks: &[Track], horizon: usize, out: &mut Prediction) {
        out.ids.clear();
        // resize_with in place (not clear + push) keeps last tick's inner allocations.
        out.samples.resize_with(tracks.len(), Vec::new);
        for (track, steps) in tracks.iter().zip(out.samples.iter_mut()) {
            out.ids.push(track.id);
            steps.resize_with(horizon, Vec::new);
            steps.iter_mut().for_each(Vec::clear);
            let Some(current) = track.current() else {
                continue;
            };
            let delta = track.last_step();
            for sample in 0..self.samples {
                // Standing still has no heading to perturb; skipping the draw changes nothing
                // but the generator's position.
                let d = if sample == 0 || delta == DVec2::ZERO {
                    delta
                } else {
                    DVec2::from_angle(self.heading.sample(&mut self.rng)).rotate(delta)
                };
                for (k, s) in steps.iter_mut().enumerate() {
                    // Same expression as `ConstantVelocity`, so sample 0 matches it bit for bit.
                    s.push(current + (k as f64 + 1.0) * d);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ConstantVelocity;

    fn walkers() -> Vec<Track> {
        vec![
            Track {
                id: 3,
                history: vec![
                    DVec2::new(0.0, 0.0),
                    DVec2::new(0.2, 0.1),
                    DVec2::new(0.5, 0.1),
                ],
            },
            Track {
                id: 4,
                history: vec![DVec2::new(4.0, 1.0), DVec2::new(3.9, 1.25)],
            },
        ]
    }

    fn predict(model: &mut impl Predictor, tracks: &[Track], horizon: usize) -> Prediction {
        let mut out = Prediction::default();
        model.predict(tracks, horizon, &mut out);
        out
    }

    #[test]
    fn sample_zero_is_exactly_the_constant_velocity_prediction() {
        let tracks = walkers();
        let cvm = predict(&mut ConstantVelocity, &tracks, 20);
        let ncvm = predict(&mut NoisyConstantVelocity::new(20, 10.0, 1), &tracks, 20);
        assert_eq!(ncvm.ids, cvm.ids);
        for (n, c) in ncvm.samples.iter().zip(&cvm.samples) {
            assert_eq!(n.len(), 20);
            for (ns, cs) in n.iter().zip(c) {
                assert_eq!(ns.len(), 20);
                assert_eq!(ns[0], cs[0]);
            }
        }
    }

    #[test]
    fn every_sample_keeps_the_speed() {
        let tracks = walkers();
        let out = predict(&mut NoisyConstantVelocity::new(50, 30.0, 2), &tracks, 20);
        for (track, steps) in tracks.iter().zip(&out.samples) {
            let n = track.history.len();
            let (current, speed) = (
                track.history[n - 1],
                (track.history[n - 1] - track.history[n - 2]).length(),
            );
            for (k, step) in steps.iter().enumerate() {
                for p in step {
                    let want = (k as f64 + 1.0) * speed;
                    assert!(
                        ((*p - current).length() - want).abs() <= 1e-12 * want,
                        "{p} at step {k}"
                    );
                }
            }
        }
    }

    #[test]
    fn heading_noise_has_the_configured_spread_and_is_constant_over_the_horizon() {
        let track = Track {
            id: 1,
            history: vec![DVec2::new(1.0, 1.0), DVec2::new(1.3, 1.2)],
        };
        let delta = DVec2::new(0.3, 0.2);
        let out = predict(&mut NoisyConstantVelocity::new(2001, 10.0, 3), &[track], 5);
        let steps = &out.samples[0];
        let angles: Vec<f64> = (1..2001)
            .map(|s| {
                let d = steps[0][s] - DVec2::new(1.3, 1.2);
                // A sample's heading does not drift: step 5 lies along step 1's displacement.
                let d5 = steps[4][s] - DVec2::new(1.3, 1.2);
                assert!(d.perp_dot(d5).abs() < 1e-12);
                delta.angle_to(d).to_degrees()
            })
            .collect();
        let mean = angles.iter().sum::<f64>() / angles.len() as f64;
        let std =
            (angles.iter().map(|a| (a - mean).powi(2)).sum::<f64>() / angles.len() as f64).sqrt();
        assert!(mean.abs() < 1.0, "mean heading offset {mean}°");
        assert!((std - 10.0).abs() < 1.0, "heading std {std}°");
    }

    #[test]
    fn the_same_seed_gives_the_same_futures() {
        let tracks = walkers();
        let (mut a, mut b) = (
            NoisyConstantVelocity::new(20, 10.0, 7),
            NoisyConstantVelocity::new(20, 10.0, 7),
        );
        // Over several ticks, since the generator carries on between calls.
        for _ in 0..3 {
            assert_eq!(predict(&mut a, &tracks, 20), predict(&mut b, &tracks, 20));
        }
        let other = predict(&mut NoisyConstantVelocity::new(20, 10.0, 8), &tracks, 20);
        assert_ne!(predict(&mut a, &tracks, 20), other);
        a.reseed(8);
        assert_eq!(predict(&mut a, &tracks, 20), other);
    }

    #[test]
    fn fewer_than_two_positions_stand_still() {
        let tracks = [
            Track {
                id: 1,
                history: vec![DVec2::new(2.0, -1.0)],
            },
            Track {
                id: 2,
                history: vec![],
            },
        ];
        let out = predict(&mut NoisyConstantVelocity::new(20, 10.0, 4), &tracks, 20);
        assert_eq!(out.ids, vec![1, 2]);
        for step in &out.samples[0] {
            assert_eq!(step, &vec![DVec2::new(2.0, -1.0); 20]);
        }
        assert!(out.samples[1].iter().all(Vec::is_empty));
        assert_eq!(out.samples[1].len(), 20);
    }

    #[test]
    fn reuses_the_output_across_ticks_with_fewer_people() {
        let mut model = NoisyConstantVelocity::new(5, 10.0, 5);
        let mut out = Prediction::default();
        model.predict(&walkers(), 20, &mut out);
        model.predict(&walkers()[..1], 10, &mut out);
        assert_eq!(
            (out.ids.len(), out.samples.len(), out.samples[0].len()),
            (1, 1, 10)
        );
        assert!(out.samples[0].iter().all(|s| s.len() == 5));
    }

    #[test]
    fn from_config_reads_the_predictor_section() {
        let cfg = fonav_rt_config::Config::builder().build().unwrap();
        let model = NoisyConstantVelocity::from_config(&cfg.predictor, 0);
        assert_eq!((model.samples(), model.sigma_deg()), (20, 10.0));
        assert_eq!(model.name(), "ncvm");
    }
}
