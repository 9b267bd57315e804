//! The speed and rate limits of a unicycle base, shared by the simulated base and every
//! controller so they clamp commands the same way.

use crate::domain::Command;

/// Speed, turn-rate and acceleration limits of a unicycle base.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Minimum (most negative) linear speed, m/s.
    pub v_min: f64,
    /// Maximum linear speed, m/s.
    pub v_max: f64,
    /// Maximum |ω|, rad/s.
    pub omega_max: f64,
    /// Minimum linear acceleration (braking), m/s².
    pub acc_min: f64,
    /// Maximum linear acceleration, m/s².
    pub acc_max: f64,
    /// Maximum |dω/dt|, rad/s².
    pub alpha_max: f64,
}

impl Limits {
    /// The nearest command to `cmd` that the base can reach from `last` within one tick `ts`.
    pub fn clamp(&self, cmd: Command, last: Command, ts: f64) -> Command {
        let v = cmd
            .v
            .clamp(last.v + self.acc_min * ts, last.v + self.acc_max * ts);
        let w = cmd.omega.clamp(
            last.omega - self.alpha_max * ts,
            last.omega + self.alpha_max * ts,
        );
        Command::new(
            v.clamp(self.v_min, self.v_max),
            w.clamp(-self.omega_max, self.omega_max),
        )
    }

    /// The hardest braking command allowed from `last`: towards zero speed and zero turn rate.
    pub fn brake(&self, last: Command, ts: f64) -> Command {
        self.clamp(Command::new(0.0, 0.0), last, ts)
    }
}
