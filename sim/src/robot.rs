//! The simulated robot base: an RK4 unicycle that enforces the robot's speed and rate limits.

use fonav_shared_types::kinematics::{rk4_step, wrap_angle};
pub use fonav_shared_types::limits::Limits;
use fonav_shared_types::{Command, Pose};

/// A simulated robot: pose, last applied command and limits.
#[derive(Debug, Clone)]
pub struct Robot {
    /// Current pose (heading wrapped into (−π, π]).
    pub pose: Pose,
    /// The command applied over the last tick.
    pub last_command: Command,
    /// The base's limits.
    pub limits: Limits,
}

impl Robot {
    /// A robot at rest at `pose`.
    pub fn new(pose: Pose, limits: Limits) -> Self {
        Self {
            pose,
            last_command: Command::default(),
            limits,
        }
    }

    /// Applies `cmd` (clamped to what the base can do) for one tick; returns the applied command.
    pub fn step(&mut self, cmd: Command, ts: f64) -> Command {
        let applied = self.limits.clamp(cmd, self.last_command, ts);
        let next = rk4_step(self.pose, applied, ts);
        self.pose = Pose::new(next.x, next.y, wrap_angle(next.theta));
        self.last_command = applied;
        applied
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const LIMITS: Limits = Limits {
        v_min: -0.5,
        v_max: 1.5,
        omega_max: 0.5,
        acc_min: -1.0,
        acc_max: 1.0,
        alpha_max: 3.0,
    };

    #[test]
    fn clamp_respects_rates_then_boxes() {
        let ts = 0.2;
        // From rest, at most 0.2 m/s and 0.6 rad/s (then the 0.5 box) in one tick.
        let c = LIMITS.clamp(Command::new(1.5, 2.0), Command::default(), ts);
        assert_eq!(c, Command::new(0.2, 0.5));
        // From 1.0 m/s braking hard reaches 0.8 m/s.
        let b = LIMITS.brake(Command::new(1.0, -0.5), ts);
        assert!((b.v - 0.8).abs() < 1e-12 && b.omega == 0.0);
        let r = LIMITS.clamp(Command::new(-3.0, 0.0), Command::new(-0.4, 0.0), ts);
        assert_eq!(r.v, -0.5);
    }

    #[test]
    fn a_step_wraps_the_heading() {
        // From rest at θ = 3.1 the turn rate reaches the 0.5 rad/s box: θ = 3.1 + 0.1 = 3.2,
        // past π, comes back as 3.2 − 2π.
        let mut r = Robot::new(Pose::new(0.0, 0.0, 3.1), LIMITS);
        r.step(Command::new(0.0, 1.0), 0.2);
        let want = 3.2 - std::f64::consts::TAU;
        assert!((r.pose.theta - want).abs() < 1e-12, "{}", r.pose.theta);
    }
}
