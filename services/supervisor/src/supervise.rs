//! [`Supervisor`]: starts the processes of a [`LaunchSpec`], restarts what dies, detects hangs,
//! cleans up after dead iceoryx2 nodes, and stops everything (SIGTERM, then SIGKILL after the
//! grace period).
//!
//! Health comes from two sources: the child's exit status (the supervisor is the parent, so it
//! sees a SIGKILL at once) and heartbeats (a process alive but silent for `hang_timeout_s` is
//! killed and restarted). Every service exists before the first child starts (notes §3.6).

use crate::launch::{LaunchSpec, ProcessSpec};
use fonav_ipc::ipc;
use fonav_ipc::ports::{self, AllServices, Ipc};
use fonav_ipc::{Error as NodeError, Result};
use fonav_shared_types::wire::{Heartbeat, ServicePrefix};
use iceoryx2::node::NodeState;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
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
    child: Option<Child>,
    pid: u32,
    started: Instant,
    last_beat: Option<Instant>,
    restart_at: Option<Instant>,
    died_at: Option<Instant>,
    /// Fault injection: not restarted before this.
    down_until: Option<Instant>,
    consecutive: usize,
}

impl Proc {
    /// The instance exited with `code` (None: killed by a signal): the run ends if it was the
    /// main process, else a restart is scheduled after its backoff.
    fn exited(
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
    fn check_hang(&mut self, hang_s: f64, now: Instant, events: &mut Vec<Event>) {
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

/// Something that happened during [`Supervisor::poll`].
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

/// See the module docs.
pub struct Supervisor {
    spec: LaunchSpec,
    /// The processes, in launch order.
    pub procs: Vec<Proc>,
    node: Node<Ipc>,
    _services: AllServices,
    heartbeats: Subscriber<Ipc, Heartbeat, ()>,
    cfg: iceoryx2::config::Config,
    last_janitor: Instant,
}

impl Supervisor {
    /// Creates every service of the run, then starts every process.
    pub fn start(spec: LaunchSpec) -> Result<Self> {
        let prefix = ServicePrefix::new(&spec.prefix)
            .map_err(|e| NodeError::Usage(format!("prefix: {e}")))?;
        std::fs::create_dir_all(&spec.run_dir)
            .map_err(|e| NodeError::Usage(format!("creating {}: {e}", spec.run_dir.display())))?;
        for (dead, files) in crate::remove_dead_runs(&spec.prefix) {
            tracing::warn!(
                "removed the leftovers of the dead run `{dead}`: {files} iceoryx2 files besides \
                 its management object"
            );
        }
        let node = ports::make_node(&prefix, "supervisor")?;
        let services = AllServices::open(&node, &prefix, spec.robots)?;
        let heartbeats = ports::heartbeat(&node, &prefix)?.subscriber()?;
        let procs = spec
            .processes
            .iter()
            .map(|p| Proc {
                spec: p.clone(),
                state: ProcState::Starting,
                restarts: 0,
                tick: 0,
                last_exit: None,
                child: None,
                pid: 0,
                started: Instant::now(),
                last_beat: None,
                restart_at: None,
                died_at: None,
                down_until: None,
                consecutive: 0,
            })
            .collect();
        let mut sup = Self {
            cfg: prefix.iceoryx_config(),
            spec,
            procs,
            node,
            _services: services,
            heartbeats,
            last_janitor: Instant::now(),
        };
        for i in 0..sup.procs.len() {
            sup.spawn(i)?;
        }
        Ok(sup)
    }

    /// The launch spec.
    pub fn spec(&self) -> &LaunchSpec {
        &self.spec
    }

    fn program(p: &ProcessSpec) -> PathBuf {
        let beside = std::env::current_exe()
            .ok()
            .and_then(|e| e.parent().map(|d| d.join(&p.program)));
        match beside {
            Some(b) if p.program.components().count() == 1 && b.is_file() => b,
            _ => p.program.clone(),
        }
    }

    fn spawn(&mut self, i: usize) -> Result<()> {
        let p = &mut self.procs[i];
        let log_path = self.spec.run_dir.join(format!("{}.log", p.spec.name));
        let log = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&log_path)
            .map_err(|e| NodeError::Usage(format!("{}: {e}", log_path.display())))?;
        let err_log = log
            .try_clone()
            .map_err(|e| NodeError::Usage(format!("{}: {e}", log_path.display())))?;
        let mut cmd = Command::new(Self::program(&p.spec));
        cmd.args(&p.spec.args)
            .stdin(Stdio::null())
            .stdout(log)
            .stderr(err_log);
        if let Some(core) = p.spec.core {
            cmd.arg("--core").arg(core.to_string());
        }
        crate::child::die_with_parent(&mut cmd);
        let child = cmd.spawn().map_err(|e| {
            NodeError::Usage(format!(
                "starting {} ({}): {e}",
                p.spec.name,
                p.spec.program.display()
            ))
        })?;
        p.pid = child.id();
        p.child = Some(child);
        p.state = ProcState::Starting;
        p.started = Instant::now();
        p.last_beat = None;
        p.restart_at = None;
        Ok(())
    }

    /// Sends SIGKILL to process `name` now (fault injection); it is restarted like any death.
    pub fn kill(&mut self, name: &str) -> bool {
        self.kill_for(name, Duration::ZERO)
    }

    /// Sends SIGKILL to process `name` and keeps it down for at least `down` before the usual
    /// restart (fault injection of an outage, not just a crash).
    pub fn kill_for(&mut self, name: &str, down: Duration) -> bool {
        match self.procs.iter_mut().find(|p| p.spec.name == name) {
            Some(p) if p.child.is_some() => {
                p.down_until = Some(Instant::now() + down);
                // SAFETY: kill(2) on a pid this process spawned and has not reaped yet.
                unsafe { libc::kill(p.pid as libc::pid_t, libc::SIGKILL) == 0 }
            }
            _ => false,
        }
    }

    /// One round of supervision: reaps, restarts, reads heartbeats, detects hangs, runs the
    /// janitor. Call it every few tens of milliseconds.
    pub fn poll(&mut self) -> Result<Vec<Event>> {
        let mut events = Vec::new();
        let now = Instant::now();
        self.read_heartbeats(now, &mut events)?;
        let hang = self.spec.hang_timeout_s;
        for i in 0..self.procs.len() {
            let p = &mut self.procs[i];
            if let Some(child) = p.child.as_mut() {
                match child.try_wait() {
                    Ok(Some(status)) => {
                        p.exited(status.code(), now, &self.spec.backoff_s, &mut events)
                    }
                    Ok(None) => p.check_hang(hang, now, &mut events),
                    Err(e) => tracing::warn!("waiting for {}: {e}", p.spec.name),
                }
            } else if p.state == ProcState::Restarting && p.restart_at.is_some_and(|t| now >= t) {
                p.restarts += 1;
                self.janitor();
                self.spawn(i)?;
            }
        }
        if self.last_janitor.elapsed() > Duration::from_millis(500) {
            self.janitor();
        }
        Ok(events)
    }

    /// Marks every process that heartbeated (matched by pid: a restarted process has a new one)
    /// alive; a restarted one's first heartbeat ends its recovery.
    fn read_heartbeats(&mut self, now: Instant, events: &mut Vec<Event>) -> Result<()> {
        while let Some(s) = self
            .heartbeats
            .receive()
            .map_err(|e| ipc("receiving heartbeats", &e))?
        {
            let pid = s.pid;
            if let Some(p) = self
                .procs
                .iter_mut()
                .find(|p| p.pid == pid && p.child.is_some())
            {
                p.last_beat = Some(now);
                p.tick = s.header.tick;
                if p.state == ProcState::Starting {
                    p.state = ProcState::Running;
                    if let Some(died) = p.died_at.take() {
                        events.push(Event::Recovered {
                            name: p.spec.name.clone(),
                            recovery_s: now.duration_since(died).as_secs_f64(),
                        });
                    }
                }
            }
        }
        Ok(())
    }

    /// Removes what dead nodes left behind (nothing is freed until someone does, notes §3.8).
    pub fn janitor(&mut self) {
        self.last_janitor = Instant::now();
        let mut dead = Vec::new();
        let _ = Node::<Ipc>::list(&self.cfg, |state| {
            if let NodeState::Dead(v) = state {
                dead.push(v);
            }
            CallbackProgression::Continue
        });
        for v in dead {
            let _ = v.try_remove_stale_resources();
        }
        let _ = self.node.try_cleanup_dead_nodes();
    }

    /// True while the main process (if any) runs.
    pub fn main_running(&self) -> bool {
        self.procs
            .iter()
            .filter(|p| p.spec.main)
            .all(|p| p.child.is_some())
    }

    /// Stops every process: SIGTERM, then SIGKILL for those still alive after the grace period.
    pub fn stop_all(&mut self) {
        for p in &mut self.procs {
            if p.child.is_some() {
                // SAFETY: kill(2) on our own unreaped child.
                unsafe { libc::kill(p.pid as libc::pid_t, libc::SIGTERM) };
            }
            p.restart_at = None;
        }
        let t0 = Instant::now();
        let grace = Duration::from_secs_f64(self.spec.grace_s);
        loop {
            let mut alive = false;
            for p in &mut self.procs {
                if let Some(c) = p.child.as_mut() {
                    match c.try_wait() {
                        Ok(Some(status)) => {
                            p.last_exit = status.code();
                            p.child = None;
                            p.state = ProcState::Exited;
                        }
                        _ => alive = true,
                    }
                } else {
                    p.state = ProcState::Exited;
                }
            }
            if !alive {
                break;
            }
            if t0.elapsed() > grace {
                for p in &mut self.procs {
                    if let Some(mut c) = p.child.take() {
                        tracing::warn!("{} ignored SIGTERM for {grace:?}: SIGKILL", p.spec.name);
                        let _ = c.kill();
                        let _ = c.wait();
                        p.state = ProcState::Exited;
                    }
                }
                break;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        self.janitor();
    }
}

impl Drop for Supervisor {
    fn drop(&mut self) {
        if self.procs.iter().any(|p| p.child.is_some()) {
            self.stop_all();
        }
    }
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
