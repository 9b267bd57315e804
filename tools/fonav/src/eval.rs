//! `fonav eval`: many seeded episodes in-process on every core, the Table I row, and a run
//! directory with per-run records and the summary.

use crate::error::CliError;
use fonav_harness::{AgentSpec, ConfigLayers, ControllerKind, PredictorKind};
use fonav_rt_config::Config;
use fonav_sim::metrics::{self, CollisionDetail, MetricParams, RobotMetrics, Summary};
use fonav_sim::{Episode, EpisodeRecord, Scenario, run_episode, run_seed};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use serde::Serialize;
use std::io::Write;
use std::path::{Path, PathBuf};

mod suite;
mod table;

/// Arguments of `fonav eval`.
#[derive(Debug, Clone, clap::Args)]
pub struct EvalArgs {
    /// Scenario: a built-in name (s1, s2, s3, s4, group-vs-individual, long-term) or a TOML file.
    #[arg(long, default_value = "s2", conflicts_with = "suite")]
    pub scenario: String,
    /// A suite instead of one scenario: a built-in one (warehouse-mixed, hospital-mixed; see
    /// `fonav suite list`) or a directory of scenario TOML files (`fonav suite generate`).
    /// Prints a table per family and in total; run r of every scenario uses the seed of run r
    /// of `fonav eval --scenario FILE`, so any episode replays alone.
    #[arg(long, value_name = "NAME|DIR")]
    pub suite: Option<String>,
    /// With --suite: draw the worst failures of each family as GIFs and a captioned contact
    /// sheet (`gallery/` in the run directory).
    #[arg(long, requires = "suite")]
    pub gallery: bool,
    /// With --gallery: failures drawn per family.
    #[arg(long, default_value_t = 2, requires = "gallery")]
    pub gallery_per_family: usize,
    /// Controller of every robot.
    #[arg(long, value_enum, default_value = "rpp")]
    pub controller: ControllerKind,
    /// Motion predictor.
    #[arg(long, value_enum, default_value = "none")]
    pub predictor: PredictorKind,
    /// ONNX model of a learned predictor (default: the shipped `<map>-<loss>.onnx`).
    #[arg(long, value_name = "FILE")]
    pub model: Option<PathBuf>,
    /// Number of episodes (with --suite: per scenario; default 100, with --suite 1).
    #[arg(long)]
    pub runs: Option<u32>,
    /// Seed of the whole evaluation; run r uses a seed derived from (seed, r).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Worker threads (default: one per core).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Where run directories go.
    #[arg(long, default_value = "runs")]
    pub out: PathBuf,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Also write every episode as an MCAP file that Foxglove opens as it is,
    /// `DIR/<scenario>-run<N>.mcap`: `/map`, `/scene` (robots, people, plans, the forecast
    /// ellipses the controllers saw), `/robot_<i>/cmd` (README). Log time is simulated time,
    /// so the same seed gives the same bytes.
    #[arg(long, value_name = "DIR", conflicts_with = "suite")]
    pub record: Option<PathBuf>,
    /// With --record: add the wall-clock timing topics `/latency/predict` and
    /// `/latency/robot_<i>` (ms per tick; files then differ from run to run).
    #[arg(long, requires = "record")]
    pub record_latency: bool,
    #[command(flatten)]
    /// Configuration.
    pub config: ConfigLayers,
}

/// The `--json` output: the summary keys plus what was run.
#[derive(Debug, Serialize)]
struct JsonReport<'a> {
    scenario: &'a str,
    controller: &'a str,
    /// `mpc.solver` of the MPC controllers (`null` for RPP and DWA).
    solver: Option<&'static str>,
    predictor: &'a str,
    seed: u64,
    #[serde(flatten)]
    summary: Summary,
    /// Predictor CPU time per person on the episode's thread, 99th percentile, ms (absent
    /// without a predictor). A cost unaffected by the other episodes; the 3 ms latency budget
    /// is checked by `predictor-latency` and `fonav report`.
    predict_cpu_per_person_p99_ms: Option<f64>,
    run_dir: String,
}

