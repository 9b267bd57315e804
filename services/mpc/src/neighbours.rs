//! What a tick's problem knows about the robot's neighbours beyond the forecast ellipses and the
//! fleet's plans: the people with their velocities, robots parked out of the fleet, and the side
//! on which people are passed.
//!
//! The hard N_crit constraints of \[EBM\] hold the plan off each person's *current* position. A
//! person walking at 1.5 m/s covers 1.5 m of the 1 s critical horizon, so a plan that keeps
//! exactly the collision distance from where they are now is driven, or stands, where they will
//! be. Extrapolating each track at constant velocity over N_crit (CVM, the paper's own baseline
//! predictor) closes that gap without depending on the learned predictor's ellipses, which may
//! be sparse or lag a person who speeds up.

use fonav_shared_types::Track;
use glam::DVec2;
use serde::{Deserialize, Serialize};

/// The neighbours of one tick (recorded with each [`crate::Instance`]).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Neighbours {
    /// The tracked people with their velocities (the constant-velocity N_crit constraints).
    pub walkers: Vec<Walker>,
    /// Robots that stopped planning (parked or dead), where they were last seen.
    pub parked: Vec<DVec2>,
    /// People standing still over their whole track (under `predictor.standing_speed_m_s`),
    /// where they stand: held off over the whole horizon, as parked robots are (absent in
    /// older recordings).
    #[serde(default)]
    pub standing: Vec<DVec2>,
    /// Which way the predicted-ellipse tangents of people ahead lean.
    pub lean: Lean,
}

/// Whether the tangents of predicted ellipses ahead lean to the robot's right (so a person met
/// head-on is passed on the right instead of pushing the robot straight back).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Lean {
    /// To the robot's right (the keep-right rule).
    #[default]
    Right,
    /// Not at all: the keep-aside lane moved the reference and already says where to pass
    /// (a right lean on top pulls the robot across a person's line when the lane is on the left).
    None,
}

/// One tracked person: position now and velocity over the last tick.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Walker {
    /// Position now, m.
    pub position: DVec2,
    /// Velocity, m/s.
    pub velocity: DVec2,
}

impl Walker {
    /// Where the constant-velocity model puts them after `t` seconds.
    pub fn at(&self, t: f64) -> DVec2 {
        self.position + t * self.velocity
    }
}

/// The walkers of `tracks` (tick `ts`), each with the velocity of its last displacement (as the
/// CVM predictor); a track with a single position stands.
pub fn from_tracks(tracks: &[Track], ts: f64, out: &mut Vec<Walker>) {
    out.clear();
    out.extend(tracks.iter().filter_map(|t| {
        Some(Walker {
            position: t.current()?,
            velocity: t.last_step() / ts,
        })
    }));
}

/// A forecast ellipse centred this close to a standing person is that person's.
pub(crate) const OWN_ELLIPSE_M: f64 = 0.2;

/// Whether `track` moved less than `step_m` per tick over its whole history (at least two
/// positions): a person standing still (`predictor.standing_speed_m_s` per tick).
pub fn stands(track: &Track, step_m: f64) -> bool {
    let h = &track.history;
    match (h.first(), h.last()) {
        (Some(first), Some(now)) if h.len() >= 2 => {
            first.distance(*now) < step_m * (h.len() - 1) as f64
        }
        _ => false,
    }
}

/// The positions of the people in `tracks` who [`stands`].
pub fn standing_from_tracks(tracks: &[Track], step_m: f64, out: &mut Vec<DVec2>) {
    out.clear();
    out.extend(
        tracks
            .iter()
            .filter(|t| stands(t, step_m))
            .filter_map(Track::current),
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn velocity_is_the_last_displacement_per_tick() {
        let tracks = [
            Track {
                id: 3,
                history: vec![DVec2::ZERO, DVec2::new(0.1, 0.0), DVec2::new(0.4, 0.1)],
            },
            Track {
                id: 4,
                history: vec![DVec2::new(2.0, 2.0)],
            },
            Track {
                id: 5,
                history: vec![],
            },
        ];
        let mut w = Vec::new();
        from_tracks(&tracks, 0.2, &mut w);
        assert_eq!(w.len(), 2);
        assert!((w[0].velocity - DVec2::new(1.5, 0.5)).length() < 1e-12);
        assert!((w[0].at(1.0) - DVec2::new(1.9, 0.6)).length() < 1e-12);
        assert_eq!(w[1].velocity, DVec2::ZERO);
    }

    #[test]
    fn standing_is_less_than_a_step_per_tick_over_the_whole_history() {
        // Five positions (four ticks) at 0.02 m per tick: under 0.08 m end to end stands.
        let track = |end: f64| Track {
            id: 1,
            history: [0.0, 0.01, 0.03, 0.05, end]
                .map(|x| DVec2::new(x, 0.0))
                .to_vec(),
        };
        assert!(stands(&track(0.07), 0.02));
        assert!(!stands(&track(0.08), 0.02));
        // A single position says nothing yet.
        let new = Track {
            id: 2,
            history: vec![DVec2::ZERO],
        };
        assert!(!stands(&new, 0.02));
        let mut out = Vec::new();
        standing_from_tracks(&[track(0.07), track(0.5), new], 0.02, &mut out);
        assert_eq!(out, vec![DVec2::new(0.07, 0.0)]);
    }
}
