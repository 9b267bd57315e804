//! Killing the supervisor (`--kill supervisor`). It runs as a process of its own (`fonav node
//! supervisor`), and this one stands in for systemd: at each scheduled time it SIGKILLs it, so
//! every service dies by its death signal; it waits for them to go (the launch file's grace
//! period, then SIGKILL, as systemd's `KillMode=control-group` does), and after `--down` starts
//! it again. The new supervisor cleans up after the dead run and starts every service; the world
//! resumes the episode in progress from its journal. Recovery: the kill (or the end of `--down`)
//! → every process of the launch file heartbeating again, each from a new pid, and the new world
//! handling the tick the dead one was at.

use super::{Campaign, Kill, SUPERVISOR};
use crate::error::CliError;
use crate::run::{self, Prepared};
use fonav_ipc::ports;
use fonav_shared_types::wire::{ProcessKind, ServicePrefix};
use fonav_supervisor::EVENT_LOG;
use indicatif::ProgressBar;
use std::collections::{HashMap, HashSet};
use std::process::{Child, Command, Stdio};
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

/// A process's latest heartbeat, as this harness saw it.
struct Beat {
    at: Instant,
    tick: u64,
    kind: u32,
}

/// Where the supervisor stands.
enum Sup {
    Up(Child),
    /// Killed at `killed`; `old` are its services still alive; starts again at `restart_at`.
    Down {
        killed: Instant,
        old: Vec<u32>,
        restart_at: Instant,
    },
}

/// The kill still waiting for the whole pipeline to be back.
struct Recovering {
    kill: usize,
    from: Instant,
    /// The killed run's processes.
    old: HashSet<u32>,
    /// The tick its world was handling.
    world_tick: u64,
}

/// Starts `fonav node supervisor --launch <run dir>/launch.toml`, its output appended to
/// `supervisor.log`; it dies with this process.
fn start(p: &Prepared) -> Result<Child, CliError> {
    let exe = std::env::current_exe().map_err(CliError::io("finding the fonav executable"))?;
    let log_path = p.dir.join("supervisor.log");
    let log = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&log_path)
        .map_err(CliError::io(format!("opening {}", log_path.display())))?;
    let mut cmd = Command::new(exe);
    cmd.args(["node", "supervisor", "--launch"])
        .arg(p.dir.join("launch.toml"))
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(log);
    fonav_supervisor::die_with_parent(&mut cmd);
    cmd.spawn()
        .map_err(CliError::io("starting fonav node supervisor"))
}

/// True while `pid` runs (a zombie has finished).
fn alive(pid: u32) -> bool {
    std::fs::read_to_string(format!("/proc/{pid}/stat")).is_ok_and(|s| {
        !s[s.rfind(')').map_or(0, |i| i + 1)..]
            .trim_start()
            .starts_with('Z')
    })
}

