//! Recording real MPC ticks: S1–S3 episodes with recording controllers (the same agents as
//! `fonav eval --controller mpc --predictor cvm`), saved as JSON lines, one `Instance` a line.

use crate::Error;
use fonav_harness::{AgentSpec, ControllerKind, PredictorKind};
use fonav_mpc::{Instance, Recorder};
use fonav_rt_config::Config;
use fonav_sim::{Scenario, run_episode, run_seed};
use std::io::{BufRead, BufReader, BufWriter, Write};
use std::path::Path;
use std::sync::{Arc, Mutex};

/// Runs `runs` episodes of `scenario` (run r seeded `run_seed(seed, r)`) with MPC controllers
/// that record every tick, and returns the ticks in order.
pub fn record(
    scenario: &Scenario,
    config: &Config,
    runs: u32,
    seed: u64,
) -> Result<Vec<Instance>, Error> {
    let mut all = Vec::new();
    for r in 0..runs {
        let rec: Recorder = Arc::new(Mutex::new(Vec::new()));
        let mut agents = AgentSpec::new(ControllerKind::Mpc, PredictorKind::Cvm)
            .with_recorder(rec.clone())
            .build(scenario, config, run_seed(seed, r))?;
        run_episode(scenario, config, r, run_seed(seed, r), &mut agents, None);
        drop(agents);
        let ticks = match Arc::try_unwrap(rec) {
            Ok(m) => m.into_inner().unwrap_or_else(|e| e.into_inner()),
            Err(shared) => shared.lock().map(|v| v.clone()).unwrap_or_default(),
        };
        all.extend(ticks);
    }
    Ok(all)
}

/// Writes instances as JSON lines.
pub fn write_jsonl(path: &Path, instances: &[Instance]) -> Result<(), Error> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    let mut w = BufWriter::new(std::fs::File::create(path)?);
    for inst in instances {
        serde_json::to_writer(&mut w, inst)?;
        w.write_all(b"\n")?;
    }
    w.flush()?;
    Ok(())
}

/// Reads instances written by [`write_jsonl`]; blank lines are skipped.
pub fn read_jsonl(path: &Path) -> Result<Vec<Instance>, Error> {
    let r = BufReader::new(std::fs::File::open(path)?);
    let mut out = Vec::new();
    for (i, line) in r.lines().enumerate() {
        let line = line?;
        if line.trim().is_empty() {
            continue;
        }
        let inst = serde_json::from_str(&line)
            .map_err(|e| format!("{}:{}: not an Instance: {e}", path.display(), i + 1))?;
        out.push(inst);
    }
    Ok(out)
}

/// At most `max` instances, evenly spaced so every episode and phase stays represented.
pub fn subsample(instances: Vec<Instance>, max: usize) -> Vec<Instance> {
    let n = instances.len();
    if n <= max {
        return instances;
    }
    let mut keep = (0..max).map(|i| i * n / max).peekable();
    instances
        .into_iter()
        .enumerate()
        .filter_map(|(i, inst)| {
            (keep.peek() == Some(&i)).then(|| {
                keep.next();
                inst
            })
        })
        .collect()
}
