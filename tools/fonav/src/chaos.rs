//! `fonav chaos`: a fault-injection campaign on the real-time pipeline. It runs what
//! `fonav run` runs and SIGKILLs services on a seeded schedule; the supervisor restarts them.
//! The report gives the kills, each one's time to recovery (kill → the new instance's first
//! heartbeat, in an HdrHistogram), the MPCs' degraded ticks, the bases' timeout brakes,
//! collisions, missed commands, hangs and the iceoryx2 files left after the run.

mod inner;
mod outer;

use crate::error::CliError;
use crate::run::{self, Precision, RunArgs};
use fonav_harness::{ConfigLayers, PredictorKind};
use fonav_sim::metrics::Summary;
use hdrhistogram::Histogram;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `fonav chaos`.
#[derive(Debug, Clone, clap::Args)]
pub struct ChaosArgs {
    /// Scenario: a built-in name or a TOML file.
    #[arg(long, default_value = "long-term")]
    pub scenario: String,
    /// How long the campaign runs (e.g. `5m`, `90s`).
    #[arg(long, default_value = "5m", value_parser = run::parse_duration)]
    pub duration: f64,
    /// What to kill: `random` (predictor, grouper or any MPC), `all` (those, the world and the
    /// links), a comma list of names (`predictor`, `grouper`, `mpc` = every MPC, `mpc-1`, `world`;
    /// with --hosts `link` = every host's link, `link-2`: its host is cut off from the
    /// others for `--down`), or `supervisor` (the supervisor itself, run as a process; the
    /// campaign restarts it as systemd would, and every service dies and restarts with it).
    #[arg(long, default_value = "random")]
    pub kill: String,
    /// Kills per minute (`10/min`, `0.5/s`, or a plain number per minute).
    #[arg(long, default_value = "10/min", value_parser = parse_rate)]
    pub rate: f64,
    /// Keep each killed service down this long before the supervisor restarts it (an outage
    /// rather than a crash; e.g. `2s`; with `--kill supervisor`, systemd's `RestartSec=`).
    /// Recovery is then timed from the end of the outage.
    #[arg(long, default_value = "0s", value_parser = run::parse_seconds)]
    pub down: f64,
    /// Seed of the scenario's episodes and of the kill schedule.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// The learned predictor.
    #[arg(long, value_enum, default_value = "enll")]
    pub predictor: PredictorKind,
    /// ONNX model (default: the shipped one, see `--precision`).
    #[arg(long, value_name = "FILE")]
    pub model: Option<PathBuf>,
    /// Which shipped model runs when `--model` is not given.
    #[arg(long, value_enum, default_value = "auto")]
    pub precision: Precision,
    /// Where the run directory goes.
    #[arg(long, default_value = "runs")]
    pub out: PathBuf,
    /// Print one JSON object instead of the report.
    #[arg(long)]
    pub json: bool,
    /// Split the run into this many robot hosts joined by Zenoh links (as `fonav run --hosts`).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u16).range(1..=8))]
    pub hosts: u16,
    /// With --hosts: delay added to every message a host takes in (e.g. `50ms`).
    #[arg(long, value_parser = run::parse_millis)]
    pub link_delay: Option<f64>,
    /// With --hosts: share of the messages a host takes in that are lost (e.g. `5%`).
    #[arg(long, value_parser = run::parse_percent)]
    pub link_loss: Option<f64>,
    #[command(flatten)]
    /// Configuration.
    pub config: ConfigLayers,
}

/// `10/min`, `0.5/s` or a plain number of kills per minute → kills per minute.
fn parse_rate(s: &str) -> Result<f64, String> {
    let (num, per) = s.split_once('/').unwrap_or((s, "min"));
    let v: f64 = num
        .trim()
        .parse()
        .map_err(|_| format!("`{s}`: expected e.g. 10/min or 0.5/s"))?;
    let per_min = match per.trim() {
        "min" | "m" => v,
        "s" => v * 60.0,
        "h" => v / 60.0,
        _ => return Err(format!("`{s}`: the unit must be /s, /min or /h")),
    };
    if !(per_min.is_finite() && per_min > 0.0) {
        return Err(format!("`{s}`: must be > 0"));
    }
    Ok(per_min)
}

/// One kill of the campaign.
#[derive(Debug, Clone, Serialize)]
struct Kill {
    /// Seconds since the start.
    at_s: f64,
    /// The service killed.
    name: String,
    /// Kill (or the end of a `--down` outage) → first heartbeat of the new instance, seconds
    /// (`None`: not back by the end).
    recovery_s: Option<f64>,
}

