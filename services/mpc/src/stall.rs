//! A robot that has stood near one spot for a while (`mpc.stall_decisions_s`): the route's
//! problem alone sits in a local minimum there (a person standing at a corner, the way past
//! them tight), and waiting does not change it. Stalled, the MPC solves the decisions (go,
//! pass right, pass left, yield) until the robot is clear of the spot.

use glam::DVec2;

/// Within this of the spot the robot counts as standing there, m.
const NEAR_M: f64 = 0.25;
/// Once stalled, it is clear again this far from the spot, m.
const FREED_M: f64 = 1.0;

/// `since` ticks within [`NEAR_M`] of `anchor`; once `engaged`, until [`FREED_M`] away.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct Stall {
    anchor: DVec2,
    since: u32,
    engaged: bool,
}

impl Stall {
    /// This tick's position; whether the robot is stalled, i.e. has stayed near one spot for
    /// `after` ticks (0: never) and not got clear of it since.
    pub fn update(&mut self, pos: DVec2, after: u32) -> bool {
        let r = if self.engaged { FREED_M } else { NEAR_M };
        if pos.distance(self.anchor) > r {
            *self = Stall {
                anchor: pos,
                since: 0,
                engaged: false,
            };
        } else {
            self.since += 1;
            self.engaged |= after > 0 && self.since >= after;
        }
        self.engaged
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn standing_engages_after_the_given_ticks_and_only_getting_clear_releases() {
        let mut s = Stall::default();
        // From (5, 0): the first tick sets the spot, 3 more within 0.25 m engage at after = 3.
        assert!(!s.update(DVec2::new(5.0, 0.0), 3));
        assert!(!s.update(DVec2::new(5.1, 0.0), 3));
        assert!(!s.update(DVec2::new(5.2, 0.0), 3));
        assert!(s.update(DVec2::new(5.2, 0.1), 3));
        // Engaged, 0.9 m off the spot is not clear yet; 1.1 m is.
        assert!(s.update(DVec2::new(5.9, 0.0), 3));
        assert!(!s.update(DVec2::new(6.1, 0.0), 3));
        // Driving on (0.3 m a tick) never stalls.
        let mut d = Stall::default();
        assert!((0..50).all(|k| !d.update(DVec2::new(0.3 * k as f64, 0.0), 3)));
        // after = 0: never.
        let mut z = Stall::default();
        assert!((0..50).all(|_| !z.update(DVec2::ZERO, 0)));
    }
}
