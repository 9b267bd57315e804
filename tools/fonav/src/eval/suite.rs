//! `fonav eval --suite`: every scenario of a suite (`--runs` each) on every core, one summary
//! per family and in total, and the worst failures of each family drawn (`--gallery`).

use super::{EvalArgs, RecordLine, files_in, jsonl, rounded_for_json, run_dir};
use crate::error::CliError;
use crate::gallery::{self, Failure};
use fonav_harness::{AgentSpec, preset_name};
use fonav_rt_config::Config;
use fonav_sim::metrics::{
    self, CollisionDetail, CollisionKind, MetricParams, RobotMetrics, Summary,
};
use fonav_sim::{EndReason, EpisodeRecord, EpisodeTiming, Scenario, run_episode, run_seed};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use serde::Serialize;
use std::collections::BTreeMap;
use std::ops::Range;
use std::path::Path;

/// One finished episode of the suite with its metrics.
struct Outcome {
    scenario: usize,
    record: EpisodeRecord,
    timing: EpisodeTiming,
    metrics: Vec<RobotMetrics>,
    detail: Option<CollisionDetail>,
}

/// The suite's episodes as the columns `metrics::summarise` takes, sorted by family so that
/// each family is one contiguous range (summarised without copying a record).
struct Results {
    scenario: Vec<usize>,
    records: Vec<EpisodeRecord>,
    timings: Vec<EpisodeTiming>,
    metrics: Vec<Vec<RobotMetrics>>,
    details: Vec<Option<CollisionDetail>>,
    /// Each family with its range of episodes, in name order.
    families: Vec<(String, Range<usize>)>,
}

impl Results {
    fn new(scenarios: &[Scenario], mut outcomes: Vec<Outcome>) -> Self {
        let family = |o: &Outcome| crate::suite::family(&scenarios[o.scenario]);
        outcomes.sort_by(|a, b| family(a).cmp(family(b)));
        let mut families: Vec<(String, Range<usize>)> = Vec::new();
        for (i, o) in outcomes.iter().enumerate() {
            match families.last_mut() {
                Some((f, range)) if f == family(o) => range.end = i + 1,
                _ => families.push((family(o).to_string(), i..i + 1)),
            }
        }
        let mut r = Self {
            scenario: Vec::new(),
            records: Vec::new(),
            timings: Vec::new(),
            metrics: Vec::new(),
            details: Vec::new(),
            families,
        };
        for o in outcomes {
            r.scenario.push(o.scenario);
            r.records.push(o.record);
            r.timings.push(o.timing);
            r.metrics.push(o.metrics);
            r.details.push(o.detail);
        }
        r
    }

    fn summary(&self, range: Range<usize>, warmup_ticks: usize) -> Summary {
        metrics::summarise(
            &self.records[range.clone()],
            &self.metrics[range.clone()],
            &self.details[range.clone()],
            &self.timings[range],
            warmup_ticks,
        )
    }

    /// Seconds episode `i`'s robots stood frozen, together.
    fn frozen_s(&self, i: usize) -> f64 {
        self.metrics[i].iter().map(|m| m.freezing_s).sum()
    }
}

/// The `--json` output: the total summary's keys, then the same keys per family.
#[derive(Serialize)]
struct SuiteReport<'a> {
    suite: &'a str,
    controller: &'a str,
    /// `mpc.solver` of the MPC controllers (`null` for RPP and DWA).
    solver: Option<&'static str>,
    predictor: &'a str,
    seed: u64,
    scenarios: usize,
    runs_per_scenario: u32,
    #[serde(flatten)]
    total: Summary,
    per_family: BTreeMap<String, Summary>,
    run_dir: String,
}

