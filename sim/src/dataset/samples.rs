//! Training samples: 5 past positions and the 20 that follow, cut from every trajectory and
//! randomly thinned as the authors' `gather_all_data(past=4, minT=1, maxT=20)`.

use super::Trajectory;
use super::stream_rng;
use glam::DVec2;
use rand::Rng;

/// Past positions per sample besides the current one (p0..p3 before p4 = now).
pub const PAST: usize = 4;
/// Future positions per sample (T1..T20).
pub const FUTURE: usize = 20;

/// Sample streams are offset from the generation streams (stream = trajectory id), so a dataset
/// subsampled with its own seed does not reuse the numbers that drew its trajectories.
const SAMPLE_STREAM_OFFSET: u64 = 1 << 32;

/// One training sample.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// p0..p4, oldest first; p4 is the current position. World metres.
    pub past: [DVec2; PAST + 1],
    /// Tick of p4 within its trajectory.
    pub t: usize,
    /// The trajectory's id.
    pub id: u32,
    /// The trajectory's scene group.
    pub index: u32,
    /// T1..T20: the positions 1..20 ticks after p4. World metres.
    pub future: [DVec2; FUTURE],
}

/// Cuts every window of 25 consecutive positions from each trajectory, keeping each with
/// probability `keep_probability` (1.0 keeps all, 0.0 none).
///
/// A trajectory of `len` positions has `len − 24` windows (start i in `[0, len − 4 − 20)`), so
/// one of 24 or fewer gives none. Each trajectory's keep/skip draws come from its own stream of
/// `seed`, so a trajectory's samples do not depend on the others.
pub fn samples(trajs: &[Trajectory], keep_probability: f64, seed: u64) -> Vec<Sample> {
    let mut out = Vec::new();
    for traj in trajs {
        let mut rng = stream_rng(seed, SAMPLE_STREAM_OFFSET + u64::from(traj.id));
        let p = &traj.positions;
        for i in 0..p.len().saturating_sub(PAST + FUTURE) {
            // One uniform per window, compared with p: the samples kept at some p are then a
            // subset of those kept at any larger p under the same seed.
            if rng.random::<f64>() >= keep_probability {
                continue;
            }
            let now = i + PAST;
            out.push(Sample {
                past: std::array::from_fn(|k| p[i + k]),
                t: now,
                id: traj.id,
                index: traj.index,
                future: std::array::from_fn(|k| p[now + 1 + k]),
            });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A trajectory whose position k is (k, id), so any index mix-up shows.
    fn ramp(id: u32, len: usize) -> Trajectory {
        let positions = (0..len)
            .map(|k| DVec2::new(k as f64, f64::from(id)))
            .collect();
        Trajectory {
            id,
            index: 7,
            positions,
        }
    }

    #[test]
    fn a_30_step_trajectory_gives_six_windows_with_the_right_positions() {
        let s = samples(&[ramp(3, 30)], 1.0, 1);
        assert_eq!(s.len(), 30 - 24);
        for (i, sample) in s.iter().enumerate() {
            assert_eq!((sample.id, sample.index, sample.t), (3, 7, i + 4));
            for (k, p) in sample.past.iter().enumerate() {
                assert_eq!(*p, DVec2::new((i + k) as f64, 3.0), "p{k} of window {i}");
            }
            for (k, p) in sample.future.iter().enumerate() {
                assert_eq!(
                    *p,
                    DVec2::new((i + 5 + k) as f64, 3.0),
                    "T{} of window {i}",
                    k + 1
                );
            }
        }
        // The last window's T20 is the trajectory's last position.
        assert_eq!(s[5].future[19], DVec2::new(29.0, 3.0));
    }

    #[test]
    fn short_trajectories_give_no_samples() {
        assert!(samples(&[ramp(1, 24), ramp(2, 3), ramp(3, 0)], 1.0, 1).is_empty());
        assert_eq!(samples(&[ramp(1, 25)], 1.0, 1).len(), 1);
    }

    #[test]
    fn thinning_is_seeded_and_keeps_about_the_asked_share() {
        let trajs: Vec<_> = (1..=20).map(|id| ramp(id, 124)).collect();
        assert!(samples(&trajs, 0.0, 1).is_empty());
        let half = samples(&trajs, 0.5, 1);
        assert_eq!(half, samples(&trajs, 0.5, 1));
        assert_ne!(half, samples(&trajs, 0.5, 2));
        // 2000 windows kept with p = ½: 1000 ± 3σ (σ ≈ 22).
        assert!((934..=1066).contains(&half.len()), "{}", half.len());
        // A trajectory's samples do not depend on the others.
        let alone: Vec<_> = samples(&trajs[4..5], 0.5, 1);
        let within: Vec<_> = half.into_iter().filter(|s| s.id == 5).collect();
        assert_eq!(alone, within);
    }
}
