//! `fonav run`: the whole pipeline as separate processes over iceoryx2 — world, predictor,
//! grouper and one MPC per robot under the supervisor — in real time (default) or lockstep. At
//! the end: the metrics, the latency report and a GIF.

use crate::error::CliError;
pub use crate::precision::Precision;
use crate::records::{read_json, read_records, summarise};
use crate::{render, report};
use fonav_harness::{ConfigLayers, PredictorKind};
use fonav_shared_types::mission::Mission;
use fonav_sim::metrics::Summary;
use fonav_sim::{EpisodeRecord, Scenario, Stepper, run_seed};
use fonav_supervisor::{DEFAULT_RT_PRIORITY, Event, LaunchSpec, ProcState, Supervisor};
use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

mod hosts;
mod launch;

pub(crate) use hosts::{parse_millis, parse_percent};

use launch::launch_spec;

/// Arguments of `fonav run`.
#[derive(Debug, Clone, clap::Args)]
pub struct RunArgs {
    /// Scenario: a built-in name (s1, s2, s3, group-vs-individual, long-term) or a TOML file.
    #[arg(long, default_value = "s2")]
    pub scenario: String,
    /// Run for this long (e.g. `90s`, `10m`), chaining episodes; default: one episode.
    #[arg(long, value_parser = parse_duration)]
    pub duration: Option<f64>,
    /// Lockstep: the world waits for every command of a tick (equals `fonav eval` bit for bit).
    #[arg(long)]
    pub lockstep: bool,
    /// The learned predictor (the pipeline runs the network; cvm/ncvm/none are `fonav eval`'s).
    #[arg(long, value_enum, default_value = "enll")]
    pub predictor: PredictorKind,
    /// ONNX model (default: the shipped model `--precision` picks).
    #[arg(long, value_name = "FILE")]
    pub model: Option<PathBuf>,
    /// Which shipped model runs when `--model` is not given.
    #[arg(long, value_enum, default_value = "auto")]
    pub precision: Precision,
    /// Seed: episode e draws from the seed of run e of `fonav eval --seed`.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Where the run directory goes.
    #[arg(long, default_value = "runs")]
    pub out: PathBuf,
    /// Skip the GIF.
    #[arg(long)]
    pub no_gif: bool,
    /// Also write the run as an MCAP file that Foxglove opens as it is (topics: `/map`,
    /// `/scene`, `/robot_<i>/cmd`; README), made after the run. With --lockstep each episode is
    /// replayed in-process from the same seed and, where it matches the pipeline's record, has
    /// the plans and forecast ellipses too (a one-episode file then equals `fonav eval
    /// --record`'s run 0). In real time it holds only what `records.jsonl` keeps: robots,
    /// people, commands and the map — no plans, ellipses or per-tick latency (the latency
    /// histograms are `fonav report`'s).
    #[arg(long, value_name = "FILE.mcap")]
    pub record: Option<PathBuf>,
    /// Real-time (SCHED_FIFO) priority of the services, 0 for the normal scheduler: the
    /// predictor runs at this, the grouper at +1, each MPC at +2 and the world at +3, so that a
    /// woken process runs at once instead of waiting out others' time slices on a shared core
    /// (needs CAP_SYS_NICE or root; without it each service warns and runs normally). Real
    /// time only: `--lockstep` runs every service normally.
    #[arg(long, default_value_t = DEFAULT_RT_PRIORITY, value_parser = clap::value_parser!(u8).range(0..=96))]
    pub rt_priority: u8,
    /// Print one JSON object (the eval summary keys plus `ticks`, `missed_commands`,
    /// `run_dir`) instead of the report.
    #[arg(long)]
    pub json: bool,
    /// Drive a real robot through a bridge instead of the simulated world: `ros2` takes
    /// people and odometry from ROS 2 and sends cmd_vel (topics in `[ros2]`, README). The
    /// scenario then gives only the map and the route; the run lasts `--duration` (or until
    /// Ctrl-C) and its report is the bridge's counts and the latency.
    #[arg(long, value_enum)]
    pub bridge: Option<Bridge>,
    /// Split the run into this many robot hosts on this machine, each with its own iceoryx2
    /// prefix and supervisor, joined only by Zenoh links on loopback: host 0 runs the world,
    /// predictor and grouper, robot i's MPC runs on host i mod N (`launch-host<h>.toml` per
    /// host in the run directory).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u16).range(1..=8))]
    pub hosts: u16,
    /// With --hosts: delay added to every message a host takes in (e.g. `50ms`).
    #[arg(long, value_parser = hosts::parse_millis)]
    pub link_delay: Option<f64>,
    /// With --hosts: share of the messages a host takes in that are lost (e.g. `5%`; not
    /// with --lockstep).
    #[arg(long, value_parser = hosts::parse_percent)]
    pub link_loss: Option<f64>,
    #[command(flatten)]
    /// Configuration.
    pub config: ConfigLayers,
}

