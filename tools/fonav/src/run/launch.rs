//! The launch file of a run: which processes, on which cores, at which real-time priorities.

use super::{Bridge, RunArgs};
use crate::error::CliError;
use fonav_sim::run_seed;
use fonav_supervisor::{LaunchSpec, ProcessSpec};
use std::path::Path;
use std::sync::atomic::Ordering;

/// The processes of a run, on a machine with at least two cores: world (or the bridge in its
/// place), predictor and grouper
/// on core 0; the MPCs alternate, starting on core 1. The MPCs all start when the ellipses
/// arrive, so spreading them over both cores shortens tracks → command; the predictor and
/// grouper have finished by then.
///
/// Real-time priorities (`--rt-priority` P > 0, not in lockstep) rise downstream: predictor P, grouper P+1, MPCs
/// P+2, world (or bridge) P+3. A process woken by a hop then preempts its sender's remaining work and
/// anything else on the core (an MPC's state arrives while the predictor on its core infers),
/// and the world's tick and the commands it collects come first of all.
pub(super) fn launch_spec(
    args: &RunArgs,
    dir: &Path,
    model: &Path,
    robots: usize,
) -> Result<LaunchSpec, CliError> {
    static RUNS: std::sync::atomic::AtomicU32 = std::sync::atomic::AtomicU32::new(0);
    let prefix = format!(
        "run{}_{}",
        std::process::id(),
        RUNS.fetch_add(1, Ordering::Relaxed)
    );
    let exe = std::env::current_exe().map_err(CliError::io("finding the fonav executable"))?;
    let two = std::thread::available_parallelism().is_ok_and(|n| n.get() >= 2);
    let core = |c: usize| two.then_some(c);
    let mut common = vec![
        "--prefix".to_string(),
        prefix.clone(),
        "--run-dir".into(),
        dir.display().to_string(),
    ];
    if args.lockstep {
        common.push("--lockstep".into());
    }
    // Lockstep waits on every peer whatever the latency, and a debug build's FIFO MPC would
    // hold its core for seconds: real time only.
    let base = if args.lockstep { 0 } else { args.rt_priority };
    let proc = |name: &str, mut a: Vec<String>, c: Option<usize>, main: bool| {
        a.extend(common.iter().cloned());
        let rise = match name {
            "predictor" => 0,
            "grouper" => 1,
            "world" | "ros2" => 3,
            _ => 2,
        };
        ProcessSpec {
            name: name.into(),
            program: exe.clone(),
            args: a,
            core: c,
            rt_priority: (base > 0).then_some(base + rise),
            main,
        }
    };
    let s = |v: &[&str]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>();
    let mut world = s(&["node", "world", "--scenario", &args.scenario, "--seed"]);
    world.push(args.seed.to_string());
    if let Some(d) = args.duration {
        world.push("--duration-s".into());
        world.push(d.to_string());
    }
    let main = match args.bridge {
        None => proc("world", world, core(0), true),
        Some(Bridge::Ros2) => {
            let mut a = s(&["node", "ros2"]);
            if let Some(d) = args.duration {
                a.extend(["--duration-s".into(), d.to_string()]);
            }
            proc("ros2", a, core(0), true)
        }
    };
    let mut processes = vec![
        main,
        proc(
            "predictor",
            s(&["node", "predictor", "--model", &model.display().to_string()]),
            core(0),
            false,
        ),
        proc(
            "grouper",
            s(&[
                "node",
                "grouper",
                "--seed",
                &run_seed(args.seed, 0).to_string(),
            ]),
            core(0),
            false,
        ),
    ];
    for i in 0..robots {
        processes.push(proc(
            &format!("mpc-{i}"),
            s(&["node", "mpc", "--robot-id", &i.to_string()]),
            core((i + 1) % 2),
            false,
        ));
    }
    Ok(LaunchSpec {
        prefix,
        run_dir: dir.to_path_buf(),
        robots,
        grace_s: 2.0,
        // Lockstep waits on the slowest peer by design (a debug build's MPC takes seconds).
        hang_timeout_s: if args.lockstep { 60.0 } else { 2.0 },
        backoff_s: vec![0.05, 0.2, 1.0],
        processes,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser)]
    struct Cli {
        #[command(flatten)]
        run: RunArgs,
    }

    /// Each process's real-time priority for these `fonav run` arguments, by name.
    fn priorities(args: &[&str]) -> Vec<(String, Option<u8>)> {
        let cli = Cli::try_parse_from(std::iter::once("run").chain(args.iter().copied()))
            .expect("arguments parse");
        let spec = launch_spec(&cli.run, Path::new("/tmp/run"), Path::new("m.onnx"), 2)
            .expect("launch spec");
        spec.processes
            .into_iter()
            .map(|p| (p.name, p.rt_priority))
            .collect()
    }

    #[test]
    fn priorities_rise_downstream_in_real_time_only() {
        let named = |v: [Option<u8>; 5]| {
            ["world", "predictor", "grouper", "mpc-0", "mpc-1"]
                .into_iter()
                .map(String::from)
                .zip(v)
                .collect::<Vec<_>>()
        };
        let p = priorities(&["--rt-priority", "20"]);
        assert_eq!(p, named([Some(23), Some(20), Some(21), Some(22), Some(22)]));
        let p = priorities(&[]);
        assert_eq!(p, named([Some(13), Some(10), Some(11), Some(12), Some(12)]));
        assert_eq!(priorities(&["--rt-priority", "0"]), named([None; 5]));
        assert_eq!(priorities(&["--lockstep"]), named([None; 5]));
    }
}