/// Runs the suite and prints its report.
pub(super) fn run(args: &EvalArgs, runs: u32, suite_name: &str) -> Result<(), CliError> {
    let scenarios = crate::suite::load(suite_name)?;
    // Configurations depend on a scenario only through its preset: build each once.
    let mut configs: BTreeMap<String, Config> = BTreeMap::new();
    for s in &scenarios {
        let name = preset_name(args.config.preset.as_deref(), Some(s)).to_string();
        if let std::collections::btree_map::Entry::Vacant(e) = configs.entry(name) {
            e.insert(crate::config::build(&args.config, Some(s))?);
        }
    }
    let config_of = |s: &Scenario| &configs[preset_name(args.config.preset.as_deref(), Some(s))];
    let mut spec = AgentSpec::new(args.controller, args.predictor);
    spec.model = args.model.clone();
    // A bad model fails here, once per map, before any worker starts.
    let mut maps_checked: Vec<&str> = Vec::new();
    for s in &scenarios {
        if !maps_checked.contains(&s.file.map.as_str()) {
            drop(spec.build(s, config_of(s), 0)?);
            maps_checked.push(&s.file.map);
        }
    }
    let jobs: Vec<(usize, u32)> = (0..scenarios.len())
        .flat_map(|i| (0..runs).map(move |r| (i, r)))
        .collect();
    let pool = super::worker_pool(args.threads)?;
    let bar = ProgressBar::new(jobs.len() as u64).with_style(
        ProgressStyle::with_template(
            "{prefix} [{bar:30}] {pos}/{len} episodes, {elapsed} (eta {eta})",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    bar.set_prefix(format!(
        "suite {suite_name} {}/{}",
        args.controller.name(),
        args.predictor.name()
    ));
    let outcomes: Vec<Outcome> = pool.install(|| {
        jobs.par_iter()
            .map(|&(i, r)| {
                let (scenario, config) = (&scenarios[i], config_of(&scenarios[i]));
                // Run r of every scenario has the seed of run r of `fonav eval --scenario FILE`,
                // so a suite failure replays alone from its file.
                let seed = run_seed(args.seed, r);
                let mut agents = spec.build(scenario, config, seed)?;
                let episode = run_episode(scenario, config, r, seed, &mut agents, None);
                let params = MetricParams::from_config(config);
                let clearance = scenario.map.geometry.inflated(config.robot.radius_m.get());
                let metrics =
                    metrics::episode_metrics(&episode.record, &episode.tasks, &clearance, &params);
                let detail = metrics::collision_detail(&episode.record, &params);
                bar.inc(1);
                Ok(Outcome {
                    scenario: i,
                    record: episode.record,
                    timing: episode.timing,
                    metrics,
                    detail,
                })
            })
            .collect::<Result<_, fonav_harness::Error>>()
    })?;
    bar.finish_and_clear();

    let results = Results::new(&scenarios, outcomes);
    // No preset sets eval.warmup_ticks, so every configuration of the suite has the same.
    let warmup = configs
        .values()
        .map(|c| c.eval.warmup_ticks)
        .max()
        .unwrap_or(0);
    let total = results.summary(0..results.records.len(), warmup);
    let per_family: BTreeMap<String, Summary> = results
        .families
        .iter()
        .map(|(f, range)| (f.clone(), results.summary(range.clone(), warmup)))
        .collect();

    let suite_label = Path::new(suite_name)
        .file_name()
        .map_or(suite_name.to_string(), |n| n.to_string_lossy().into_owned());
    let dir = run_dir(args, &format!("suite-{suite_label}"), &format!("r{runs}"));
    write_run_dir(&dir, &scenarios, &configs, &results, &total, &per_family)?;
    if args.gallery {
        let shown: Vec<Failure<'_>> = worst_failures(&scenarios, &results, args.gallery_per_family)
            .into_iter()
            .map(|(i, caption)| {
                let (s, record) = (&scenarios[results.scenario[i]], &results.records[i]);
                Failure {
                    scenario: s,
                    config: config_of(s),
                    spec: &spec,
                    run: record.run,
                    seed: record.seed,
                    slug: format!("{}-run{}", s.file.name, record.run),
                    caption,
                }
            })
            .collect();
        let files = gallery::write_gallery(&dir.join("gallery"), &shown)?;
        if let Some(sheet) = files.last() {
            eprintln!(
                "gallery: {} failures drawn, contact sheet {}",
                shown.len(),
                sheet.display()
            );
        }
    }

    if args.json {
        let report = SuiteReport {
            suite: suite_name,
            controller: args.controller.name(),
            solver: configs
                .values()
                .find_map(|c| super::solver_name(args.controller, c)),
            predictor: args.predictor.name(),
            seed: args.seed,
            scenarios: scenarios.len(),
            runs_per_scenario: runs,
            total: rounded_for_json(&total),
            per_family: per_family
                .iter()
                .map(|(k, v)| (k.clone(), rounded_for_json(v)))
                .collect(),
            run_dir: dir.display().to_string(),
        };
        let text =
            serde_json::to_string_pretty(&report).map_err(|e| CliError::Run(e.to_string()))?;
        say!("{text}");
    } else {
        super::table::print_families(suite_name, args, &per_family, &total, &dir);
    }
    super::table::warn_deadline(&total);
    Ok(())
}

/// Up to `per_family` failed episodes (by index) of each family with their captions, worst
/// first: collisions the robot caused (fastest first), then passive collisions, then
/// time-outs (longest frozen first).
fn worst_failures(
    scenarios: &[Scenario],
    results: &Results,
    per_family: usize,
) -> Vec<(usize, String)> {
    let rank = |i: usize| -> (u8, f64) {
        match (&results.records[i].end, &results.details[i]) {
            (EndReason::Collision, Some(d)) if d.at_fault => (0, -d.robot_speed_m_s),
            (EndReason::Collision, d) => (1, -d.as_ref().map_or(0.0, |d| d.robot_speed_m_s)),
            _ => (2, -results.frozen_s(i)),
        }
    };
    let mut out = Vec::new();
    for (_, range) in &results.families {
        let mut failed: Vec<usize> = range
            .clone()
            .filter(|&i| results.records[i].end != EndReason::Success)
            .collect();
        failed.sort_by(|&a, &b| {
            let (ra, rb) = (rank(a), rank(b));
            ra.0.cmp(&rb.0).then(ra.1.total_cmp(&rb.1))
        });
        out.extend(failed.into_iter().take(per_family).map(|i| {
            let s = &scenarios[results.scenario[i]];
            (i, caption(s, results, i))
        }));
    }
    out
}

/// Two short lines on what went wrong (the contact sheet's cells are ~40 characters wide).
fn caption(s: &Scenario, results: &Results, i: usize) -> String {
    let head = format!("{} run {}", s.file.name, results.records[i].run);
    let Some(d) = &results.details[i] else {
        return format!("{head}\ntimeout, frozen {:.0} s", results.frozen_s(i));
    };
    let blame = if d.at_fault { "AT FAULT" } else { "passive" };
    let other = match d.kind {
        CollisionKind::RobotPerson => "person",
        CollisionKind::RobotRobot => "robot",
        CollisionKind::RobotStatic => {
            return format!(
                "{head}\n{blame}: robot {:.2} m/s into a wall",
                d.robot_speed_m_s
            );
        }
    };
    format!(
        "{head}\n{blame}: robot {:.2} / {other} {:.2} m/s",
        d.robot_speed_m_s,
        d.other_speed_m_s.unwrap_or(0.0)
    )
}

fn write_run_dir(
    dir: &Path,
    scenarios: &[Scenario],
    configs: &BTreeMap<String, Config>,
    results: &Results,
    total: &Summary,
    per_family: &BTreeMap<String, Summary>,
) -> Result<(), CliError> {
    let write = files_in(dir)?;
    for (preset, config) in configs {
        write(
            &format!("config-{preset}.toml"),
            config.to_toml().as_bytes(),
        )?;
    }
    crate::suite::write_scenarios(&dir.join("scenarios"), scenarios)?;
    let lines = (0..results.records.len()).map(|i| {
        let s = &scenarios[results.scenario[i]];
        RecordLine {
            scenario: Some(&s.file.name),
            family: Some(crate::suite::family(s)),
            record: &results.records[i],
            metrics: &results.metrics[i],
            collision_detail: results.details[i].as_ref(),
        }
    });
    write("records.jsonl", &jsonl(lines)?)?;
    #[derive(Serialize)]
    struct Summaries<'a> {
        total: &'a Summary,
        per_family: &'a BTreeMap<String, Summary>,
    }
    let text = serde_json::to_string_pretty(&Summaries { total, per_family })
        .map_err(|e| CliError::Run(e.to_string()))?;
    write("summary.json", text.as_bytes())
}