/// A bridge to a real robot, in the world's place.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Bridge {
    /// ROS 2 over DDS (`fonav node ros2`).
    Ros2,
}

/// `10m`, `90s`, `1.5h` or plain seconds.
pub(crate) fn parse_duration(s: &str) -> Result<f64, String> {
    let (num, unit) = match s.find(|c: char| c.is_ascii_alphabetic()) {
        Some(i) => s.split_at(i),
        None => (s, "s"),
    };
    let v: f64 = num
        .trim()
        .parse()
        .map_err(|_| format!("`{s}`: expected e.g. 90s, 10m or 1h"))?;
    let scale = match unit {
        "s" => 1.0,
        "m" | "min" => 60.0,
        "h" => 3600.0,
        _ => return Err(format!("`{s}`: unit must be s, m or h")),
    };
    if !(v.is_finite() && v > 0.0) {
        return Err(format!("`{s}`: must be > 0"));
    }
    Ok(v * scale)
}

/// `2s`, `500ms` or plain seconds, ≥ 0.
pub(crate) fn parse_seconds(s: &str) -> Result<f64, String> {
    let v = match s.strip_suffix("ms") {
        Some(ms) => ms.trim().parse::<f64>().map(|v| v / 1e3),
        None => s.trim_end_matches('s').trim().parse::<f64>(),
    }
    .map_err(|_| format!("`{s}`: expected e.g. 2s or 500ms"))?;
    if !(v.is_finite() && v >= 0.0) {
        return Err(format!("`{s}`: must be ≥ 0"));
    }
    Ok(v)
}

#[derive(Debug, Serialize)]
struct JsonReport {
    scenario: String,
    seed: u64,
    lockstep: bool,
    #[serde(flatten)]
    summary: Summary,
    ticks: u64,
    missed_commands: u64,
    episodes: u32,
    restarts: u32,
    model: String,
    run_dir: String,
}

/// A run directory made ready to launch: configuration, mission and launch file written.
pub(crate) struct Prepared {
    /// The run directory (absolute).
    pub dir: PathBuf,
    /// The scenario.
    pub scenario: Scenario,
    /// The run's configuration.
    pub config: fonav_rt_config::Config,
    /// The robots' tasks of the first episode.
    pub tasks: Vec<fonav_shared_types::RobotTask>,
    /// The ONNX model the predictor runs.
    pub model: PathBuf,
    /// What the supervisor launches (with --hosts: host 0's group).
    pub spec: LaunchSpec,
    /// With --hosts: the other hosts' groups, each under a supervisor of its own.
    pub others: Vec<LaunchSpec>,
}

/// What a finished run left: its records and totals, read back from the run directory.
pub(crate) struct Collected {
    /// One record per episode.
    pub records: Vec<EpisodeRecord>,
    /// The world's totals.
    pub totals: fonav_world::WorldTotals,
    /// The eval summary of the records.
    pub summary: Summary,
    /// Restarts over all processes.
    pub restarts: u32,
    /// iceoryx2 files left after every process had stopped (then removed).
    pub leftovers: usize,
}