/// The campaign's figures (`--json`, and `chaos.json` in the run directory).
#[derive(Debug, Serialize)]
struct ChaosReport {
    scenario: String,
    seed: u64,
    duration_s: f64,
    down_s: f64,
    kills: usize,
    recovered: usize,
    recovery_p50_s: f64,
    recovery_p99_s: f64,
    recovery_max_s: f64,
    degraded_ticks: u64,
    /// Other robots' plans stood in for (links cut or plans lost), over robot-ticks.
    fleet_stand_ins: u64,
    brake_events: u64,
    braked_ticks: u64,
    held_commands: u64,
    /// Robot-ticks without a fresh command (held or braked by the base's watchdog).
    no_fresh_command_ticks: u64,
    /// Robot-ticks whose base had nothing to apply: no fresh command, none held within the
    /// timeout, and no brake.
    missed_commands: u64,
    collisions: usize,
    /// Collisions the robot caused (it closed in faster than `eval.passive_speed_m_s`); the
    /// rest are people walking into a robot that stood or backed away.
    at_fault_collisions: usize,
    episodes: u32,
    ticks: u64,
    /// Times a restarted world resumed the run from `world.json` and the episode journal.
    world_resumed: u32,
    hangs: usize,
    /// Services restarted by the supervisor(s).
    restarts: u32,
    /// Supervisors restarted by the harness (`--kill supervisor`, standing in for systemd).
    supervisor_restarts: u32,
    leftover_shm_files: usize,
    run_dir: String,
    kill_log: Vec<Kill>,
}

/// `--kill supervisor`: the supervisor itself (see [`outer`]).
const SUPERVISOR: &str = "supervisor";

/// The services `--kill` names, checked against the launch file.
fn targets(kill: &str, names: &[String]) -> Result<Vec<String>, CliError> {
    let services = |world: bool| -> Vec<String> {
        names
            .iter()
            .filter(|n| world || (n.as_str() != "world" && !n.starts_with("link-")))
            .cloned()
            .collect()
    };
    if kill.split(',').any(|w| w.trim() == SUPERVISOR) {
        if kill.trim() != SUPERVISOR {
            return Err(CliError::Usage(format!(
                "--kill {kill}: `supervisor` runs a campaign of its own (the supervisor then runs \
                 as a process, and its death takes every service with it)"
            )));
        }
        return Ok(vec![SUPERVISOR.to_string()]);
    }
    let out = match kill {
        "random" => services(false),
        "all" => services(true),
        list => {
            let mut out = Vec::new();
            for want in list.split(',').map(str::trim).filter(|w| !w.is_empty()) {
                let matched: Vec<String> = names
                    .iter()
                    .filter(|n| {
                        *n == want
                            || (want == "mpc" && n.starts_with("mpc-"))
                            || (want == "link" && n.starts_with("link-"))
                    })
                    .cloned()
                    .collect();
                if matched.is_empty() {
                    return Err(CliError::Usage(format!(
                        "--kill {kill}: no service `{want}` (there are: {})",
                        names.join(", ")
                    )));
                }
                for m in matched {
                    if !out.contains(&m) {
                        out.push(m);
                    }
                }
            }
            out
        }
    };
    Ok(out)
}

/// The kill times, seconds: `duration · rate` kills spread evenly over the campaign but its
/// last `2 s + down` (so the last one can recover before the end), each moved by up to ±40 %
/// of the spacing.
fn schedule(duration_s: f64, per_min: f64, down_s: f64, rng: &mut ChaCha8Rng) -> Vec<f64> {
    let count = (duration_s * per_min / 60.0).floor() as usize;
    let span = (duration_s - 2.0 - down_s).max(0.0);
    if count == 0 || span == 0.0 {
        return Vec::new();
    }
    let spacing = span / count as f64;
    (0..count)
        .map(|i| (i as f64 + 0.5 + rng.random_range(-0.4..0.4)) * spacing)
        .collect()
}

/// What a campaign's loop hands back for the report.
struct Campaign {
    kills: Vec<Kill>,
    hangs: usize,
    /// How the world exited (`None`: interrupted).
    main_code: Option<Option<i32>>,
    /// Service restarts by the supervisor(s).
    restarts: u32,
    /// Supervisor restarts by the harness (`--kill supervisor`).
    supervisor_restarts: u32,
}

