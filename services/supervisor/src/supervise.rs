//! [`Supervisor`]: starts the processes of a [`LaunchSpec`], restarts what dies, detects hangs,
//! cleans up after dead iceoryx2 nodes, and stops everything (SIGTERM, then SIGKILL after the
//! grace period).
//!
//! Health comes from two sources: the child's exit status (the supervisor is the parent, so it
//! sees a SIGKILL at once) and heartbeats (a process alive but silent for `hang_timeout_s` is
//! killed and restarted). Every service exists before the first child starts (notes §3.6).

use crate::launch::{LaunchSpec, ProcessSpec};
pub use crate::proc::{Event, Proc, ProcState};
use fonav_ipc::ipc;
use fonav_ipc::ports::{self, AllServices, Ipc};
use fonav_ipc::{Error as NodeError, Result};
use fonav_shared_types::wire::{Heartbeat, ServicePrefix};
use iceoryx2::node::NodeState;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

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
        if let Some(prio) = p.spec.rt_priority {
            cmd.arg("--rt-priority").arg(prio.to_string());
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