/// Writes `<out>/<kind>-<scenario>-<mode>-seed<S>/` with the run's configuration, mission and
/// launch file.
pub(crate) fn prepare(args: &RunArgs, kind: &str) -> Result<Prepared, CliError> {
    if !args.predictor.is_learned() {
        return Err(CliError::Usage(
            "--predictor: the pipeline runs a learned model (enll, nll, kld or bce)".into(),
        ));
    }
    hosts::check(args)?;
    let scenario = Scenario::load(&args.scenario)?;
    let config = crate::config::build(&args.config, Some(&scenario))?;
    let mode = if args.lockstep { "lockstep" } else { "rt" };
    let dir = args.out.join(format!(
        "{kind}-{}-{mode}-seed{}",
        scenario.file.name, args.seed
    ));
    if dir.exists() {
        std::fs::remove_dir_all(&dir)
            .map_err(CliError::io(format!("clearing {}", dir.display())))?;
    }
    std::fs::create_dir_all(&dir).map_err(CliError::io(format!("creating {}", dir.display())))?;
    let dir = dir
        .canonicalize()
        .map_err(CliError::io("resolving the run directory"))?;
    let write = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).map_err(CliError::io(format!("writing {}", p.display())))
    };
    write("config.toml", &config.to_toml())?;
    let first = Stepper::new(&scenario, &config, 0, run_seed(args.seed, 0));
    let tasks = first.tasks().to_vec();
    Mission::new(first.world().map(), &tasks)
        .save(&dir.join("mission.json"))
        .map_err(|e| CliError::Run(e.to_string()))?;
    let model = args.model.clone().unwrap_or_else(|| {
        args.precision
            .model(args.predictor, &scenario.file.map, &config.predictor)
    });
    let mut spec = launch_spec(args, &dir, &model, tasks.len())?;
    let mut others = Vec::new();
    if args.hosts > 1 {
        let faults = hosts::LinkFaults {
            delay_ms: args.link_delay.unwrap_or(0.0),
            loss_pct: args.link_loss.unwrap_or(0.0),
        };
        others = hosts::split(&spec, usize::from(args.hosts), faults, args.seed)?;
        spec = others.remove(0);
        for (h, g) in others.iter().enumerate() {
            write(&format!("launch-host{}.toml", h + 1), &g.to_toml())?;
        }
    }
    write("launch.toml", &spec.to_toml())?;
    Ok(Prepared {
        dir,
        scenario,
        config,
        tasks,
        model,
        spec,
        others,
    })
}

/// Stops everything, counts and removes the iceoryx2 leftovers, and reads the run back.
/// `main_code` is how the world exited (`None`: interrupted).
pub(crate) fn collect(
    p: &Prepared,
    mut sup: Supervisor,
    main_code: Option<Option<i32>>,
    t0: Instant,
) -> Result<Collected, CliError> {
    sup.stop_all();
    let restarts: u32 = sup.procs.iter().map(|p| p.restarts).sum();
    drop(sup);
    read_back(p, main_code, t0, restarts)
}

/// [`collect`] once every process of the run has stopped: `restarts` as the supervisors
/// counted them.
pub(crate) fn read_back(
    p: &Prepared,
    main_code: Option<Option<i32>>,
    t0: Instant,
    restarts: u32,
) -> Result<Collected, CliError> {
    let leftovers = std::iter::once(&p.spec)
        .chain(&p.others)
        .map(|s| fonav_supervisor::remove_shm_leftovers(&s.prefix))
        .sum::<usize>();
    if leftovers > 0 {
        tracing::warn!(
            "{leftovers} iceoryx2 files of run {} were left and removed",
            p.spec.prefix
        );
    }
    match main_code {
        Some(Some(0)) => {}
        Some(code) => {
            return Err(CliError::Run(format!(
                "the world exited with {code:?}; see {}/world.log",
                p.dir.display()
            )));
        }
        None => {
            eprintln!(
                "fonav: interrupted after {:.1} s",
                t0.elapsed().as_secs_f64()
            );
        }
    }
    let records = read_records(&p.dir.join("records.jsonl"))?;
    let totals: fonav_world::WorldTotals = read_json(&p.dir.join("world.json"))?;
    let summary = summarise(&records, &p.tasks, &p.scenario, &p.config);
    Ok(Collected {
        records,
        totals,
        summary,
        restarts,
        leftovers,
    })
}

/// Registers SIGINT and SIGTERM on a flag the supervision loop polls.
pub(crate) fn stop_flag() -> Arc<AtomicBool> {
    let stop = Arc::new(AtomicBool::new(false));
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        let _ = signal_hook::flag::register(sig, Arc::clone(&stop));
    }
    stop
}

