//! Learned-predictor latency: ONNX Runtime time per person at batch 1, 4 and 8 (median, p99,
//! max) against the 3 ms budget, and the process CPU time per call (spinning threads show up
//! there, not in wall time).
//!
//! `cargo run --release -p fonav-benches --bin predictor-latency -- --calls 300
//! [--predictor enll|wta|sgan]`

use clap::Parser;
use fonav_predictor::{EnergyPredictor, SganPredictor, WtaPredictor};
use fonav_rt_config::Config;
use fonav_shared_types::{Prediction, Predictor, Track};
use fonav_sim::Map;
use glam::DVec2;
use std::path::PathBuf;
use std::time::Instant;

/// Command line.
#[derive(Debug, Parser)]
#[command(about = "Predictor inference time per person at batch 1, 4, 8")]
struct Args {
    /// Which learned predictor: `enll` (the U-Net), `wta` (MPC-WTA) or `sgan` (MPC-SGAN).
    #[arg(long, default_value = "enll")]
    predictor: String,
    /// ONNX model (default: the shipped warehouse model of `--predictor`; for ENLL the one that
    /// `[predictor]` picks).
    #[arg(long)]
    model: Option<PathBuf>,
    /// Override `predictor.network`: `student` (the default; the teacher where a map has no
    /// shipped student, as the warehouse) or `teacher`.
    #[arg(long)]
    network: Option<String>,
    /// Timed calls per batch size (after 20 warm-up calls).
    #[arg(long, default_value_t = 300)]
    calls: usize,
    /// Batch sizes (people per call).
    #[arg(long, value_delimiter = ',', default_value = "1,4,8")]
    batches: Vec<usize>,
    /// Override `predictor.intra_threads`.
    #[arg(long)]
    threads: Option<usize>,
    /// Override `predictor.spinning`.
    #[arg(long)]
    spinning: Option<bool>,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

/// User + system CPU time of the whole process (all threads), seconds, from /proc/self/stat.
fn process_cpu_s() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // Fields after the command name (which may contain spaces) start at state = field 3.
    let rest = stat.rsplit_once(')').map_or("", |(_, r)| r);
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks = |i: usize| f.get(i).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
    // utime and stime are fields 14 and 15 (1-based) = indices 11 and 12 after the name.
    (ticks(11) + ticks(12)) / 100.0
}

/// A learned predictor and its ONNX Runtime histogram.
enum Subject {
    Energy(EnergyPredictor),
    Wta(WtaPredictor),
    Sgan(SganPredictor),
}

impl Subject {
    fn predictor(&mut self) -> &mut dyn Predictor {
        match self {
            Self::Energy(p) => p,
            Self::Wta(p) => p,
            Self::Sgan(p) => p,
        }
    }