/// Runs the evaluation and prints its report.
pub fn run(args: &EvalArgs) -> Result<(), CliError> {
    let runs = args
        .runs
        .unwrap_or(if args.suite.is_some() { 1 } else { 100 });
    if runs == 0 {
        return Err(CliError::Usage("--runs must be at least 1".into()));
    }
    if let Some(suite) = &args.suite {
        return suite::run(args, runs, suite);
    }
    let scenario = Scenario::load(&args.scenario)?;
    let config = crate::config::build(&args.config, Some(&scenario))?;
    let pool = worker_pool(args.threads)?;
    let bar = ProgressBar::new(u64::from(runs)).with_style(
        ProgressStyle::with_template("{prefix} [{bar:30}] {pos}/{len} runs, {elapsed} (eta {eta})")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    bar.set_prefix(format!(
        "eval {} {}/{}",
        scenario.file.name,
        args.controller.name(),
        args.predictor.name()
    ));
    if args.predictor.is_learned() && config.predictor.intra_threads > 1 {
        tracing::warn!(
            "predictor.intra_threads = {}: predict_cpu_per_person_p99_ms counts only the \
             episode thread's share of each inference",
            config.predictor.intra_threads
        );
    }
    let mut spec = AgentSpec::new(args.controller, args.predictor);
    spec.model = args.model.clone();
    let agents = |seed| spec.build(&scenario, &config, seed);
    // A bad model fails here, once, before any worker starts.
    drop(agents(0)?);
    let episodes: Vec<Episode> = pool.install(|| {
        (0..runs)
            .into_par_iter()
            .map(|r| {
                let seed = run_seed(args.seed, r);
                let mut agents = agents(seed)?;
                let Some(dir) = &args.record else {
                    let ep = run_episode(&scenario, &config, r, seed, &mut agents, None);
                    bar.inc(1);
                    return Ok(ep);
                };
                let mut seen = Vec::new();
                let ep = {
                    let mut watch = crate::record::watch(&mut seen);
                    run_episode(&scenario, &config, r, seed, &mut agents, Some(&mut watch))
                };
                let view = crate::record::EpisodeView {
                    scenario: &scenario,
                    config: &config,
                    tasks: &ep.tasks,
                    record: &ep.record,
                    seen: Some(&seen),
                    timing: args.record_latency.then_some(&ep.timing),
                };
                let path = dir.join(format!("{}-run{r}.mcap", scenario.file.name));
                crate::record::write_file(&path, &[view])?;
                bar.inc(1);
                Ok(ep)
            })
            .collect::<Result<_, CliError>>()
    })?;
    bar.finish_and_clear();

    let clearance_map = scenario.map.geometry.inflated(config.robot.radius_m.get());
    let params = MetricParams::from_config(&config);
    let per_run: Vec<Vec<RobotMetrics>> = episodes
        .iter()
        .map(|e| metrics::episode_metrics(&e.record, &e.tasks, &clearance_map, &params))
        .collect();
    let details: Vec<_> = episodes
        .iter()
        .map(|e| metrics::collision_detail(&e.record, &params))
        .collect();
    let (records, timings): (Vec<_>, Vec<_>) =
        episodes.into_iter().map(|e| (e.record, e.timing)).unzip();
    let summary = metrics::summarise(
        &records,
        &per_run,
        &details,
        &timings,
        config.eval.warmup_ticks,
    );

    let dir = run_dir(args, &scenario.file.name, &format!("n{runs}"));
    write_run_dir(
        &dir, &config, &records, &timings, &per_run, &details, &summary,
    )?;

    if args.json {
        let report = JsonReport {
            scenario: &scenario.file.name,
            controller: args.controller.name(),
            solver: solver_name(args.controller, &config),
            predictor: args.predictor.name(),
            seed: args.seed,
            summary: rounded_for_json(&summary),
            predict_cpu_per_person_p99_ms: summary
                .predict_per_person_p99_s
                .map(|s| (s * 1e5).round() / 1e2),
            run_dir: dir.display().to_string(),
        };
        let text =
            serde_json::to_string_pretty(&report).map_err(|e| CliError::Run(e.to_string()))?;
        say!("{text}");
    } else {
        let solver = solver_name(args.controller, &config);
        table::print_table(&scenario.file.name, args, &summary, &dir, solver);
    }
    table::warn_deadline(&summary);
    Ok(())
}

/// The `mpc.solver` that `controller` runs, if it runs fonav's MPC.
pub(crate) fn solver_name(controller: ControllerKind, config: &Config) -> Option<&'static str> {
    matches!(controller, ControllerKind::Mpc | ControllerKind::TebMpc)
        .then(|| config.mpc.solver.name())
}

