//! The unicycle every robot model in fonav shares: its state is a [`Pose`] (x, y, θ), its
//! motion ẋ = v cos θ, ẏ = v sin θ, θ̇ = ω under a [`Command`] held over one tick, integrated
//! by one RK4 step. The simulator's base and the MPC's prediction model both step with
//! [`rk4_step`], so the MPC plans with exactly the motion the simulator applies.

use crate::domain::{Command, Pose};
use std::f64::consts::{PI, TAU};

/// The unicycle's right-hand side f(s, u) = (v cos θ, v sin θ, ω), as [ẋ, ẏ, θ̇].
fn unicycle(s: [f64; 3], u: Command) -> [f64; 3] {
    [u.v * s[2].cos(), u.v * s[2].sin(), u.omega]
}

/// s + h·k, component by component.
fn axpy(s: [f64; 3], h: f64, k: [f64; 3]) -> [f64; 3] {
    [s[0] + h * k[0], s[1] + h * k[1], s[2] + h * k[2]]
}

/// One classical RK4 step of the unicycle over `ts` with the constant command `u`. The heading
/// is not wrapped (a plan's headings stay continuous; the simulator wraps its pose itself).
pub fn rk4_step(s: Pose, u: Command, ts: f64) -> Pose {
    let s0 = s.to_array();
    let k1 = unicycle(s0, u);
    let k2 = unicycle(axpy(s0, ts / 2.0, k1), u);
    let k3 = unicycle(axpy(s0, ts / 2.0, k2), u);
    let k4 = unicycle(axpy(s0, ts, k3), u);
    let next = |i: usize| s0[i] + ts / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    Pose::new(next(0), next(1), next(2))
}

/// An angle wrapped into (−π, π]: the range of every pose's heading (the simulator wraps its
/// robots' headings with this after each step). Exact for angles already in [0, π].
pub fn wrap_angle(a: f64) -> f64 {
    let w = a.rem_euclid(TAU);
    if w > PI { w - TAU } else { w }
}

/// An angle difference wrapped into [−π, π) as (a + π) mod 2π − π: the form the MPC's
/// heading terms (and the benchmarks' copy of its cost) price. It differs from [`wrap_angle`]
/// at ±π and in the last bit almost everywhere else (a + π rounds), so the two cannot be merged
/// without changing the MPC's results bit for bit.
pub fn wrap_angle_diff(a: f64) -> f64 {
    (a + PI).rem_euclid(TAU) - PI
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rk4_straight_line_is_exact() {
        let p = rk4_step(Pose::new(1.0, 2.0, 0.0), Command::new(1.0, 0.0), 0.2);
        assert!((p.x - 1.2).abs() < 1e-15 && (p.y - 2.0).abs() < 1e-15 && p.theta == 0.0);
    }

    #[test]
    fn rk4_matches_the_exact_arc_to_fifth_order() {
        // v = 1, ω = 0.5 for 0.2 s from the origin: the exact arc ends at
        // x = sin(0.1)/0.5 = 0.19966683, y = (1 − cos(0.1))/0.5 = 0.00999167.
        let p = rk4_step(Pose::default(), Command::new(1.0, 0.5), 0.2);
        assert!((p.x - 0.199_666_833_3).abs() < 1e-8, "{}", p.x);
        assert!((p.y - 0.009_991_671_1).abs() < 1e-8, "{}", p.y);
        assert!((p.theta - 0.1).abs() < 1e-15);
    }

    #[test]
    fn rk4_leaves_the_heading_unwrapped() {
        // θ = 3 turning left at 1 rad/s for 0.5 s ends at 3.5 > π, as a plan's headings must.
        let p = rk4_step(Pose::new(0.0, 0.0, 3.0), Command::new(0.0, 1.0), 0.5);
        assert_eq!(p.theta, 3.5);
    }

    #[test]
    fn wrap_angle_is_half_open_below() {
        assert_eq!(wrap_angle(PI), PI);
        assert_eq!(wrap_angle(-PI), PI);
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(-0.5) + 0.5).abs() < 1e-15);
        assert_eq!(wrap_angle(0.1), 0.1);
        assert!((wrap_angle(7.0) - (7.0 - TAU)).abs() < 1e-15);
    }

    #[test]
    fn wrap_angle_diff_is_half_open_above() {
        assert_eq!(wrap_angle_diff(PI), -PI);
        assert_eq!(wrap_angle_diff(-PI), -PI);
        assert!((wrap_angle_diff(-0.5) + 0.5).abs() < 1e-15);
        assert!((wrap_angle_diff(1.5 * PI) + 0.5 * PI).abs() < 1e-15);
        // Inside the range the two agree up to rounding, not bit for bit.
        assert_ne!(wrap_angle_diff(0.1), 0.1);
        assert!((wrap_angle_diff(0.1) - wrap_angle(0.1)).abs() < 1e-15);
    }
}
