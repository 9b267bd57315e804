//! One supervised process: where it stands, and its health as a plain state machine (what an
//! exit or a silence does to it), unit-tested apart from the processes and iceoryx2 that
//! [`crate::Supervisor`] drives it with.

use crate::launch::ProcessSpec;
use std::process::Child;
use std::time::{Duration, Instant};

/// Where a supervised process stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ProcState {
    /// Started, no heartbeat yet.
    Starting,
    /// Heartbeating.
    Running,
    /// Dead, restart scheduled.
    Restarting,
    /// Exited and not restarted (a main process that finished, or after stop).
    Exited,
}

/// One supervised process.
#[derive(Debug)]
pub struct Proc {
    /// Its launch entry.
    pub spec: ProcessSpec,
    /// State now.
    pub state: ProcState,
    /// Times restarted.
    pub restarts: u32,
    /// Latest tick its heartbeat reported.
    pub tick: u64,
    /// Exit code of the last instance, if it exited normally.
    pub last_exit: Option<i32>,
    pub(crate) child: Option<Child>,
    pub(crate) pid: u32,
    pub(crate) started: Instant,
    pub(crate) last_beat: Option<Instant>,
    pub(crate) restart_at: Option<Instant>,
    pub(crate) died_at: Option<Instant>,
    /// Fault injection: not restarted before this.
    pub(crate) down_until: Option<Instant>,
    pub(crate) consecutive: usize,
}

impl Proc {
    /// The instance exited with `code` (None: killed by a signal): the run ends if it was the
    /// main process, else a restart is scheduled after its backoff.
    pub(crate) fn exited(
        &mut self,
        code: Option<i32>,
        now: Instant,
        backoff_s: &[f64],
        events: &mut Vec<Event>,
    ) {
        self.child = None;
        self.last_exit = code;
        events.push(Event::Died {
            name: self.spec.name.clone(),
            code,
        });
        // The main process ends the run, unless fault injection killed it.
        if self.spec.main && self.down_until.is_none() {
            self.state = ProcState::Exited;
            events.push(Event::MainExited { code });
            return;
        }
        // Backoff is for crash loops: an instance that got as far as a heartbeat (or ran for a
        // while) died of something else, such as a fault-injection kill, and is restarted at once.
        let was_ready = self.last_beat.is_some_and(|b| b >= self.started);
        if was_ready || now.saturating_duration_since(self.started) > Duration::from_secs(10) {
            self.consecutive = 0;
        }
        let wait = backoff_s[self.consecutive.min(backoff_s.len() - 1)];
        self.consecutive += 1;
        self.died_at.get_or_insert(now);
        let backoff = now + Duration::from_secs_f64(wait);
        self.restart_at = Some(self.down_until.take().map_or(backoff, |d| d.max(backoff)));
        self.state = ProcState::Restarting;
    }

    /// Kills the instance if it has been silent longer than allowed (`hang_s` once running;
    /// start-up, which loads models, gets at least 30 s).
    pub(crate) fn check_hang(&mut self, hang_s: f64, now: Instant, events: &mut Vec<Event>) {
        let silent = now.saturating_duration_since(self.last_beat.unwrap_or(self.started));
        let allowed = if self.last_beat.is_some() {
            hang_s
        } else {
            hang_s.max(30.0)
        };
        if silent.as_secs_f64() > allowed {
            tracing::warn!("{} silent for {silent:?}: killing it", self.spec.name);
            // SAFETY: kill(2) on our own unreaped child.
            unsafe { libc::kill(self.pid as libc::pid_t, libc::SIGKILL) };
            events.push(Event::Hung {
                name: self.spec.name.clone(),
            });
        }
    }
}

/// Something that happened during [`Supervisor::poll`](crate::Supervisor::poll).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[serde(tag = "event", rename_all = "kebab-case")]
pub enum Event {
    /// A process died (exit code, or None when killed by a signal).
    Died {
        /// Its name.
        name: String,
        /// Exit code.
        code: Option<i32>,
    },
    /// A restarted process sent its first heartbeat, `recovery_s` after it died.
    Recovered {
        /// Its name.
        name: String,
        /// Death → first heartbeat of the new instance, seconds.
        recovery_s: f64,
    },
    /// Alive but silent: killed.
    Hung {
        /// Its name.
        name: String,
    },
    /// The main process exited: the run is over.
    MainExited {
        /// Exit code.
        code: Option<i32>,
    },
}

