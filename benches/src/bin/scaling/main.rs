//! How a tick's cost grows with people and robots: the real-time pipeline (`fonav run`: the
//! supervisor, world, predictor, grouper and one MPC per robot as processes over iceoryx2) and
//! in-process lockstep episodes (`fonav eval`'s code: `AgentSpec` + `run_episode`) on load
//! scenarios from `fonav_sim::suite::scaling`, swept along people (at `--people-axis-robots`
//! robots) and robots (at `--robots-axis-people` people), plus `--extra` points.
//!
//! `cargo build --release -p fonav && cargo run --release -p fonav-benches --bin scaling --
//! [--duration 20] [--seed 1] [--eval-runs 2]`
//!
//! Writes `<out>/scaling.md`, `<out>/scaling.json`, `<out>/scaling.png`, the scenarios under
//! `<out>/scenarios/` and each point's run directory under `<out>/runs/`.

mod eval;
mod pipeline;

use clap::Parser;
use fonav_benches::scaling::{Report, plot};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;

type BoxResult<T> = Result<T, fonav_benches::Error>;

#[derive(Debug, Parser)]
#[command(about = "tracks → command and CPU per tick against people and robots")]
struct Args {
    /// People of the people axis.
    #[arg(long, value_delimiter = ',', default_value = "1,2,4,8,16")]
    people: Vec<usize>,
    /// Robots of the people axis.
    #[arg(long, default_value_t = 1)]
    people_axis_robots: usize,
    /// Robots of the robots axis.
    #[arg(long, value_delimiter = ',', default_value = "1,2,4,6")]
    robots: Vec<usize>,
    /// People of the robots axis.
    #[arg(long, default_value_t = 4)]
    robots_axis_people: usize,
    /// Further points as PEOPLExROBOTS (the done-when point is 8x3).
    #[arg(long, value_delimiter = ',', default_value = "8x3")]
    extra: Vec<String>,
    /// Real-time seconds per pipeline point.
    #[arg(long, default_value_t = 20.0)]
    duration: f64,
    /// Seconds after a pipeline point's launch before its CPU is counted (start-up: ONNX
    /// Runtime's session, the MPC's first solvers, the world waiting for everyone).
    #[arg(long, default_value_t = 5.0)]
    warmup: f64,
    /// Seed of the scenarios, the pipeline's runs and the episodes.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// In-process episodes per point (0: none).
    #[arg(long, default_value_t = 2)]
    eval_runs: u32,
    /// Skip the real-time pipeline (in-process episodes only).
    #[arg(long)]
    no_pipeline: bool,
    /// The built-in map of the scenarios.
    #[arg(long, default_value = "warehouse")]
    map: String,
    /// Configuration overrides for both, e.g. `--set predictor.intra_threads=1`; repeatable.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
    /// The ONNX model of both modes (default: the shipped model `[predictor]` picks).
    #[arg(long, value_name = "FILE")]
    model: Option<PathBuf>,
    /// `fonav run --rt-priority` (0: the normal scheduler; default: fonav run's).
    #[arg(long)]
    rt_priority: Option<u8>,
    /// The fonav binary (default: `fonav` beside this one; `cargo build --release -p fonav`).
    #[arg(long)]
    fonav: Option<PathBuf>,
    /// Output directory.
    #[arg(long, default_value = "runs/bench-scaling")]
    out: PathBuf,
}

/// A (people, robots) point.
type Point = (usize, usize);

fn parse_point(s: &str) -> BoxResult<Point> {
    let (p, r) = s
        .split_once(['x', 'X', '×'])
        .ok_or_else(|| format!("--extra `{s}`: expected PEOPLExROBOTS, e.g. 8x3"))?;
    let n = |v: &str| {
        v.trim()
            .parse::<usize>()
            .map_err(|_| format!("--extra `{s}`: `{v}` is not a whole number"))
    };
    Ok((n(p)?, n(r)?))
}

/// Every point once, people-axis first, then the robots axis, then the extras.
fn points(a: &Args) -> BoxResult<Vec<Point>> {
    let mut out: Vec<Point> = Vec::new();
    let axes = a.people.iter().map(|&p| (p, a.people_axis_robots));
    let robots = a.robots.iter().map(|&r| (a.robots_axis_people, r));
    let extra = a
        .extra
        .iter()
        .filter(|s| !s.trim().is_empty())
        .map(|s| parse_point(s))
        .collect::<BoxResult<Vec<_>>>()?;
    for pt in axes.chain(robots).chain(extra) {
        if pt.1 == 0 || pt.0 > fonav_shared_types::wire::MAX_PEOPLE || pt.1 > 8 {
            return Err(format!(
                "point {}x{}: people must be 0..={} and robots 1..=8 (the wire's limits)",
                pt.0,
                pt.1,
                fonav_shared_types::wire::MAX_PEOPLE
            )
            .into());
        }
        if !out.contains(&pt) {
            out.push(pt);
        }
    }
    Ok(out)
}

