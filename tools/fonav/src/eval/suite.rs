//! `fonav eval --suite`: every scenario of a suite (`--runs` each) on every core, one summary
//! per family and in total, and the worst failures of each family drawn (`--gallery`).

use super::{EvalArgs, rounded_for_json};
use crate::error::CliError;
use crate::gallery::{self, Failure};
use fonav_harness::{AgentSpec, preset_name};
use fonav_rt_config::Config;
use fonav_sim::metrics::{
    self, CollisionDetail, CollisionKind, MetricParams, RobotMetrics, Summary,
};
use fonav_sim::{EndReason, Episode, EpisodeTiming, Scenario, run_episode, run_seed};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use serde::Serialize;
use std::collections::BTreeMap;
use std::io::Write;
use std::path::Path;

/// One finished episode of the suite with its metrics.
struct Outcome {
    scenario: usize,
    episode: Episode,
    metrics: Vec<RobotMetrics>,
    detail: Option<CollisionDetail>,
}

/// The `--json` output: the total summary's keys, then the same keys per family.
#[derive(Serialize)]
struct SuiteReport<'a> {
    suite: &'a str,
    controller: &'a str,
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
                let metrics = (0..episode.tasks.len())
                    .map(|k| {
                        metrics::robot_metrics(
                            &episode.record,
                            k,
                            &episode.tasks[k],
                            &clearance,
                            &params,
                        )
                    })
                    .collect();
                let detail = metrics::collision_detail(&episode.record, &params);
                bar.inc(1);
                Ok(Outcome {
                    scenario: i,
                    episode,
                    metrics,
                    detail,
                })
            })
            .collect::<Result<_, fonav_harness::Error>>()
    })?;
    bar.finish_and_clear();

    let family = |o: &Outcome| crate::suite::family(&scenarios[o.scenario]).to_string();
    let total = summarise(&scenarios, &configs, args, outcomes.iter());
    let mut per_family: BTreeMap<String, Summary> = BTreeMap::new();
    let families: Vec<String> = {
        let mut f: Vec<String> = outcomes.iter().map(family).collect();
        f.sort();
        f.dedup();
        f
    };
    for f in &families {
        let of = outcomes.iter().filter(|o| &family(o) == f);
        per_family.insert(f.clone(), summarise(&scenarios, &configs, args, of));
    }

    let preset = args
        .config
        .preset
        .as_deref()
        .map_or(String::new(), |p| format!("-{p}"));
    let suite_label = Path::new(suite_name)
        .file_name()
        .map_or(suite_name.to_string(), |n| n.to_string_lossy().into_owned());
    let id = format!(
        "suite-{suite_label}-{}-{}{preset}-seed{}-r{}",
        args.controller.name(),
        args.predictor.name(),
        args.seed,
        runs
    );
    let dir = args.out.join(&id);
    write_run_dir(&dir, &scenarios, &configs, &outcomes, &total, &per_family)?;
    if args.gallery {
        let failures = worst_failures(&scenarios, &outcomes, args.gallery_per_family);
        let shown: Vec<Failure<'_>> = failures
            .iter()
            .map(|&(o, ref caption)| {
                let s = &scenarios[o.scenario];
                Failure {
                    scenario: s,
                    config: config_of(s),
                    spec: &spec,
                    run: o.episode.record.run,
                    seed: o.episode.record.seed,
                    slug: format!("{}-run{}", s.file.name, o.episode.record.run),
                    caption: caption.clone(),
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
    Ok(())
}

/// The summary of some of the suite's episodes. Robots per run differ between scenarios, so
/// each run's warm-up ticks are dropped here and `summarise` drops none.
fn summarise<'a>(
    scenarios: &[Scenario],
    configs: &BTreeMap<String, Config>,
    args: &EvalArgs,
    outcomes: impl Iterator<Item = &'a Outcome>,
) -> Summary {
    let (mut records, mut per_run, mut details, mut timings) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for o in outcomes {
        let s = &scenarios[o.scenario];
        let config = &configs[preset_name(args.config.preset.as_deref(), Some(s))];
        let warm = config.eval.warmup_ticks;
        let t = &o.episode.timing;
        records.push(o.episode.record.clone());
        per_run.push(o.metrics.clone());
        details.push(o.detail.clone());
        timings.push(EpisodeTiming {
            solve_s: t
                .solve_s
                .iter()
                .skip(warm * s.file.robots.len())
                .copied()
                .collect(),
            predict_s: t.predict_s.clone(),
            predict_per_person_s: t.predict_per_person_s.iter().skip(warm).copied().collect(),
        });
    }
    metrics::summarise(&records, &per_run, &details, &timings, 1, 0)
}

/// Up to `per_family` failures of each family, worst first: collisions the robot caused
/// (fastest first), then passive collisions, then time-outs (longest frozen first).
fn worst_failures<'a>(
    scenarios: &[Scenario],
    outcomes: &'a [Outcome],
    per_family: usize,
) -> Vec<(&'a Outcome, String)> {
    let rank = |o: &Outcome| -> (u8, f64) {
        match (&o.episode.record.end, &o.detail) {
            (EndReason::Collision, Some(d)) if d.at_fault => (0, -d.robot_speed_m_s),
            (EndReason::Collision, d) => (1, -d.as_ref().map_or(0.0, |d| d.robot_speed_m_s)),
            _ => (2, -o.metrics.iter().map(|m| m.freezing_s).sum::<f64>()),
        }
    };
    let mut failed: Vec<&Outcome> = outcomes
        .iter()
        .filter(|o| o.episode.record.end != EndReason::Success)
        .collect();
    failed.sort_by(|a, b| {
        let (fa, fb) = (
            crate::suite::family(&scenarios[a.scenario]),
            crate::suite::family(&scenarios[b.scenario]),
        );
        let (ra, rb) = (rank(a), rank(b));
        fa.cmp(fb).then(ra.0.cmp(&rb.0)).then(ra.1.total_cmp(&rb.1))
    });
    let mut out: Vec<(&Outcome, String)> = Vec::new();
    for o in failed {
        let s = &scenarios[o.scenario];
        let f = crate::suite::family(s);
        if out
            .iter()
            .filter(|(p, _)| crate::suite::family(&scenarios[p.scenario]) == f)
            .count()
            >= per_family
        {
            continue;
        }
        out.push((o, caption(s, o)));
    }
    out
}

/// Two short lines on what went wrong (the contact sheet's cells are ~40 characters wide).
fn caption(s: &Scenario, o: &Outcome) -> String {
    let head = format!("{} run {}", s.file.name, o.episode.record.run);
    let Some(d) = &o.detail else {
        let frozen: f64 = o.metrics.iter().map(|m| m.freezing_s).sum();
        return format!("{head}\ntimeout, frozen {frozen:.0} s");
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
    outcomes: &[Outcome],
    total: &Summary,
    per_family: &BTreeMap<String, Summary>,
) -> Result<(), CliError> {
    std::fs::create_dir_all(dir).map_err(CliError::io(format!("creating {}", dir.display())))?;
    let write = |name: &str, bytes: &[u8]| {
        let path = dir.join(name);
        std::fs::write(&path, bytes).map_err(CliError::io(format!("writing {}", path.display())))
    };
    for (preset, config) in configs {
        write(
            &format!("config-{preset}.toml"),
            config.to_toml().as_bytes(),
        )?;
    }
    crate::suite::write_scenarios(&dir.join("scenarios"), scenarios)?;
    let mut records = Vec::new();
    for o in outcomes {
        #[derive(Serialize)]
        struct Line<'a> {
            scenario: &'a str,
            family: &'a str,
            #[serde(flatten)]
            record: &'a fonav_sim::EpisodeRecord,
            metrics: &'a [RobotMetrics],
            collision_detail: &'a Option<CollisionDetail>,
        }
        let s = &scenarios[o.scenario];
        serde_json::to_writer(
            &mut records,
            &Line {
                scenario: &s.file.name,
                family: crate::suite::family(s),
                record: &o.episode.record,
                metrics: &o.metrics,
                collision_detail: &o.detail,
            },
        )
        .map_err(|e| CliError::Run(e.to_string()))?;
        records
            .write_all(b"\n")
            .map_err(CliError::io("buffering records"))?;
    }
    write("records.jsonl", &records)?;
    #[derive(Serialize)]
    struct Summaries<'a> {
        total: &'a Summary,
        per_family: &'a BTreeMap<String, Summary>,
    }
    let text = serde_json::to_string_pretty(&Summaries { total, per_family })
        .map_err(|e| CliError::Run(e.to_string()))?;
    write("summary.json", text.as_bytes())
}
