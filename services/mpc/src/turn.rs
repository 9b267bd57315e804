//! Turning round before driving on (`mpc.turn_around_deg`), as Nav2's rotation shim does: a
//! robot heading away from its route brakes and turns in place towards it, then the MPC takes
//! over. A half turn at 0.5 rad/s takes 6 s, longer than the 4 s horizon, so no plan sees it
//! pay: the MPC alone drove such a robot backwards, for tens of seconds at times. With someone
//! near, the MPC decides (reversing away may be the point).

use fonav_shared_types::kinematics::wrap_angle_diff;
use fonav_shared_types::limits::Limits;
use fonav_shared_types::{Command, Pose};
use glam::DVec2;

/// Turning ends with the heading this close to the route's direction, radians (20°).
const DONE_RAD: f64 = 20.0 * std::f64::consts::PI / 180.0;
/// The route's direction is towards the first reference point this far past the first, m.
pub(crate) const AHEAD_M: f64 = 0.5;

/// When to turn in place, and within which limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TurnParams {
    /// Start turning beyond this heading error, radians (0: never).
    pub start: f64,
    /// Nobody may be nearer than this, m.
    pub clear: f64,
    /// The nominal forward speed the robot drives at once turned, m/s.
    pub nominal: f64,
    /// The robot's limits (turn rate, reverse speed, accelerations).
    pub limits: Limits,
    /// Control period, s.
    pub ts: f64,
}

impl TurnParams {
    /// Whether turning by `error` radians and driving `remaining` metres forward beats
    /// reversing them: `|error|/ω_max + d/v_nom < d/|v_min|`.
    fn pays(&self, error: f64, remaining: f64) -> bool {
        let turn_s = error.abs() / self.limits.omega_max;
        let reverse = self.limits.v_min.abs();
        reverse == 0.0 || turn_s + remaining / self.nominal < remaining / reverse
    }
}

/// What the turn looks at this tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Situation {
    /// The robot's pose.
    pub s0: Pose,
    /// Its last command.
    pub last: Command,
    /// The route's direction: from the first reference point to the first one [`AHEAD_M`] or
    /// more past it (`None` near the goal).
    pub ahead: Option<DVec2>,
    /// Distance to the nearest person or other robot, m.
    pub nearest: f64,
}

/// Whether the robot is turning round; engaged past `start` where turning pays, until within
/// [`DONE_RAD`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(crate) struct TurnAround {
    engaged: bool,
}

impl TurnAround {
    /// This tick's command when the robot should turn in place, else `None` (the MPC drives).
    /// `remaining` gives the route length left, m; it is asked for only when a turn would start.
    pub fn update(
        &mut self,
        tp: &TurnParams,
        now: &Situation,
        remaining: impl FnOnce() -> f64,
    ) -> Option<Command> {
        let s0 = now.s0;
        let error = now.ahead.map(|a| wrap_angle_diff(a.to_angle() - s0.theta));
        let Some(error) = error.filter(|_| tp.start > 0.0 && now.nearest >= tp.clear) else {
            self.engaged = false;
            return None;
        };
        self.engaged = if self.engaged {
            error.abs() > DONE_RAD
        } else {
            error.abs() > tp.start && tp.pays(error, remaining())
        };
        // Brake to a stand, and turn at the rate that closes the error within a tick (at most
        // ω_max); the limits' clamp keeps both within reach of the last command.
        let l = &tp.limits;
        let want = Command::new(0.0, (error / tp.ts).clamp(-l.omega_max, l.omega_max));
        self.engaged.then(|| l.clamp(want, now.last, tp.ts))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> TurnParams {
        TurnParams {
            start: 120f64.to_radians(),
            clear: 3.0,
            nominal: 1.2,
            // The default robot's: ω_max 0.5 rad/s, v_min −0.5 m/s, ±1 m/s², 3 rad/s².
            limits: fonav_rt_config::Config::default_config().robot.limits(),
            ts: 0.2,
        }
    }

    /// 20 m of route left.
    const TWENTY_M: fn() -> f64 = || 20.0;

    /// Standing at the origin facing +x, the route heading `deg` degrees.
    fn at(deg: f64) -> Situation {
        Situation {
            s0: Pose::new(0.0, 0.0, 0.0),
            last: Command::default(),
            ahead: Some(DVec2::from_angle(deg.to_radians())),
            nearest: 10.0,
        }
    }

    #[test]
    fn a_robot_facing_away_from_its_route_brakes_and_turns_towards_it() {
        let mut t = TurnAround::default();
        // Route behind-left (150°), reversing at 0.5 m/s: brake 0.2 m/s per tick, turn left.
        let reversing = Situation {
            last: Command::new(-0.5, 0.0),
            ..at(150.0)
        };
        let u = t.update(&params(), &reversing, TWENTY_M).expect("turns");
        assert!(
            (u.v - -0.3).abs() < 1e-12 && (u.omega - 0.5).abs() < 1e-12,
            "{u:?}"
        );
        // Behind-right: turns right.
        let mut t = TurnAround::default();
        let u = t.update(&params(), &at(-150.0), TWENTY_M).expect("turns");
        assert!((u.omega - -0.5).abs() < 1e-12);
    }

    #[test]
    fn it_keeps_turning_below_the_start_angle_until_within_twenty_degrees() {
        let mut t = TurnAround::default();
        assert!(t.update(&params(), &at(90.0), TWENTY_M).is_none());
        assert!(t.update(&params(), &at(130.0), TWENTY_M).is_some());
        assert!(t.update(&params(), &at(90.0), TWENTY_M).is_some());
        assert!(t.update(&params(), &at(15.0), TWENTY_M).is_none());
        assert!(t.update(&params(), &at(90.0), TWENTY_M).is_none());
    }

    #[test]
    fn it_turns_only_where_that_beats_reversing() {
        // A half turn takes π / 0.5 = 6.28 s; d / 1.2 + 6.28 < d / 0.5 from d = 5.39 m.
        let mut t = TurnAround::default();
        assert!(t.update(&params(), &at(180.0), || 5.3).is_none());
        assert!(t.update(&params(), &at(180.0), || 5.5).is_some());
    }

    #[test]
    fn someone_near_the_goal_reached_or_off_leave_it_to_the_mpc() {
        let mut t = TurnAround::default();
        let crowded = Situation {
            nearest: 2.9,
            ..at(180.0)
        };
        assert!(t.update(&params(), &crowded, TWENTY_M).is_none());
        let at_goal = Situation {
            ahead: None,
            ..at(180.0)
        };
        assert!(t.update(&params(), &at_goal, TWENTY_M).is_none());
        let off = TurnParams {
            start: 0.0,
            ..params()
        };
        assert!(t.update(&off, &at(180.0), TWENTY_M).is_none());
        // Engaged, then someone comes within 3 m: handed back at once.
        assert!(t.update(&params(), &at(180.0), TWENTY_M).is_some());
        assert!(t.update(&params(), &crowded, TWENTY_M).is_none());
    }
}
