//! `mpc-vs-panoc`: records MPC ticks from S1–S3 episodes, re-solves each with fonav's SCP on
//! Clarabel and with OpEn's PANOC, and reports time per tick and cost gaps.

use clap::Parser;
use fonav_benches::record::{read_jsonl, record, subsample, write_jsonl};
use fonav_benches::report::{Row, Summary, table};
use fonav_benches::{Error, compare};
use fonav_harness::ConfigLayers;
use fonav_mpc::PanocSettings;
use fonav_mpc::{Instance, MpcParams};
use fonav_sim::Scenario;
use std::io::Write;
use std::path::PathBuf;

/// SCP (Clarabel) vs PANOC (OpEn) on recorded MPC instances.
#[derive(Debug, Parser)]
#[command(name = "mpc-vs-panoc")]
struct Args {
    /// Scenarios to record from (comma-separated).
    #[arg(long, value_delimiter = ',', default_value = "s1,s2,s3")]
    scenarios: Vec<String>,
    /// Episodes recorded per scenario.
    #[arg(long, default_value_t = 3)]
    runs: u32,
    /// Evaluation seed (run r uses run_seed(seed, r), as `fonav eval`).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Output folder: instances-SCENARIO.jsonl, rows-SCENARIO.csv, summary.json.
    #[arg(long, default_value = "runs/bench-mpc")]
    out: PathBuf,
    /// Most instances re-solved per scenario (evenly spaced over the recording).
    #[arg(long)]
    max_instances: Option<usize>,
    /// Re-use recorded instances instead of recording (repeatable); the group is named by the
    /// file stem without `instances-`, and its scenario's preset applies when it names one.
    #[arg(long = "instances", value_name = "FILE")]
    instances: Vec<PathBuf>,
    /// Override a configuration key for recording and solving, e.g. `--set
    /// mpc.max_sqp_iterations=6` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
    /// Solves per instance and solver; the median time is reported.
    #[arg(long, default_value_t = 1)]
    repeat: usize,
    /// PANOC outer (penalty) iterations.
    #[arg(long, default_value_t = 10)]
    max_outer: usize,
    /// PANOC initial penalty.
    #[arg(long, default_value_t = 10.0)]
    initial_penalty: f64,
}

fn groups(args: &Args) -> Result<Vec<(String, MpcParams, Vec<Instance>)>, Error> {
    let mut out = Vec::new();
    if !args.instances.is_empty() {
        for f in &args.instances {
            let stem = f.file_stem().and_then(|s| s.to_str()).unwrap_or("file");
            let name = stem.strip_prefix("instances-").unwrap_or(stem).to_string();
            let scenario = Scenario::load(&name).ok();
            let cfg = ConfigLayers::with_sets(&args.sets).build(scenario.as_ref())?;
            out.push((name, MpcParams::from_config(&cfg), read_jsonl(f)?));
        }
        return Ok(out);
    }
    for name in &args.scenarios {
        let sc = Scenario::load(name)?;
        let cfg = ConfigLayers::with_sets(&args.sets).build(Some(&sc))?;
        eprint!("recording {name}: {} runs ... ", args.runs);
        let t0 = std::time::Instant::now();
        let inst = record(&sc, &cfg, args.runs, args.seed)?;
        let path = args.out.join(format!("instances-{name}.jsonl"));
        write_jsonl(&path, &inst)?;
        eprintln!(
            "{} instances in {:.1} s -> {}",
            inst.len(),
            t0.elapsed().as_secs_f64(),
            path.display()
        );
        out.push((name.clone(), MpcParams::from_config(&cfg), inst));
    }
    Ok(out)
}

