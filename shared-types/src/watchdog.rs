//! The base's command watchdog (ros2_controllers' `cmd_vel_timeout`): a base with no fresh
//! command keeps applying its last one until that is `deadlines.command_timeout_s` old, then
//! brakes — a zero command, which the base's acceleration limits turn into the hardest stop it
//! can make. A dead or slow controller therefore never leaves a robot driving blind for longer
//! than the timeout, and a short hiccup (one late tick) does not jerk it to a halt.

use crate::Command;

/// What a base applies this tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BaseAction {
    /// The command that arrived for this tick.
    Fresh(Command),
    /// No fresh command: the last one, still within the timeout.
    Held(Command),
    /// No fresh command for longer than the timeout: braking.
    Brake,
}

impl BaseAction {
    /// The command handed to the base (braking is a zero command, clamped by its limits).
    pub fn command(self) -> Command {
        match self {
            Self::Fresh(c) | Self::Held(c) => c,
            Self::Brake => Command::default(),
        }
    }
}

/// Counts over a run, all robots.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct WatchdogCounts {
    /// Robot-ticks that held the last command.
    pub held: u64,
    /// Times a base started braking on the timeout.
    pub brake_events: u64,
    /// Robot-ticks spent braking on the timeout.
    pub braked: u64,
}

/// One watchdog per robot base.
#[derive(Debug, Clone)]
pub struct CommandWatchdog {
    /// Ticks a command may be held: the last fresh one is used while its age (in ticks) is at
    /// most this.
    hold_ticks: u64,
    /// Per robot: the last fresh command and its tick.
    last: Vec<Option<(Command, u64)>>,
    braking: Vec<bool>,
    counts: WatchdogCounts,
}

impl CommandWatchdog {
    /// A watchdog for `robots` bases on a `tick_s` tick with a `timeout_s` command timeout. A
    /// command is held while it is younger than the timeout: 0.5 s at 0.2 s ticks holds it for
    /// two ticks, and the third tick without one brakes.
    pub fn new(robots: usize, tick_s: f64, timeout_s: f64) -> Self {
        // A command of tick k is t·tick_s old at tick k + t; it is fresh enough while < timeout.
        let hold_ticks = ((timeout_s / tick_s) - 1e-9).floor().max(0.0) as u64;
        Self {
            hold_ticks,
            last: vec![None; robots],
            braking: vec![false; robots],
            counts: WatchdogCounts::default(),
        }
    }

    /// Ticks a command is held before the base brakes.
    pub fn hold_ticks(&self) -> u64 {
        self.hold_ticks
    }

    /// Decides what robot `i`'s base applies at `tick`, given the command that arrived for it.
    pub fn resolve(&mut self, i: usize, tick: u64, fresh: Option<Command>) -> BaseAction {
        if let Some(c) = fresh {
            self.last[i] = Some((c, tick));
            self.braking[i] = false;
            return BaseAction::Fresh(c);
        }
        match self.last[i] {
            Some((c, at)) if tick.saturating_sub(at) <= self.hold_ticks => {
                self.counts.held += 1;
                BaseAction::Held(c)
            }
            _ => {
                if !self.braking[i] {
                    self.braking[i] = true;
                    self.counts.brake_events += 1;
                }
                self.counts.braked += 1;
                BaseAction::Brake
            }
        }
    }

    /// Forgets every robot's last command (a new episode starts from rest).
    pub fn reset(&mut self) {
        self.last.iter_mut().for_each(|l| *l = None);
        self.braking.iter_mut().for_each(|b| *b = false);
    }

    /// The counts so far.
    pub fn counts(&self) -> WatchdogCounts {
        self.counts
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn holds_while_younger_than_the_timeout_then_brakes_once() {
        // 0.5 s at 0.2 s ticks: the command of tick 0 is 0.2 s old at tick 1, 0.4 s at tick 2
        // (held), 0.6 s at tick 3 (brake).
        let mut w = CommandWatchdog::new(1, 0.2, 0.5);
        assert_eq!(w.hold_ticks(), 2);
        let c = Command::new(0.8, 0.1);
        assert_eq!(w.resolve(0, 0, Some(c)), BaseAction::Fresh(c));
        assert_eq!(w.resolve(0, 1, None), BaseAction::Held(c));
        assert_eq!(w.resolve(0, 2, None), BaseAction::Held(c));
        assert_eq!(w.resolve(0, 3, None), BaseAction::Brake);
        assert_eq!(w.resolve(0, 4, None), BaseAction::Brake);
        assert_eq!(
            w.counts(),
            WatchdogCounts {
                held: 2,
                brake_events: 1,
                braked: 2
            }
        );
        // A fresh command ends the brake; the next timeout is a new event.
        assert_eq!(w.resolve(0, 5, Some(c)), BaseAction::Fresh(c));
        for t in 6..10 {
            w.resolve(0, t, None);
        }
        assert_eq!(w.counts().brake_events, 2);
    }

    #[test]
    fn a_timeout_of_exactly_one_tick_never_holds_and_no_command_yet_brakes() {
        let mut w = CommandWatchdog::new(2, 0.2, 0.2);
        assert_eq!(w.hold_ticks(), 0);
        assert_eq!(w.resolve(1, 0, None), BaseAction::Brake);
        assert_eq!(BaseAction::Brake.command(), Command::default());
        w.resolve(0, 0, Some(Command::new(1.0, 0.0)));
        assert_eq!(w.resolve(0, 1, None), BaseAction::Brake);
        w.reset();
        assert_eq!(w.resolve(0, 2, None), BaseAction::Brake);
        assert_eq!(w.counts().brake_events, 3);
    }
}
