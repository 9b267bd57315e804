//! Running under systemd: the unit that keeps a robot's supervisor alive (`Restart=always`,
//! `Type=notify`, `WatchdogSec=`), and the notifications its poll loop sends (sd_notify).

use std::path::Path;
use std::time::{Duration, Instant};

/// Tells systemd the supervisor is up, then feeds its watchdog from the poll loop: a loop that
/// stops polling (hung) stops feeding, and systemd restarts the supervisor.
pub struct Watchdog {
    /// Feed this often (half of `WatchdogSec=`); None without a watchdog.
    every: Option<Duration>,
    last: Instant,
}

impl Watchdog {
    /// Reads `WATCHDOG_USEC` (set by systemd); without it, or outside systemd, it does nothing.
    pub fn from_env() -> Self {
        Self {
            every: sd_notify::watchdog_enabled().map(|d| d / 2),
            last: Instant::now(),
        }
    }

    /// `READY=1`: every process is started (a no-op without `NOTIFY_SOCKET`).
    pub fn ready(&mut self) {
        let _ = sd_notify::notify(&[sd_notify::NotifyState::Ready]);
        self.last = Instant::now();
    }

    /// `WATCHDOG=1` when half the watchdog interval has passed since the last one.
    pub fn feed(&mut self) {
        if let Some(every) = self.every
            && self.last.elapsed() >= every
        {
            let _ = sd_notify::notify(&[sd_notify::NotifyState::Watchdog]);
            self.last = Instant::now();
        }
    }

    /// `STOPPING=1`, before a deliberate stop.
    pub fn stopping(&self) {
        let _ = sd_notify::notify(&[sd_notify::NotifyState::Stopping]);
    }
}

/// A systemd unit that runs `supervisor --launch launch` (both absolute paths) and restarts it
/// whenever it exits or stops feeding its watchdog for `watchdog_s` seconds.
pub fn unit(supervisor: &Path, launch: &Path, watchdog_s: u32) -> String {
    format!(
        "# fonav: the supervisor of one robot's services (fonav-supervisor --systemd-unit).\n\
         [Unit]\n\
         Description=fonav supervisor ({launch})\n\
         After=network.target\n\
         StartLimitIntervalSec=0\n\
         \n\
         [Service]\n\
         Type=notify\n\
         NotifyAccess=main\n\
         ExecStart={supervisor} --launch {launch}\n\
         Restart=always\n\
         RestartSec=1\n\
         WatchdogSec={watchdog_s}\n\
         # SIGTERM stops every child (SIGTERM, then SIGKILL after the launch's grace_s).\n\
         KillMode=mixed\n\
         TimeoutStopSec=10\n\
         \n\
         [Install]\n\
         WantedBy=multi-user.target\n",
        supervisor = supervisor.display(),
        launch = launch.display(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_unit_restarts_always_and_is_watched() {
        let u = unit(
            Path::new("/opt/fonav/fonav-supervisor"),
            Path::new("/etc/fonav/robot1.toml"),
            5,
        );
        for line in [
            "Type=notify",
            "NotifyAccess=main",
            "ExecStart=/opt/fonav/fonav-supervisor --launch /etc/fonav/robot1.toml",
            "Restart=always",
            "WatchdogSec=5",
            "WantedBy=multi-user.target",
        ] {
            assert!(u.lines().any(|l| l == line), "missing `{line}` in\n{u}");
        }
    }

    #[test]
    fn without_systemd_the_watchdog_does_nothing() {
        // Tests do not run under systemd: no WATCHDOG_USEC, no NOTIFY_SOCKET.
        let mut w = Watchdog::from_env();
        assert_eq!(w.every, None);
        w.ready();
        w.feed();
    }
}