    fn histogram(&self) -> &hdrhistogram::Histogram<u64> {
        match self {
            Self::Energy(p) => p.inference_histogram(),
            Self::Wta(p) => p.inference_histogram(),
            Self::Sgan(p) => p.inference_histogram(),
        }
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args = Args::parse();
    let mut b = Config::builder();
    if let Some(t) = args.threads {
        b = b.set("predictor.intra_threads", &t.to_string());
    }
    if let Some(s) = args.spinning {
        b = b.set("predictor.spinning", &s.to_string());
    }
    if let Some(n) = &args.network {
        b = b.set("predictor.network", n);
    }
    let config = b.build()?;
    let map = Map::builtin("warehouse")?.geometry;
    let dir = fonav_predictor::energy::model_dir();
    let model = match (&args.model, args.predictor.as_str()) {
        (Some(m), _) => m.clone(),
        (None, "enll") => fonav_benches::warehouse_enll_model(&config.predictor),
        (None, "wta" | "sgan") => dir.join(format!("warehouse-{}.onnx", args.predictor)),
        (None, other) => return Err(format!("--predictor {other}: enll, wta or sgan").into()),
    };
    let cfg = &config.predictor;
    let mut rows = Vec::new();
    for &k in &args.batches {
        let mut p = match args.predictor.as_str() {
            "wta" => Subject::Wta(WtaPredictor::load(&model, cfg, 20, 0.2, map.clone())?),
            "sgan" => Subject::Sgan(SganPredictor::load(&model, cfg, 20, 0.2, map.clone(), 1)?),
            _ => Subject::Energy(EnergyPredictor::load(&model, cfg, 20, 0.2, map.clone(), 1)?),
        };
        // People walking through the open aisle around (8, 0), each in a different direction.
        let tracks: Vec<Track> = (0..k)
            .map(|i| {
                let dir = DVec2::from_angle(i as f64 * 0.8) * 0.25;
                let start = DVec2::new(8.0, -2.0 + 0.5 * i as f64);
                Track {
                    id: i as u32,
                    history: (0..5).map(|s| start + dir * s as f64).collect(),
                }
            })
            .collect();
        let mut out = Prediction::default();
        for _ in 0..20 {
            p.predictor().predict(&tracks, 20, &mut out);
        }
        let warm = p.histogram().len();
        let (cpu0, t0) = (process_cpu_s(), Instant::now());
        let mut whole = hdrhistogram::Histogram::<u64>::new(3)?;
        for _ in 0..args.calls {
            let t = Instant::now();
            p.predictor().predict(&tracks, 20, &mut out);
            whole.record((t.elapsed().as_micros() as u64 / k as u64).max(1))?;
        }
        let wall = t0.elapsed().as_secs_f64();
        let cpu = process_cpu_s() - cpu0;
        let h = p.histogram();
        assert_eq!(h.len() as usize - warm as usize, args.calls);
        // The histogram holds warm-up calls too; at 300 calls they barely move the quantiles.
        let ms = |us: u64| us as f64 / 1e3;
        rows.push(serde_json::json!({
            "batch": k,
            "inference_per_person_p50_ms": ms(h.value_at_quantile(0.5)),
            "inference_per_person_p99_ms": ms(h.value_at_quantile(0.99)),
            "inference_per_person_max_ms": ms(h.max()),
            "predict_per_person_p50_ms": ms(whole.value_at_quantile(0.5)),
            "predict_per_person_p99_ms": ms(whole.value_at_quantile(0.99)),
            "cpu_per_call_ms": 1e3 * cpu / args.calls as f64,
            "wall_per_call_ms": 1e3 * wall / args.calls as f64,
            "budget_ms": 3.0,
        }));
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
        return Ok(());
    }
    println!(
        "model {} | intra_threads {} | spinning {}",
        model.display(),
        config.predictor.intra_threads,
        config.predictor.spinning
    );
    println!(
        "{:>5} | {:>9} {:>9} {:>9} | {:>13} {:>13} | {:>8} {:>8} | budget",
        "batch",
        "ort p50",
        "ort p99",
        "ort max",
        "predict p50",
        "predict p99",
        "cpu/call",
        "wall/call"
    );
    for r in &rows {
        let f = |k: &str| r[k].as_f64().unwrap_or(f64::NAN);
        let p99 = f("inference_per_person_p99_ms");
        println!(
            "{:>5} | {:>7.2}ms {:>7.2}ms {:>7.2}ms | {:>11.2}ms {:>11.2}ms | {:>6.2}ms {:>6.2}ms | {}",
            r["batch"],
            f("inference_per_person_p50_ms"),
            p99,
            f("inference_per_person_max_ms"),
            f("predict_per_person_p50_ms"),
            f("predict_per_person_p99_ms"),
            f("cpu_per_call_ms"),
            f("wall_per_call_ms"),
            if p99 <= 3.0 {
                "ok (≤ 3 ms p99)"
            } else {
                "OVER 3 ms p99"
            }
        );
    }
    Ok(())
}