/// Runs the campaign and prints its report.
pub fn run(args: &ChaosArgs) -> Result<(), CliError> {
    let run_args = RunArgs {
        scenario: args.scenario.clone(),
        duration: Some(args.duration),
        lockstep: false,
        predictor: args.predictor,
        model: args.model.clone(),
        precision: args.precision,
        seed: args.seed,
        out: args.out.clone(),
        no_gif: true,
        record: None,
        bridge: None,
        hosts: args.hosts,
        link_delay: args.link_delay,
        link_loss: args.link_loss,
        json: args.json,
        rt_priority: fonav_supervisor::DEFAULT_RT_PRIORITY,
        config: args.config.clone(),
    };
    let p = run::prepare(&run_args, "chaos")?;
    let names: Vec<String> = std::iter::once(&p.spec)
        .chain(&p.others)
        .flat_map(|g| g.processes.iter().map(|s| s.name.clone()))
        .collect();
    let targets = targets(&args.kill, &names)?;
    if targets == [SUPERVISOR] && args.hosts > 1 {
        return Err(CliError::Usage(
            "--kill supervisor: one host only (each host has its own supervisor)".into(),
        ));
    }
    let mut rng = ChaCha8Rng::seed_from_u64(args.seed ^ 0xC4A0_5EED);
    let times = schedule(args.duration, args.rate, args.down, &mut rng);
    let t0 = Instant::now();
    let bar = run::status_bar(args.json);
    let campaign = if targets == [SUPERVISOR] {
        outer::campaign(&p, &times, args.down, &bar)?
    } else {
        inner::campaign(&p, &targets, &times, args.down, &mut rng, &bar)?
    };
    bar.finish_and_clear();
    let c = run::read_back(&p, campaign.main_code, t0, campaign.restarts)?;
    let mut h = Histogram::<u64>::new_with_bounds(1, 600_000_000, 3)
        .map_err(|e| CliError::Run(e.to_string()))?;
    for k in &campaign.kills {
        if let Some(r) = k.recovery_s {
            let _ = h.record(((r * 1e6) as u64).max(1));
        }
    }
    let s = |q: f64| h.value_at_quantile(q) as f64 / 1e6;
    let t = &c.totals;
    let report = ChaosReport {
        scenario: p.scenario.file.name.clone(),
        seed: args.seed,
        duration_s: args.duration,
        down_s: args.down,
        kills: campaign.kills.len(),
        recovered: h.len() as usize,
        recovery_p50_s: s(0.5),
        recovery_p99_s: s(0.99),
        recovery_max_s: h.max() as f64 / 1e6,
        degraded_ticks: t.degraded_ticks,
        fleet_stand_ins: t.fleet_stand_ins,
        brake_events: t.brake_events,
        braked_ticks: t.braked_ticks,
        held_commands: t.held_commands,
        no_fresh_command_ticks: t.missed_commands,
        missed_commands: t
            .missed_commands
            .saturating_sub(t.held_commands + t.braked_ticks),
        collisions: c.records.iter().filter(|r| r.collision.is_some()).count(),
        at_fault_collisions: at_fault(&c.summary),
        episodes: t.episodes,
        ticks: t.ticks,
        world_resumed: t.resumed,
        hangs: campaign.hangs,
        restarts: c.restarts,
        supervisor_restarts: campaign.supervisor_restarts,
        leftover_shm_files: c.leftovers,
        run_dir: p.dir.display().to_string(),
        kill_log: campaign.kills,
    };
    let text = serde_json::to_string_pretty(&report).map_err(|e| CliError::Run(e.to_string()))?;
    let path = p.dir.join("chaos.json");
    std::fs::write(&path, &text).map_err(CliError::io(format!("writing {}", path.display())))?;
    if args.json {
        say!("{text}");
        return Ok(());
    }
    print_report(&report);
    Ok(())
}

/// Collisions the robot was at fault in, back from the summary's share of runs.
fn at_fault(s: &Summary) -> usize {
    s.at_fault_collision_pct
        .map_or(0, |p| (p * s.runs as f64 / 100.0).round() as usize)
}

