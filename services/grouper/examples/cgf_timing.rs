//! Times one CGF call on a busy scene: 15 people × 100 samples × 20 steps (1500 points per
//! step), once with samples spreading by 5 cm per step (σ = 1 m at step 20, heavy overlap) and
//! once with tight 2 cm clumps (many points per grid cell).
//!
//! `cargo run --release -p fonav-grouper --example cgf_timing`

use fonav_grouper::Cgf;
use fonav_rt_config::Config;
use fonav_shared_types::{Grouper, ObstacleForecast, Prediction, Track};
use glam::DVec2;
use std::time::Instant;

/// xorshift64*: enough randomness for a timing scene without a dependency.
struct Rng(u64);

impl Rng {
    fn unit(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Roughly normal (sum of uniforms), unit variance.
    fn normal(&mut self) -> f64 {
        (0..12).map(|_| self.unit()).sum::<f64>() - 6.0
    }
}

fn scene(rng: &mut Rng, spread: impl Fn(usize) -> f64, spacing: f64) -> (Vec<Track>, Prediction) {
    let (people, samples, steps) = (15, 100, 20);
    let mut tracks = Vec::new();
    let mut prediction = Prediction::default();
    for p in 0..people {
        let start = DVec2::new((p % 5) as f64 * spacing, (p / 5) as f64 * spacing);
        let velocity = DVec2::new(0.3, 0.05 * (p as f64 - 7.0));
        tracks.push(Track {
            id: p as u32,
            history: vec![start - velocity, start],
        });
        prediction.ids.push(p as u32);
        prediction.samples.push(
            (1..=steps)
                .map(|k| {
                    let mean = start + k as f64 * velocity;
                    (0..samples)
                        .map(|_| mean + spread(k) * DVec2::new(rng.normal(), rng.normal()))
                        .collect()
                })
                .collect(),
        );
    }
    (tracks, prediction)
}

fn time(name: &str, cgf: &mut Cgf, tracks: &[Track], prediction: &Prediction) {
    let mut out = ObstacleForecast::default();
    cgf.group(tracks, prediction, &mut out); // warm-up: buffers grow here
    let reps = 200;
    let t = Instant::now();
    for _ in 0..reps {
        cgf.group(tracks, prediction, &mut out);
    }
    let per_call = t.elapsed().as_secs_f64() / reps as f64;
    let steps = out.slots.len() - 1;
    let ellipses: usize = out.slots[1..].iter().map(Vec::len).sum();
    println!(
        "{name:<28} {:8.1} µs/call  {:6.1} µs/step  ({ellipses} ellipses over {steps} steps)",
        per_call * 1e6,
        per_call * 1e6 / steps as f64
    );
}

fn main() {
    let cfg = Config::builder().build().expect("default config");
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let mut cgf = Cgf::new(&cfg.cgf, cfg.pedestrian.radius_m.get());
    let (tracks, typical) = scene(&mut rng, |k| 0.05 * k as f64, 2.0);
    time("spread (σ = 5 cm × step)", &mut cgf, &tracks, &typical);
    let (tracks, dense) = scene(&mut rng, |_| 0.02, 0.0);
    time("clumped (σ = 2 cm)", &mut cgf, &tracks, &dense);
}
