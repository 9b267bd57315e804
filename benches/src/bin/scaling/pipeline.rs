//! One real-time point: `fonav run` on the point's scenario as a child process (the same code
//! as `tools/demo.sh`), its process tree's CPU from `/proc` over the steady part of the run,
//! and every stage from the run's latency logs.

use super::{Args, BoxResult};
use fonav_benches::scaling::{PipelinePoint, process_kind, procs};
use std::collections::BTreeMap;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// What `fonav run --json` prints that the point needs.
#[derive(Debug, serde::Deserialize)]
struct RunJson {
    ticks: u64,
    missed_commands: u64,
    run_dir: String,
}

/// Runs the pipeline on `scenario` for `--duration` s and measures it.
pub fn measure(
    a: &Args,
    fonav: &Path,
    scenario: &Path,
    people: usize,
    robots: usize,
) -> BoxResult<PipelinePoint> {
    let runs = a.out.join("runs");
    std::fs::create_dir_all(&runs)?;
    let log = runs.join(format!("p{people}-r{robots}.stderr"));
    let mut cmd = Command::new(fonav);
    cmd.arg("run")
        .arg("--scenario")
        .arg(scenario)
        .args(["--duration", &format!("{}s", a.duration)])
        .args(["--seed", &a.seed.to_string()])
        .args(["--no-gif", "--json", "--out"])
        .arg(&runs);
    if let Some(m) = &a.model {
        cmd.arg("--model").arg(m);
    }
    if let Some(p) = a.rt_priority {
        cmd.args(["--rt-priority", &p.to_string()]);
    }
    for s in &a.sets {
        cmd.args(["--set", s]);
    }
    let t0 = Instant::now();
    let mut child = cmd
        .stdout(Stdio::piped())
        .stderr(std::fs::File::create(&log)?)
        .spawn()?;
    let root = child.id();
    let ticks_per_s = procs::clock_ticks_per_s();
    // Snapshots at the end of the warm-up and one second before the world's time is up (the
    // start-up before the world's first tick only delays both).
    let mut first = None;
    let mut last = None;
    let status = loop {
        if let Some(s) = child.try_wait()? {
            break s;
        }
        let t = t0.elapsed().as_secs_f64();
        if first.is_none() && t >= a.warmup {
            first = Some((t, procs::snapshot(root)));
        } else if first.is_some() && t <= a.duration - 1.0 {
            last = Some((t, procs::snapshot(root)));
        }
        std::thread::sleep(Duration::from_millis(250));
    };
    let mut stdout = String::new();
    if let Some(mut out) = child.stdout.take() {
        use std::io::Read;
        out.read_to_string(&mut stdout)?;
    }
    if !status.success() {
        return Err(format!(
            "fonav run on {} exited with {status}; see {}",
            scenario.display(),
            log.display()
        )
        .into());
    }
    let json: RunJson = serde_json::from_str(&stdout).map_err(|e| {
        format!(
            "fonav run printed no JSON report ({e}); see {}",
            log.display()
        )
    })?;
    let tick_s = fonav_harness::ConfigLayers::with_sets(&a.sets)
        .build(None)?
        .timing
        .tick_s
        .get();
    let (cpu_ms_per_tick, cpu_by_process) = match (first, last) {
        (Some((ta, a)), Some((tb, b))) if tb > ta => {
            let ticks = (tb - ta) / tick_s;
            let mut by_kind: BTreeMap<String, f64> = BTreeMap::new();
            for (name, s) in procs::used_s(&a, &b, ticks_per_s) {
                *by_kind
                    .entry(process_kind(&name).to_string())
                    .or_insert(0.0) += s * 1e3 / ticks;
            }
            (by_kind.values().sum(), by_kind)
        }
        _ => (f64::NAN, BTreeMap::new()),
    };
    let stages = fonav_latency::read_run(&json.run_dir)?;
    let (mut p99, mut budget) = (BTreeMap::new(), BTreeMap::new());
    let (mut t2c_p50, mut t2c_p99) = (f64::NAN, f64::NAN);
    for s in &stages {
        if s.count == 0 {
            continue;
        }
        let key = format!("{}/{}", process_kind(&s.process), s.stage);
        if key == "world/tracks_to_command" {
            (t2c_p50, t2c_p99) = (s.p50_ms, s.p99_ms);
        }
        // The worst instance (MPCs: the worst robot).
        let v = p99.entry(key.clone()).or_insert(0.0f64);
        *v = v.max(s.p99_ms);
        if let Some(b) = s.budget_ms {
            budget.insert(key, b);
        }
    }
    Ok(PipelinePoint {
        people,
        robots,
        ticks: json.ticks,
        missed_commands: json.missed_commands,
        t2c_p50_ms: t2c_p50,
        t2c_p99_ms: t2c_p99,
        cpu_ms_per_tick,
        cpu_by_process,
        stage_p99_ms: p99,
        stage_budget_ms: budget,
    })
}
