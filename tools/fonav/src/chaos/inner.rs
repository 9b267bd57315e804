//! Killing services: the supervisor runs in this process, which SIGKILLs one of `targets` at
//! each scheduled time through it and times each recovery (kill, or the end of a `--down`
//! outage → the new instance's first heartbeat).

use super::{Campaign, Kill};
use crate::error::CliError;
use crate::run::{self, Prepared};
use fonav_supervisor::{Event, ProcState, Supervisor};
use indicatif::ProgressBar;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use std::collections::HashMap;
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

/// Runs the campaign until the world's run is over (or Ctrl-C) and stops every process.
pub(super) fn campaign(
    p: &Prepared,
    targets: &[String],
    times: &[f64],
    down_s: f64,
    rng: &mut ChaCha8Rng,
    bar: &ProgressBar,
) -> Result<Campaign, CliError> {
    let stop = run::stop_flag();
    // With --hosts, one supervisor per host; a link's kill cuts its host off for `down_s`.
    let mut sups = std::iter::once(&p.spec)
        .chain(&p.others)
        .map(|s| Supervisor::start(s.clone()).map_err(|e| CliError::Run(e.to_string())))
        .collect::<Result<Vec<_>, _>>()?;
    let (mut main_code, mut hangs) = (None, 0usize);
    let mut kills: Vec<Kill> = Vec::new();
    // Service → index in `kills` of its kill still waiting for the new instance's heartbeat.
    let mut waiting: HashMap<String, (usize, Instant)> = HashMap::new();
    let mut next = 0;
    // The pipeline's clock starts when the world is ready; kills count from the first tick.
    let mut started: Option<Instant> = None;
    while !stop.load(Ordering::Relaxed) {
        let mut events = Vec::new();
        for sup in &mut sups {
            events.extend(sup.poll().map_err(|e| CliError::Run(e.to_string()))?);
        }
        for e in events {
            match e {
                Event::MainExited { code } => main_code = Some(code),
                Event::Hung { name } => {
                    tracing::warn!("{name} hung and was killed");
                    hangs += 1;
                }
                Event::Recovered { name, .. } => {
                    if let Some((i, from)) = waiting.remove(&name) {
                        let back = Instant::now().saturating_duration_since(from);
                        kills[i].recovery_s = Some(back.as_secs_f64());
                    }
                }
                Event::Died { .. } => {}
            }
        }
        if main_code.is_some() {
            break;
        }
        let world_ticking = sups[0].procs.iter().any(|q| q.spec.main && q.tick > 0);
        if started.is_none() && world_ticking {
            started = Some(Instant::now());
        }
        if let Some(s) = started
            && next < times.len()
            && s.elapsed().as_secs_f64() >= times[next]
        {
            next += 1;
            let up: Vec<&String> = targets
                .iter()
                .filter(|n| !waiting.contains_key(*n))
                .filter(|n| {
                    sups.iter()
                        .flat_map(|s| &s.procs)
                        .any(|q| &q.spec.name == *n && q.state == ProcState::Running)
                })
                .collect();
            if !up.is_empty() {
                let name = up[rng.random_range(0..up.len())].clone();
                let down = Duration::from_secs_f64(down_s);
                let owner = sups
                    .iter_mut()
                    .find(|s| s.procs.iter().any(|q| q.spec.name == name));
                if owner.is_some_and(|s| s.kill_for(&name, down)) {
                    waiting.insert(name.clone(), (kills.len(), Instant::now() + down));
                    kills.push(Kill {
                        at_s: s.elapsed().as_secs_f64(),
                        name,
                        recovery_s: None,
                    });
                }
            }
        }
        bar.set_message(format!(
            "kills {}/{} | {}",
            kills.len(),
            times.len(),
            run::status_line(&sups[0])
        ));
        bar.tick();
        std::thread::sleep(Duration::from_millis(10));
    }
    let mut restarts = 0;
    for sup in &mut sups {
        sup.stop_all();
        restarts += sup.procs.iter().map(|q| q.restarts).sum::<u32>();
    }
    Ok(Campaign {
        kills,
        hangs,
        main_code,
        restarts,
        supervisor_restarts: 0,
    })
}
