//! Ground truth for evaluating predicted distributions (the paper's Table II): histories on the
//! crossroad and many simulated continuations of each, drawn with the dataset's own rules.
//!
//! A case walks one crossroad pedestrian from (5, 0) towards the junction at (5, 5) until it is
//! `ahead_m` short of it, keeps its last 5 positions as the history, then branches: each
//! continuation picks a track uniformly (forward, left, or right with the exit drawn in
//! y ∈ [3, 7)), as the dataset's 100/100/100 split does, and walks 20 more ticks with fresh
//! stagger noise. The spread of the continuations is the true predictive distribution the
//! models should match; continuation 0 serves as the "observed" future for minADE / minFDE.

use super::rules::{CROSSROAD_SPEED, CROSSROAD_STAGGER, crossroad_route};
use super::{FUTURE, PAST, TS, stream_rng};
use crate::pedestrian::{Gait, Pedestrian};
use glam::DVec2;
use rand::Rng;

/// Continuation streams start here, so they never share numbers with the history's stream.
const CONTINUATION_STREAM: u64 = 1 << 40;

/// One history and its simulated futures.
#[derive(Debug, Clone, PartialEq)]
pub struct ContinuationCase {
    /// The last `PAST + 1` positions, oldest first (last = now). World metres.
    pub history: Vec<DVec2>,
    /// `continuations[j][k]` = position k + 1 ticks after now in continuation j.
    pub continuations: Vec<[DVec2; FUTURE]>,
}

/// `cases` crossroad histories, case i stopping `ahead_m[i % len]` before the junction, each with
/// `continuations` futures. Deterministic in `seed`.
pub fn crossroad_continuations(
    cases: usize,
    continuations: usize,
    ahead_m: &[f64],
    seed: u64,
) -> Vec<ContinuationCase> {
    let gait = Gait {
        speed: CROSSROAD_SPEED,
        stagger: CROSSROAD_STAGGER,
        social_force: None,
        blend_desired_heading: false,
    };
    (0..cases)
        .map(|i| {
            let mut rng = stream_rng(seed, i as u64);
            // The track does not matter before the junction; forward keeps the route simple.
            let route = crossroad_route(0, &mut rng);
            let mut walker = Pedestrian::new(i as u32, route[0], &route, gait.clone());
            let stop_y = 5.0 - ahead_m[i % ahead_m.len().max(1)];
            while walker.position.y < stop_y || walker.history.len() < PAST + 1 {
                walker.step(TS, &[], &mut rng);
            }
            let history = walker.history[walker.history.len() - (PAST + 1)..].to_vec();
            let futures = (0..continuations)
                .map(|j| {
                    let stream = CONTINUATION_STREAM + ((i as u64) << 20) + j as u64;
                    let mut rng = stream_rng(seed, stream);
                    let track = rng.random_range(0..3u32);
                    let mut w = walker.rerouted(&crossroad_route(track, &mut rng));
                    std::array::from_fn(|_| {
                        w.step(TS, &[], &mut rng);
                        w.position
                    })
                })
                .collect();
            ContinuationCase {
                history,
                continuations: futures,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn continuations_share_the_history_and_fan_out_into_three_exits() {
        let cases = crossroad_continuations(2, 300, &[1.0, 2.0], 1);
        assert_eq!(cases.len(), 2);
        for (c, ahead) in cases.iter().zip([1.0, 2.0]) {
            assert_eq!(c.history.len(), 5);
            let now = c.history[4];
            // Stopped within one tick's walk (≤ 0.2 m + 0.04 m stagger) past 5 − ahead.
            assert!(now.y >= 5.0 - ahead && now.y < 5.0 - ahead + 0.3, "{now}");
            // The first step of every continuation starts from now: at most 1.2·0.2 m away.
            assert!(c.continuations.iter().all(|f| f[0].distance(now) < 0.3));
            // After 4 s (≈ 4 m at 1 m/s, at most 2 m of it to the junction) a future has left
            // the centre line by ≥ 2 m (x ≈ 3 or 7) or stayed on it; the stagger random walk
            // moves x by ~0.1 m. About a third each (100 ± 3σ ≈ 100 ± 25).
            let end = |f: &[DVec2; FUTURE]| f[FUTURE - 1];
            let left = c.continuations.iter().filter(|f| end(f).x < 4.2).count();
            let right = c.continuations.iter().filter(|f| end(f).x > 5.8).count();
            let ahead_n = c
                .continuations
                .iter()
                .filter(|f| (end(f).x - 5.0).abs() < 0.6)
                .count();
            assert_eq!(left + right + ahead_n, 300, "every future takes one exit");
            for n in [left, right, ahead_n] {
                assert!((75..=125).contains(&n), "{left} / {ahead_n} / {right}");
            }
        }
        assert_eq!(cases, crossroad_continuations(2, 300, &[1.0, 2.0], 1));
    }
}
