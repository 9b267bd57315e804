//! Where a predictor tick goes: writing the input tensors (`prepare`), ONNX Runtime
//! (`infer`), and the in-place probability conversion (`to_probabilities`), per tick at a given
//! crowd size, median and p99 in ms — the predictor service's `predict_tick` is their sum plus
//! one shared-memory loan and send.
//!
//! `cargo run --release -p fonav-benches --bin predictor-stages -- --people 3 --calls 300`

use clap::Parser;
use fonav_predictor::energy::{MapInference, PersonMaps};
use fonav_rt_config::Config;
use fonav_shared_types::Track;
use fonav_sim::Map;
use glam::DVec2;
use hdrhistogram::Histogram;
use std::mem::MaybeUninit;
use std::path::PathBuf;
use std::time::Instant;

/// Command line.
#[derive(Debug, Parser)]
#[command(about = "Predictor tick broken into input, inference and probability conversion")]
struct Args {
    /// ONNX model (default: the shipped warehouse ENLL model that `[predictor]` picks).
    #[arg(long)]
    model: Option<PathBuf>,
    /// Override `predictor.network`: `student` (the default; the teacher where a map has no
    /// shipped student, as the warehouse) or `teacher`.
    #[arg(long)]
    network: Option<String>,
    /// People per tick.
    #[arg(long, default_value_t = 3)]
    people: usize,
    /// Timed ticks (after 20 warm-up ticks).
    #[arg(long, default_value_t = 300)]
    calls: usize,
    /// Override `predictor.intra_threads`.
    #[arg(long)]
    threads: Option<usize>,
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args = Args::parse();
    let mut b = Config::builder();
    if let Some(t) = args.threads {
        b = b.set("predictor.intra_threads", &t.to_string());
    }
    if let Some(n) = &args.network {
        b = b.set("predictor.network", n);
    }
    let config = b.build()?;
    let map = Map::builtin("warehouse")?.geometry;
    let model = args
        .model
        .clone()
        .unwrap_or_else(|| fonav_benches::warehouse_enll_model(&config.predictor));
    let mut inf = MapInference::load(&model, &config.predictor, 20, 0.2, map)?;
    // People walking through the open aisle around (8, 0), each in a different direction.
    let tracks: Vec<Track> = (0..args.people)
        .map(|i| {
            let dir = DVec2::from_angle(i as f64 * 0.8) * 0.25;
            let start = DVec2::new(8.0, -2.0 + 0.5 * i as f64);
            Track {
                id: i as u32,
                history: (0..8).map(|s| start + dir * s as f64).collect(),
            }
        })
        .collect();
    let mut people = Vec::<PersonMaps>::new();
    let mut out = Vec::<f32>::new();
    let names = ["prepare", "infer", "to_probabilities", "tick"];
    let mut h: Vec<Histogram<u64>> = (0..names.len())
        .map(|_| Histogram::new(3))
        .collect::<Result<_, _>>()?;
    for call in 0..args.calls + 20 {
        let t0 = Instant::now();
        let k = inf.prepare(&tracks, &mut people);
        let t1 = Instant::now();
        out.resize(inf.output_len(), 0.0);
        // SAFETY: same layout; `infer` only writes.
        let uninit =
            unsafe { &mut *(std::ptr::from_mut(out.as_mut_slice()) as *mut [MaybeUninit<f32>]) };
        inf.infer(uninit)?;
        let t2 = Instant::now();
        inf.to_probabilities(20, config.predictor.threshold_ratio, &mut out);
        let t3 = Instant::now();
        assert_eq!(k, args.people, "every person is fed to the network");
        if call >= 20 {
            for (i, d) in [t1 - t0, t2 - t1, t3 - t2, t3 - t0].iter().enumerate() {
                h[i].record((d.as_micros() as u64).max(1))?;
            }
        }
    }
    println!(
        "model {} | {} people | intra_threads {}",
        model.display(),
        args.people,
        config.predictor.intra_threads
    );
    println!(
        "{:>18} | {:>8} {:>8} {:>8}",
        "stage (per tick)", "p50 ms", "p99 ms", "max ms"
    );
    for (n, h) in names.iter().zip(&h) {
        let ms = |us: u64| us as f64 / 1e3;
        println!(
            "{n:>18} | {:>8.3} {:>8.3} {:>8.3}",
            ms(h.value_at_quantile(0.5)),
            ms(h.value_at_quantile(0.99)),
            ms(h.max())
        );
    }
    Ok(())
}
