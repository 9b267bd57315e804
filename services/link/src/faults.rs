//! Network faults injected on the receiving side of a link: a fixed delay and a loss rate, drawn
//! from a seeded generator so that a fault campaign repeats.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Delay and loss applied to every message a link takes in.
#[derive(Debug, Clone)]
pub struct Faults {
    delay_ns: u64,
    loss: f64,
    rng: ChaCha8Rng,
    /// Messages dropped so far.
    pub lost: u64,
}

impl Faults {
    /// `delay_ms` ≥ 0 added to every message, `loss_pct` in [0, 100] of them dropped.
    pub fn new(delay_ms: f64, loss_pct: f64, seed: u64) -> Result<Self, String> {
        if !(delay_ms.is_finite() && (0.0..=10_000.0).contains(&delay_ms)) {
            return Err(format!("--link-delay {delay_ms} ms: must be in [0, 10000]"));
        }
        if !(loss_pct.is_finite() && (0.0..=100.0).contains(&loss_pct)) {
            return Err(format!("--link-loss {loss_pct} %: must be in [0, 100]"));
        }
        Ok(Self {
            delay_ns: (delay_ms * 1e6) as u64,
            loss: loss_pct / 100.0,
            rng: ChaCha8Rng::seed_from_u64(seed),
            lost: 0,
        })
    }

    /// No faults.
    pub fn none() -> Self {
        Self::new(0.0, 0.0, 0).expect("zero faults are valid")
    }

    /// True when messages may be lost (refused in lockstep, which waits for every one).
    pub fn lossy(&self) -> bool {
        self.loss > 0.0
    }

    /// When a message that arrived at `now_ns` is to be published, or `None`: lost.
    pub fn admit(&mut self, now_ns: u64) -> Option<u64> {
        if self.loss > 0.0 && self.rng.random::<f64>() < self.loss {
            self.lost += 1;
            return None;
        }
        Some(now_ns + self.delay_ns)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn delay_is_added_and_loss_is_seeded() {
        let mut f = Faults::new(50.0, 0.0, 1).unwrap();
        assert_eq!(f.admit(1_000), Some(50_001_000));
        let draw = |seed| {
            let mut f = Faults::new(0.0, 5.0, seed).unwrap();
            let kept: Vec<bool> = (0..10_000).map(|_| f.admit(0).is_some()).collect();
            (kept, f.lost)
        };
        let (a, lost) = draw(7);
        assert_eq!(a, draw(7).0, "the same seed drops the same messages");
        // 5 % of 10 000: binomial standard deviation ≈ 22, so ±100 is over 4 sigma.
        assert!((400..=600).contains(&lost), "{lost}");
        assert!(Faults::new(0.0, 100.0, 1).unwrap().admit(0).is_none());
    }

    #[test]
    fn out_of_range_faults_are_refused() {
        assert!(Faults::new(-1.0, 0.0, 1).is_err());
        assert!(Faults::new(0.0, 101.0, 1).is_err());
        assert!(Faults::new(f64::NAN, 0.0, 1).is_err());
        assert!(!Faults::none().lossy());
    }
}