fn write_rows(path: &std::path::Path, rows: &[Row]) -> Result<(), Error> {
    let mut w = std::io::BufWriter::new(std::fs::File::create(path)?);
    writeln!(
        w,
        "scp_ms,panoc_ms,scp_cpu_ms,panoc_cpu_ms,scp_merit,panoc_merit,warm_merit,gap,scp_outcome,scp_qps,scp_builds,panoc_exit,panoc_outer,panoc_inner"
    )?;
    for r in rows {
        writeln!(
            w,
            "{},{},{},{},{},{},{},{},{:?},{},{},{:?},{},{}",
            r.scp_ms,
            r.panoc_ms,
            r.scp_cpu_ms,
            r.panoc_cpu_ms,
            r.scp_merit,
            r.panoc_merit,
            r.warm_merit,
            r.gap(),
            r.scp_outcome,
            r.scp_qps,
            r.scp_builds,
            r.panoc_exit,
            r.panoc_outer,
            r.panoc_inner
        )?;
    }
    w.flush()?;
    Ok(())
}

fn main() -> Result<(), Error> {
    let args = Args::parse();
    std::fs::create_dir_all(&args.out)?;
    let settings = PanocSettings {
        max_outer: args.max_outer,
        initial_penalty: args.initial_penalty,
        ..PanocSettings::default()
    };
    let mut summaries = Vec::new();
    let mut all_rows = Vec::new();
    let mut scp_params: Option<MpcParams> = None;
    for (name, p, inst) in groups(&args)? {
        let inst = match args.max_instances {
            Some(m) => subsample(inst, m),
            None => inst,
        };
        scp_params.get_or_insert_with(|| p.clone());
        let total = inst.len();
        let t0 = std::time::Instant::now();
        let rows = compare(&p, &inst, &settings, args.repeat, |i| {
            if (i + 1) % 500 == 0 {
                eprintln!("  {name}: {}/{total} solved", i + 1);
            }
        });
        eprintln!(
            "solved {name}: {total} instances, both solvers, in {:.1} s",
            t0.elapsed().as_secs_f64()
        );
        write_rows(&args.out.join(format!("rows-{name}.csv")), &rows)?;
        summaries.push((name, Summary::of(&rows)));
        all_rows.extend(rows);
    }
    if summaries.len() > 1 {
        summaries.push(("all".to_string(), Summary::of(&all_rows)));
    }
    let Some(sp) = scp_params else {
        return Err("no instances".into());
    };
    println!(
        "SCP (Clarabel, Mpc::solve_instance, ≤{} QPs, tol {:e}) vs PANOC (OpEn ALM/PM, \
         ε = δ = {:e}, L-BFGS {}, ≤{} inner × {} outer, c0 {} ×{}), N = {}, deadline {} s; \
         times in ms (median of {} solves each), gap = (merit_SCP − merit_PANOC)/max(|merit_PANOC|, 1)",
        sp.cfg.max_sqp_iterations,
        sp.cfg.solver_tolerance,
        settings.tolerance,
        settings.lbfgs_memory,
        settings.max_inner,
        settings.max_outer,
        settings.initial_penalty,
        settings.penalty_factor,
        sp.n,
        sp.cfg.deadline_s.get(),
        args.repeat.max(1)
    );
    print!("{}", table(&summaries));
    let json = serde_json::json!({
        "deadline_s": sp.cfg.deadline_s.get(),
        "horizon": sp.n,
        "critical_steps": sp.n_crit,
        "scp": { "max_qps": sp.cfg.max_sqp_iterations, "tolerance": sp.cfg.solver_tolerance },
        "repeat": args.repeat,
        "panoc": {
            "tolerance": settings.tolerance,
            "delta_tolerance": settings.delta_tolerance,
            "lbfgs_memory": settings.lbfgs_memory,
            "max_inner": settings.max_inner,
            "max_outer": settings.max_outer,
            "initial_penalty": settings.initial_penalty,
            "penalty_factor": settings.penalty_factor,
        },
        "groups": summaries.iter().map(|(n, s)| (n.clone(), s)).collect::<std::collections::BTreeMap<_, _>>(),
    });
    let path = args.out.join("summary.json");
    std::fs::write(&path, serde_json::to_string_pretty(&json)?)?;
    eprintln!("wrote {}", path.display());
    Ok(())
}