/// `lscpu`'s model name, core count and the SIMD flags that decide inference speed.
fn cpu_description() -> String {
    let info = std::fs::read_to_string("/proc/cpuinfo").unwrap_or_default();
    let field = |key: &str| {
        info.lines()
            .find(|l| l.starts_with(key))
            .and_then(|l| l.split_once(':'))
            .map(|(_, v)| v.trim().to_string())
    };
    let model = field("model name").unwrap_or_else(|| "unknown CPU".into());
    let family = field("cpu family").unwrap_or_default();
    let number = field("model\t").unwrap_or_default();
    let flags = field("flags").unwrap_or_default();
    let has: Vec<&str> = ["avx2", "fma", "avx512f", "avx512_vnni", "avx_vnni"]
        .into_iter()
        .filter(|f| flags.split(' ').any(|x| x == *f))
        .collect();
    let cores = std::thread::available_parallelism().map_or(0, |n| n.get());
    format!(
        "{model} (family {family} model {number}), {cores} cores, {}",
        has.join(" ")
    )
}

fn main() {
    if let Err(e) = run(&Args::parse()) {
        eprintln!("scaling: {e}");
        std::process::exit(1);
    }
}

fn run(a: &Args) -> BoxResult<()> {
    let finite = a.duration.is_finite() && a.warmup.is_finite() && a.warmup >= 0.0;
    if !finite || a.duration <= a.warmup + 2.0 {
        return Err("--duration must exceed --warmup (>= 0) by more than 2 s".into());
    }
    let points = points(a)?;
    std::fs::create_dir_all(a.out.join("scenarios"))?;
    let config = fonav_harness::ConfigLayers::with_sets(&a.sets).build(None)?;
    let mut report = Report {
        cpu: cpu_description(),
        seed: a.seed,
        duration_s: a.duration,
        warmup_s: a.warmup,
        rt_priority: a
            .rt_priority
            .unwrap_or(fonav_supervisor::DEFAULT_RT_PRIORITY),
        budget_ms: config.deadlines.tracks_to_command_s.get() * 1e3,
        people_axis_robots: a.people_axis_robots,
        robots_axis_people: a.robots_axis_people,
        pipeline: Vec::new(),
        eval: Vec::new(),
    };
    let fonav = match &a.fonav {
        Some(p) => p.clone(),
        None => std::env::current_exe()?.with_file_name("fonav"),
    };
    if !a.no_pipeline && !fonav.is_file() {
        return Err(format!(
            "{} not found: build it with `cargo build --release -p fonav` or pass --fonav",
            fonav.display()
        )
        .into());
    }
    let stages = points.len() as u64 * (u64::from(!a.no_pipeline) + u64::from(a.eval_runs > 0));
    let bar = ProgressBar::new(stages).with_style(
        ProgressStyle::with_template("[{bar:30}] {pos}/{len} {elapsed} (eta {eta}) {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    println!("scaling on {}", report.cpu);
    for &(people, robots) in &points {
        let file = fonav_sim::suite::scaling(&a.map, people, robots, a.seed)?;
        let scenario = fonav_sim::Scenario::from_file(&file.name.clone(), file)?;
        let path = a
            .out
            .join("scenarios")
            .join(format!("{}.toml", scenario.file.name));
        std::fs::write(&path, scenario.to_toml())?;
        if !a.no_pipeline {
            bar.set_message(format!(
                "{people} people × {robots} robots: real time, {} s",
                a.duration
            ));
            let p = pipeline::measure(a, &fonav, &path, people, robots)?;
            say(
                &bar,
                format!(
                    "{people:>2} people × {robots} robots, real time: tracks → command p50 {:.1} / \
                 p99 {:.1} ms, CPU {:.1} ms/tick, {} ticks, {} missed",
                    p.t2c_p50_ms, p.t2c_p99_ms, p.cpu_ms_per_tick, p.ticks, p.missed_commands
                ),
            );
            report.pipeline.push(p);
            bar.inc(1);
        }
        if a.eval_runs > 0 {
            bar.set_message(format!(
                "{people} people × {robots} robots: {} in-process episodes",
                a.eval_runs
            ));
            let e = eval::measure(a, &scenario, people, robots)?;
            say(
                &bar,
                format!(
                    "{people:>2} people × {robots} robots, in-process: CPU {:.0} ms/episode \
                 ({:.1} ticks), {:.2} ms/tick",
                    e.cpu_ms_per_episode, e.ticks_per_episode, e.cpu_ms_per_tick
                ),
            );
            report.eval.push(e);
            bar.inc(1);
        }
        // Written after every point, so an interrupted sweep keeps what it measured.
        write(a, &report)?;
    }
    bar.finish_and_clear();
    print!("{}", report.markdown());
    println!(
        "{0}/scaling.md, {0}/scaling.json, {0}/scaling.png",
        a.out.display()
    );
    Ok(())
}

/// A line above the progress bar, or on stdout where the bar is hidden (not a terminal).
fn say(bar: &ProgressBar, line: String) {
    if bar.is_hidden() {
        println!("{line}");
    } else {
        bar.println(line);
    }
}

fn write(a: &Args, r: &Report) -> BoxResult<()> {
    std::fs::write(a.out.join("scaling.md"), r.markdown())?;
    std::fs::write(a.out.join("scaling.json"), serde_json::to_string_pretty(r)?)?;
    plot::draw(&a.out.join("scaling.png"), r)?;
    Ok(())
}