/// SIGTERM, then SIGKILL after `grace`; waits for the supervisor.
fn stop(child: &mut Child, grace: Duration) -> Option<i32> {
    // SAFETY: kill(2) on our own unreaped child.
    unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGTERM) };
    let t0 = Instant::now();
    while t0.elapsed() < grace {
        if let Ok(Some(status)) = child.try_wait() {
            return status.code();
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let _ = child.kill();
    child.wait().ok().and_then(|s| s.code())
}

/// Hangs, service deaths and main exits in the supervisors' event log.
fn logged(p: &Prepared) -> (usize, u32) {
    let text = std::fs::read_to_string(p.dir.join(EVENT_LOG)).unwrap_or_default();
    let count = |event: &str| {
        let tag = format!("\"event\":\"{event}\"");
        text.lines().filter(|l| l.contains(&tag)).count()
    };
    let restarts = count("died").saturating_sub(count("main-exited"));
    (count("hung"), restarts as u32)
}

/// Runs the campaign until the world's run is over (or Ctrl-C).
pub(super) fn campaign(
    p: &Prepared,
    times: &[f64],
    down_s: f64,
    bar: &ProgressBar,
) -> Result<Campaign, CliError> {
    let stop_flag = run::stop_flag();
    let prefix = ServicePrefix::new(&p.spec.prefix).map_err(|e| CliError::Run(e.to_string()))?;
    let node = ports::make_node(&prefix, "chaos")?;
    let beats = ports::heartbeat(&node, &prefix)?.subscriber()?;
    let grace = Duration::from_secs_f64(p.spec.grace_s);
    let everyone = p.spec.processes.len();
    let mut sup = Sup::Up(start(p)?);
    let mut seen: HashMap<u32, Beat> = HashMap::new();
    let (mut kills, mut recovering, mut main_code) = (Vec::<Kill>::new(), None::<Recovering>, None);
    let (mut next, mut started, mut restarts) = (0, None::<Instant>, 0u32);
    while !stop_flag.load(Ordering::Relaxed) {
        let now = Instant::now();
        while let Some(s) = beats
            .receive()
            .map_err(|e| CliError::Run(format!("heartbeats: {e}")))?
        {
            let (tick, kind) = (s.header.tick, s.kind);
            seen.insert(
                s.pid,
                Beat {
                    at: now,
                    tick,
                    kind,
                },
            );
        }
        let world_tick = seen
            .values()
            .filter(|b| b.kind == ProcessKind::World.code())
            .map(|b| b.tick)
            .max();
        if started.is_none() && world_tick.is_some_and(|t| t > 0) {
            started = Some(now);
        }
        // Back: every process beats from a new pid, and the world has got as far as it was.
        let back = |r: &mut Recovering| {
            let new = || {
                seen.iter()
                    .filter(|(q, b)| b.at >= r.from && !r.old.contains(q))
                    .map(|(_, b)| b)
            };
            let world = ProcessKind::World.code();
            new().count() >= everyone && new().any(|b| b.kind == world && b.tick >= r.world_tick)
        };
        if let Some(r) = recovering.take_if(back) {
            kills[r.kill].recovery_s = Some(now.saturating_duration_since(r.from).as_secs_f64());
        }
        match &mut sup {
            Sup::Up(child) => {
                if let Ok(Some(status)) = child.try_wait() {
                    // It exits by itself once the world's run is over.
                    main_code = Some(status.code());
                    break;
                }
                if let Some(s) = started
                    && next < times.len()
                    && s.elapsed().as_secs_f64() >= times[next]
                {
                    next += 1;
                    if recovering.is_none() {
                        let _ = child.kill();
                        let _ = child.wait();
                        let old: Vec<u32> = seen.keys().copied().filter(|&q| alive(q)).collect();
                        recovering = Some(Recovering {
                            kill: kills.len(),
                            from: now + Duration::from_secs_f64(down_s),
                            old: old.iter().copied().collect(),
                            world_tick: world_tick.unwrap_or(0),
                        });
                        kills.push(Kill {
                            at_s: s.elapsed().as_secs_f64(),
                            name: SUPERVISOR.into(),
                            recovery_s: None,
                        });
                        sup = Sup::Down {
                            killed: now,
                            old,
                            restart_at: now + Duration::from_secs_f64(down_s),
                        };
                    }
                }
            }
            Sup::Down {
                killed,
                old,
                restart_at,
            } => {
                old.retain(|&q| alive(q));
                if !old.is_empty() && now.saturating_duration_since(*killed) > grace {
                    for &q in old.iter() {
                        tracing::warn!("process {q} outlived its supervisor by {grace:?}: SIGKILL");
                        // SAFETY: kill(2) on a pid that heartbeated on this run's prefix.
                        unsafe { libc::kill(q as libc::pid_t, libc::SIGKILL) };
                    }
                }
                if old.is_empty() && now >= *restart_at {
                    seen.retain(|&q, _| alive(q));
                    sup = Sup::Up(start(p)?);
                    restarts += 1;
                }
            }
        }
        let state = match &sup {
            Sup::Up(c) => format!("supervisor {} up", c.id()),
            Sup::Down { old, .. } => format!("supervisor DOWN ({} services left)", old.len()),
        };
        let beating = seen
            .values()
            .filter(|b| now.saturating_duration_since(b.at) < Duration::from_secs(1))
            .count();
        bar.set_message(format!(
            "kills {}/{} | {state} | {beating}/{everyone} beating | world t{}",
            kills.len(),
            times.len(),
            world_tick.unwrap_or(0)
        ));
        bar.tick();
        std::thread::sleep(Duration::from_millis(10));
    }
    if let Sup::Up(child) = &mut sup
        && main_code.is_none()
    {
        stop(child, grace + Duration::from_secs(1));
    }
    let (hangs, service_restarts) = logged(p);
    Ok(Campaign {
        kills,
        hangs,
        main_code,
        restarts: service_restarts,
        supervisor_restarts: restarts,
    })
}
