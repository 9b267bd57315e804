//! The braking manoeuvre of a candidate command: the command for one tick, then the speed
//! towards zero at the braking limit each tick with the turn rate held, sampled in time.

use crate::params::SafetyParams;
use fonav_shared_types::kinematics::rk4_step;
use fonav_shared_types::{Command, Pose};
use glam::DVec2;

/// Samples per tick (the base integrates whole ticks; a person can cross a tick's chord).
pub const SUBSTEPS: usize = 4;
/// Slower than this counts as standing, m/s (rounding of v + a·ts towards zero).
const STANDING: f64 = 1e-9;
const MAX_TICKS: usize = 1000;

/// One sample of a braking manoeuvre.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Time from now, s.
    pub t: f64,
    /// The robot's centre.
    pub position: DVec2,
    /// The robot's velocity, m/s.
    pub velocity: DVec2,
}

/// What the turn rate does while the robot brakes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Steer {
    /// Held (steer away while braking).
    Hold,
    /// Back towards zero at the angular-acceleration limit (straighten out).
    Release,
}

/// A braking manoeuvre, sampled until the robot stands (buffers reused between calls).
#[derive(Debug, Clone, Default)]
pub struct BrakingPath {
    /// Samples after now, the last one where the robot stands.
    pub samples: Vec<Sample>,
}

impl BrakingPath {
    /// Fills the manoeuvre of `u` (reachable from the current speeds in one tick) from `s0`,
    /// the turn rate held or released while braking.
    pub fn fill(&mut self, p: &SafetyParams, s0: Pose, u: Command, steer: Steer) {
        self.samples.clear();
        let dt = p.ts / SUBSTEPS as f64;
        let (mut pose, mut cmd, mut t) = (s0, u, 0.0);
        // Braking from v_max takes v_max / |acc| / ts ticks; the cap only guards bad limits.
        for _ in 0..MAX_TICKS {
            for _ in 0..SUBSTEPS {
                pose = rk4_step(pose, cmd, dt);
                t += dt;
                self.samples.push(Sample {
                    t,
                    position: pose.position(),
                    velocity: cmd.v * DVec2::from_angle(pose.theta),
                });
            }
            // Towards zero at the braking limit (forwards: acc_min; reverse: acc_max).
            let v = if cmd.v > 0.0 {
                (cmd.v + p.limits.acc_min * p.ts).max(0.0)
            } else {
                (cmd.v + p.limits.acc_max * p.ts).min(0.0)
            };
            if v.abs() < STANDING {
                break;
            }
            let dw = p.limits.alpha_max * p.ts;
            let omega = match steer {
                Steer::Hold => cmd.omega,
                Steer::Release => cmd.omega - cmd.omega.clamp(-dw, dw),
            };
            cmd = Command::new(v, omega);
        }
    }

    /// Where the robot stands at the end (`s0`'s position for an empty path).
    pub fn stop(&self) -> Option<DVec2> {
        self.samples.last().map(|s| s.position)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The default configuration: limits ±1 m/s², 3 rad/s², 0.5 rad/s; tick 0.2 s.
    fn params() -> SafetyParams {
        SafetyParams::from_config(&fonav_rt_config::Config::default_config())
    }

    #[test]
    fn braking_from_one_metre_per_second_stops_after_hand_computed_distance() {
        // 1.0 m/s for a tick (0.2 m), then 0.8, 0.6, 0.4, 0.2 m/s a tick each (0.4 m), then 0:
        // 0.6 m in 1.0 s, straight ahead.
        let mut path = BrakingPath::default();
        path.fill(
            &params(),
            Pose::new(0.0, 0.0, 0.0),
            Command::new(1.0, 0.0),
            Steer::Hold,
        );
        let last = path.samples.last().unwrap();
        assert!((last.position.x - 0.6).abs() < 1e-12, "{:?}", last);
        assert!((last.t - 1.0).abs() < 1e-12);
        assert_eq!(path.samples.len(), 5 * SUBSTEPS);
        assert!(path.samples.iter().all(|s| s.position.y.abs() < 1e-12));
    }

    #[test]
    fn a_standing_command_stands() {
        let mut path = BrakingPath::default();
        path.fill(
            &params(),
            Pose::new(1.0, 2.0, 0.5),
            Command::new(0.0, 0.3),
            Steer::Hold,
        );
        // One tick turning on the spot, then it stands.
        assert_eq!(path.samples.len(), SUBSTEPS);
        assert!(path.samples.iter().all(|s| s.velocity == DVec2::ZERO));
        assert_eq!(path.stop(), Some(DVec2::new(1.0, 2.0)));
    }

    #[test]
    fn released_steering_straightens_out_within_a_tick() {
        // 0.5 rad/s, released at 3 rad/s² (0.6 rad/s per tick): straight from the second tick.
        let mut path = BrakingPath::default();
        let u = Command::new(1.0, 0.5);
        path.fill(&params(), Pose::default(), u, Steer::Release);
        let heading = |i: usize| path.samples[i].velocity.to_angle();
        let (a, b) = (heading(SUBSTEPS * 2 - 1), heading(path.samples.len() - 1));
        assert!((a - 0.1).abs() < 1e-9 && (b - 0.1).abs() < 1e-9, "{a} {b}");
        path.fill(&params(), Pose::default(), u, Steer::Hold);
        // Held: 0.5 rad/s over the whole second (five ticks).
        let b = path.samples.last().unwrap().velocity.to_angle();
        assert!((b - 0.5).abs() < 1e-9, "{b}");
    }

    #[test]
    fn reverse_brakes_at_the_acceleration_limit() {
        // −0.4 m/s a tick (0.08 m), then −0.2 (0.04 m): 0.12 m backwards.
        let mut path = BrakingPath::default();
        path.fill(
            &params(),
            Pose::new(0.0, 0.0, 0.0),
            Command::new(-0.4, 0.0),
            Steer::Hold,
        );
        assert!((path.stop().unwrap().x + 0.12).abs() < 1e-12);
    }
}