/// A spinner with the live status line (hidden for `--json`).
pub(crate) fn status_bar(json: bool) -> ProgressBar {
    let bar = ProgressBar::new_spinner().with_style(
        ProgressStyle::with_template("{spinner} {elapsed} {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_spinner()),
    );
    if json {
        bar.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    bar
}

/// Runs the pipeline and prints its report.
pub fn run(args: &RunArgs) -> Result<(), CliError> {
    if args.bridge.is_some() {
        return crate::bridge::run(args);
    }
    let p = prepare(args, "run")?;
    let (dir, mode) = (&p.dir, if args.lockstep { "lockstep" } else { "rt" });
    let stop = stop_flag();
    let t0 = Instant::now();
    let mut sup = Supervisor::start(p.spec.clone()).map_err(|e| CliError::Run(e.to_string()))?;
    let mut others = p
        .others
        .iter()
        .map(|s| Supervisor::start(s.clone()).map_err(|e| CliError::Run(e.to_string())))
        .collect::<Result<Vec<_>, _>>()?;
    let bar = status_bar(args.json);
    let mut main_code = None;
    let mut died = Vec::new();
    while !stop.load(Ordering::Relaxed) {
        let events = sup.poll().map_err(|e| CliError::Run(e.to_string()))?;
        for e in events {
            match e {
                Event::MainExited { code } => main_code = Some(code),
                Event::Died { name, code } => died.push(format!("{name} ({code:?})")),
                _ => {}
            }
        }
        for o in &mut others {
            for e in o.poll().map_err(|e| CliError::Run(e.to_string()))? {
                if let Event::Died { name, code } = e {
                    died.push(format!("{name} ({code:?})"));
                }
            }
        }
        if main_code.is_some() {
            break;
        }
        bar.set_message(status_line(&sup));
        bar.tick();
        std::thread::sleep(Duration::from_millis(50));
    }
    bar.finish_and_clear();
    let other_restarts: u32 = others
        .iter_mut()
        .map(|o| {
            o.stop_all();
            o.procs.iter().map(|p| p.restarts).sum::<u32>()
        })
        .sum();
    drop(others);
    let Collected {
        records,
        totals,
        summary,
        restarts,
        ..
    } = collect(&p, sup, main_code, t0)?;
    let restarts = restarts + other_restarts;
    let scenario = &p.scenario;
    if !args.no_gif
        && let Some(r) = records.first()
    {
        let gif = dir.join("run.gif");
        render::gif_from_record(&gif, scenario, &p.config, &p.tasks, r, 2)?;
    }
    if let Some(path) = &args.record {
        let full = crate::record::pipeline::write(path, &p, &records, args)?;
        eprintln!(
            "{}: {} episodes, {full} with plans and forecasts",
            path.display(),
            records.len()
        );
    }
    if args.json {
        let out = JsonReport {
            scenario: scenario.file.name.clone(),
            seed: args.seed,
            lockstep: args.lockstep,
            summary,
            ticks: totals.ticks,
            missed_commands: totals.missed_commands,
            episodes: totals.episodes,
            restarts,
            model: p.model.display().to_string(),
            run_dir: dir.display().to_string(),
        };
        let text = serde_json::to_string_pretty(&out).map_err(|e| CliError::Run(e.to_string()))?;
        say!("{text}");
        return Ok(());
    }
    say!(
        "{} ({mode}): {} episodes, {} ticks in {:.1} s; success {:.0} %, collision {:.0} %, \
         timeout {:.0} %; missed commands {}, late {}, restarts {restarts}",
        scenario.file.name,
        totals.episodes,
        totals.ticks,
        t0.elapsed().as_secs_f64(),
        summary.success_pct,
        summary.collision_pct,
        summary.timeout_pct,
        totals.missed_commands,
        totals.late_commands,
    );
    if !died.is_empty() {
        say!("exits seen: {}", died.join(", "));
    }
    say!("model: {}", p.model.display());
    report::run(&report::ReportArgs {
        run_dir: dir.clone(),
        json: false,
    })?;
    if !args.no_gif {
        say!("animation: {}", dir.join("run.gif").display());
    }
    Ok(())
}

pub(crate) fn status_line(sup: &Supervisor) -> String {
    sup.procs
        .iter()
        .map(|p| {
            let s = match p.state {
                ProcState::Starting => "starting",
                ProcState::Running => "ok",
                ProcState::Restarting => "RESTART",
                ProcState::Exited => "exited",
            };
            let r = if p.restarts > 0 {
                format!("/r{}", p.restarts)
            } else {
                String::new()
            };
            format!("{} {s} t{}{r}", p.spec.name, p.tick)
        })
        .collect::<Vec<_>>()
        .join(" | ")
}
