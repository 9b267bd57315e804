//! The simulated robot base: an RK4 unicycle that enforces the robot's speed and rate limits.

pub use fonav_shared_types::limits::Limits;
use fonav_shared_types::{Command, Pose};

/// Wraps an angle into (−π, π].
pub fn wrap_angle(a: f64) -> f64 {
    let mut w = a.rem_euclid(std::f64::consts::TAU);
    if w > std::f64::consts::PI {
        w -= std::f64::consts::TAU;
    }
    w
}

/// One RK4 step of the unicycle ẋ = v cos θ, ẏ = v sin θ, θ̇ = ω with a constant command over `ts`.
pub fn rk4_unicycle(s: Pose, u: Command, ts: f64) -> Pose {
    let f = |p: [f64; 3]| [u.v * p[2].cos(), u.v * p[2].sin(), u.omega];
    let s0 = [s.x, s.y, s.theta];
    let add =
        |a: [f64; 3], b: [f64; 3], h: f64| [a[0] + h * b[0], a[1] + h * b[1], a[2] + h * b[2]];
    let k1 = f(s0);
    let k2 = f(add(s0, k1, ts / 2.0));
    let k3 = f(add(s0, k2, ts / 2.0));
    let k4 = f(add(s0, k3, ts));
    let n = |i: usize| s0[i] + ts / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    Pose::new(n(0), n(1), n(2))
}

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
        let next = rk4_unicycle(self.pose, applied, ts);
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
    fn rk4_straight_line_is_exact() {
        let p = rk4_unicycle(Pose::new(1.0, 2.0, 0.0), Command::new(1.0, 0.0), 0.2);
        assert!((p.x - 1.2).abs() < 1e-15 && (p.y - 2.0).abs() < 1e-15 && p.theta == 0.0);
    }

    #[test]
    fn rk4_matches_the_exact_arc_to_fifth_order() {
        // v = 1, ω = 0.5 for 0.2 s from the origin: the exact arc ends at
        // x = sin(0.1)/0.5 = 0.19966683, y = (1 − cos(0.1))/0.5 = 0.00999167.
        let p = rk4_unicycle(Pose::default(), Command::new(1.0, 0.5), 0.2);
        assert!((p.x - 0.199_666_833_3).abs() < 1e-8, "{}", p.x);
        assert!((p.y - 0.009_991_671_1).abs() < 1e-8, "{}", p.y);
        assert!((p.theta - 0.1).abs() < 1e-15);
    }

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
    fn heading_wraps() {
        assert!((wrap_angle(3.0 * std::f64::consts::PI) - std::f64::consts::PI).abs() < 1e-12);
        assert!((wrap_angle(-0.5) + 0.5).abs() < 1e-15);
    }
}
