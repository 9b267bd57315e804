//! The start barrier: the world (or a bridge standing in for it) publishes tick 0 only once every service has joined, so that no
//! one misses the first tick and a lockstep run starts from the same state as in-process.

use crate::{Error as NodeError, Ipc, NodeContext, Result, ipc};
use fonav_shared_types::wire::{Heartbeat, ProcessKind};
use iceoryx2::port::subscriber::Subscriber;
use std::collections::BTreeSet;
use std::time::{Duration, Instant};

/// Waits until the predictor, the grouper and the MPC of every one of `robots` robots have sent
/// a heartbeat (each sends its first once all its ports exist).
pub fn wait_for_peers(
    ctx: &mut NodeContext,
    hb: &Subscriber<Ipc, Heartbeat, ()>,
    robots: usize,
    timeout_s: f64,
) -> Result<()> {
    let mut missing: BTreeSet<(ProcessKind, u16)> = [ProcessKind::Predictor, ProcessKind::Grouper]
        .into_iter()
        .map(|k| (k, 0))
        .chain((0..robots as u16).map(|i| (ProcessKind::Mpc, i)))
        .collect();
    let t0 = Instant::now();
    while !missing.is_empty() {
        if !ctx.running() {
            return Ok(());
        }
        if t0.elapsed().as_secs_f64() > timeout_s {
            return Err(NodeError::Timeout(format!(
                "no heartbeat within {timeout_s} s from {missing:?}"
            )));
        }
        while let Some(s) = hb.receive().map_err(|e| ipc("receiving heartbeats", &e))? {
            if let Some(who) = ProcessKind::split_source_id(s.header.source) {
                missing.remove(&who);
            }
        }
        ctx.beat(0);
        std::thread::sleep(Duration::from_millis(20));
    }
    Ok(())
}