fn print_report(r: &ChaosReport) {
    let recovered = if r.kills == r.recovered {
        "all back".to_string()
    } else {
        format!("{} NOT BACK", r.kills - r.recovered)
    };
    say!(
        "chaos on {} (seed {}), {:.0} s: {} kills ({recovered}); recovery p50 {:.3} s, p99 {:.3} s, \
         max {:.3} s{}",
        r.scenario,
        r.seed,
        r.duration_s,
        r.kills,
        r.recovery_p50_s,
        r.recovery_p99_s,
        r.recovery_max_s,
        if r.recovery_p99_s > 1.0 {
            "  (p99 OVER 1 s)"
        } else {
            ""
        }
    );
    say!(
        "  {} episodes, {} ticks: collisions {} ({} at fault), hangs {}, restarts {}",
        r.episodes,
        r.ticks,
        r.collisions,
        r.at_fault_collisions,
        r.hangs,
        r.restarts
    );
    say!(
        "  bases: {} robot-ticks without a fresh command ({} held the last one, {} braking in {} \
         timeout brakes), missed {}",
        r.no_fresh_command_ticks,
        r.held_commands,
        r.braked_ticks,
        r.brake_events,
        r.missed_commands
    );
    say!(
        "  MPCs: {} degraded ticks (constant-velocity fallback), {} fleet stand-ins; iceoryx2 \
         files left: {}",
        r.degraded_ticks,
        r.fleet_stand_ins,
        r.leftover_shm_files
    );
    if r.supervisor_restarts > 0 || r.world_resumed > 0 {
        say!(
            "  supervisor started again {} times; the world took the run over {} times (episode \
             journal)",
            r.supervisor_restarts,
            r.world_resumed
        );
    }
    let mut by: std::collections::BTreeMap<&str, (usize, f64)> = Default::default();
    for k in &r.kill_log {
        let e = by.entry(k.name.as_str()).or_default();
        e.0 += 1;
        e.1 = e.1.max(k.recovery_s.unwrap_or(f64::INFINITY));
    }
    for (name, (n, worst)) in by {
        say!("  {name:>10}: {n} kills, slowest recovery {worst:.3} s");
    }
    say!("  kill log: {}/chaos.json", r.run_dir);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn outages_parse_to_seconds() {
        assert_eq!(run::parse_seconds("2s"), Ok(2.0));
        assert_eq!(run::parse_seconds("500ms"), Ok(0.5));
        assert_eq!(run::parse_seconds("0"), Ok(0.0));
        assert!(run::parse_seconds("-1s").is_err());
    }

    #[test]
    fn rates_parse_to_kills_per_minute() {
        assert_eq!(parse_rate("10/min"), Ok(10.0));
        assert_eq!(parse_rate("0.5/s"), Ok(30.0));
        assert_eq!(parse_rate("12"), Ok(12.0));
        assert!(parse_rate("0/min").is_err());
        assert!(parse_rate("3/week").is_err());
    }

    #[test]
    fn the_schedule_has_duration_times_rate_kills_before_the_last_two_seconds() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let t = schedule(300.0, 10.0, 0.0, &mut rng);
        assert_eq!(t.len(), 50);
        // Spacing 298/50 = 5.96 s; kill i within (i + 0.5 ± 0.4) of it.
        for (i, at) in t.iter().enumerate() {
            let centre = (i as f64 + 0.5) * 5.96;
            assert!((at - centre).abs() <= 0.4 * 5.96 + 1e-9, "kill {i} at {at}");
        }
        assert!(t.windows(2).all(|w| w[0] < w[1]));
        assert!(*t.last().unwrap() < 298.0);
        assert!(schedule(1.0, 10.0, 0.0, &mut rng).is_empty());
        assert!(
            schedule(60.0, 10.0, 2.0, &mut rng)
                .iter()
                .all(|&t| t < 56.0)
        );
    }

    #[test]
    fn kill_targets_expand_and_unknown_names_are_refused() {
        let names: Vec<String> = ["world", "predictor", "grouper", "mpc-0", "mpc-1"]
            .map(String::from)
            .to_vec();
        assert_eq!(targets("random", &names).unwrap().len(), 4);
        assert_eq!(targets("all", &names).unwrap().len(), 5);
        assert_eq!(
            targets("mpc,predictor", &names).unwrap(),
            vec!["mpc-0", "mpc-1", "predictor"]
        );
        let e = targets("planner", &names).unwrap_err().to_string();
        assert!(e.contains("no service `planner`"), "{e}");
        // The supervisor is no service of the launch file, and runs a campaign of its own.
        assert_eq!(targets("supervisor", &names).unwrap(), vec!["supervisor"]);
        let e = targets("supervisor,mpc", &names).unwrap_err().to_string();
        assert!(e.contains("campaign of its own"), "{e}");
        // Two hosts: `link` is every link; `random` leaves the links alone, `all` takes them.
        let hosts: Vec<String> = ["world", "predictor", "mpc-0", "link-0", "mpc-1", "link-1"]
            .map(String::from)
            .to_vec();
        assert_eq!(targets("link", &hosts).unwrap(), vec!["link-0", "link-1"]);
        assert_eq!(targets("random", &hosts).unwrap().len(), 3);
        assert_eq!(targets("all", &hosts).unwrap().len(), 6);
    }
}