#[cfg(test)]
mod tests {
    use super::*;

    fn proc(main: bool, started: Instant) -> Proc {
        Proc {
            spec: ProcessSpec {
                name: "mpc-0".into(),
                program: "fonav".into(),
                args: vec![],
                core: None,
                rt_priority: None,
                main,
            },
            state: ProcState::Running,
            restarts: 0,
            tick: 0,
            last_exit: None,
            child: None,
            // No such process: check_hang's kill(2) must not hit anything real.
            pid: u32::MAX / 2,
            started,
            last_beat: None,
            restart_at: None,
            died_at: None,
            down_until: None,
            consecutive: 0,
        }
    }

    const BACKOFF: [f64; 3] = [0.05, 0.2, 1.0];

    #[test]
    fn a_crash_loop_backs_off_and_a_ready_instance_restarts_at_once() {
        let t0 = Instant::now();
        let mut p = proc(false, t0);
        let mut ev = Vec::new();
        // Dies 1 s after start without a heartbeat: 1st restart in a row waits 0.05 s.
        let t1 = t0 + Duration::from_secs(1);
        p.exited(Some(1), t1, &BACKOFF, &mut ev);
        assert_eq!(p.state, ProcState::Restarting);
        assert_eq!(p.restart_at, Some(t1 + Duration::from_millis(50)));
        // Again without a heartbeat: 0.2 s, then 1 s, and 1 s from then on.
        p.started = t1;
        p.exited(Some(1), t1, &BACKOFF, &mut ev);
        assert_eq!(p.restart_at, Some(t1 + Duration::from_millis(200)));
        p.exited(Some(1), t1, &BACKOFF, &mut ev);
        p.exited(Some(1), t1, &BACKOFF, &mut ev);
        assert_eq!(p.restart_at, Some(t1 + Duration::from_secs(1)));
        // An instance that heartbeated is restarted after the first backoff step only.
        p.last_beat = Some(t1);
        p.exited(None, t1, &BACKOFF, &mut ev);
        assert_eq!(p.restart_at, Some(t1 + Duration::from_millis(50)));
        // Recovery is timed from the first death of the outage.
        assert_eq!(p.died_at, Some(t1));
        assert_eq!(ev.len(), 5);
    }

    #[test]
    fn the_main_process_ends_the_run_unless_fault_injection_killed_it() {
        let t0 = Instant::now();
        let mut p = proc(true, t0);
        let mut ev = Vec::new();
        p.exited(Some(0), t0, &BACKOFF, &mut ev);
        assert_eq!(p.state, ProcState::Exited);
        assert_eq!(ev[1], Event::MainExited { code: Some(0) });
        // Killed for a 2 s outage: restarted after the outage, not after the 0.05 s backoff.
        let mut p = proc(true, t0);
        p.down_until = Some(t0 + Duration::from_secs(2));
        p.exited(None, t0, &BACKOFF, &mut Vec::new());
        assert_eq!(p.state, ProcState::Restarting);
        assert_eq!(p.restart_at, Some(t0 + Duration::from_secs(2)));
    }

    #[test]
    fn silence_is_a_hang_after_30_s_at_start_up_and_hang_s_once_running() {
        let t0 = Instant::now();
        let mut p = proc(false, t0);
        let mut ev = Vec::new();
        p.check_hang(2.0, t0 + Duration::from_secs(29), &mut ev);
        assert!(ev.is_empty());
        p.check_hang(2.0, t0 + Duration::from_secs(31), &mut ev);
        assert_eq!(ev.len(), 1);
        p.last_beat = Some(t0 + Duration::from_secs(40));
        p.check_hang(2.0, t0 + Duration::from_millis(41_900), &mut ev);
        assert_eq!(ev.len(), 1);
        p.check_hang(2.0, t0 + Duration::from_millis(42_100), &mut ev);
        assert_eq!(ev.len(), 2);
    }
}