/// A pool of `threads` workers (default: one per core).
fn worker_pool(threads: Option<usize>) -> Result<rayon::ThreadPool, CliError> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .map_err(|e| CliError::Run(format!("cannot start worker threads: {e}")))
}

/// Solve times are wall-clock: the JSON carries them at 1 ms, the paper's resolution, so that
/// repeated runs print identical output; `timing.json` in the run directory has them in full.
fn rounded_for_json(s: &Summary) -> Summary {
    let ms = |v: Option<f64>| v.map(|x| (x * 1e3).round() / 1e3);
    Summary {
        solve_mean_s: ms(s.solve_mean_s),
        solve_p99_s: ms(s.solve_p99_s),
        solve_max_s: ms(s.solve_max_s),
        // Reported in ms beside the summary.
        predict_per_person_p99_s: None,
        ..s.clone()
    }
}

/// `<out>/<subject>-<controller>-<predictor>[-<preset>]-seed<S>-<tail>`: a preset named on the
/// command line goes into the name, so comparisons do not overwrite each other.
fn run_dir(args: &EvalArgs, subject: &str, tail: &str) -> PathBuf {
    let preset = args
        .config
        .preset
        .as_deref()
        .map_or(String::new(), |p| format!("-{p}"));
    args.out.join(format!(
        "{subject}-{}-{}{preset}-seed{}-{tail}",
        args.controller.name(),
        args.predictor.name(),
        args.seed
    ))
}

/// One line of `records.jsonl`: the record with its metrics and collision detail, and in a
/// suite its scenario and family.
#[derive(Serialize)]
struct RecordLine<'a> {
    #[serde(skip_serializing_if = "Option::is_none")]
    scenario: Option<&'a str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    family: Option<&'a str>,
    #[serde(flatten)]
    record: &'a EpisodeRecord,
    metrics: &'a [RobotMetrics],
    #[serde(skip_serializing_if = "Option::is_none")]
    collision_detail: Option<&'a CollisionDetail>,
}

/// Creates `dir` and returns a writer of whole files in it.
fn files_in(dir: &Path) -> Result<impl Fn(&str, &[u8]) -> Result<(), CliError> + '_, CliError> {
    std::fs::create_dir_all(dir).map_err(CliError::io(format!("creating {}", dir.display())))?;
    Ok(move |name: &str, bytes: &[u8]| {
        let path = dir.join(name);
        std::fs::write(&path, bytes).map_err(CliError::io(format!("writing {}", path.display())))
    })
}

/// The text of `records.jsonl`, one line each.
fn jsonl<'a>(lines: impl Iterator<Item = RecordLine<'a>>) -> Result<Vec<u8>, CliError> {
    let mut out = Vec::new();
    for line in lines {
        serde_json::to_writer(&mut out, &line).map_err(|e| CliError::Run(e.to_string()))?;
        out.write_all(b"\n")
            .map_err(CliError::io("buffering records"))?;
    }
    Ok(out)
}

fn write_run_dir(
    dir: &Path,
    config: &fonav_rt_config::Config,
    records: &[EpisodeRecord],
    timings: &[fonav_sim::EpisodeTiming],
    per_run: &[Vec<RobotMetrics>],
    details: &[Option<CollisionDetail>],
    summary: &Summary,
) -> Result<(), CliError> {
    let write = files_in(dir)?;
    let json = |v: &dyn erased::Json| v.to_json();
    write("config.toml", config.to_toml().as_bytes())?;
    let lines = records
        .iter()
        .zip(per_run)
        .zip(details)
        .map(|((record, metrics), d)| RecordLine {
            scenario: None,
            family: None,
            record,
            metrics,
            collision_detail: d.as_ref(),
        });
    write("records.jsonl", &jsonl(lines)?)?;
    write("summary.json", json(summary).as_bytes())?;
    write("timing.json", json(&timings).as_bytes())?;
    Ok(())
}

mod erased {
    /// Pretty JSON of anything serialisable (serialising plain data cannot fail).
    pub trait Json {
        fn to_json(&self) -> String;
    }
    impl<T: serde::Serialize> Json for T {
        fn to_json(&self) -> String {
            serde_json::to_string_pretty(self).unwrap_or_default()
        }
    }
}
