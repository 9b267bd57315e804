//! `fonav eval-prediction`: the paper's Table II. Each model's probability maps are compared
//! with the true distribution of the future, estimated from many simulated continuations of the
//! same crossroad history (`fonav_sim::dataset::crossroad_continuations`).
//!
//! Estimators (the paper gives none; the authors' evaluation code is not published):
//! - JSD (bits, base 2): between the model's map and a kernel density estimate of the
//!   continuations on the same 64×64 crop (histogram smoothed by a Gaussian of 1 px = 0.2 m),
//!   per future step, averaged over steps and cases. Sample-based predictors (CVM, nCVM) get the
//!   same KDE of their samples.
//! - SWD (metres): sliced 2-Wasserstein distance between `--samples` draws from the map and the
//!   continuations, `--projections` random directions, averaged over steps and cases. The
//!   paper's SWD (×10⁻⁵) is in units it does not state; compare orderings, not values.
//! - minADE / minFDE over 20 candidates, against continuation 0 as the observed future; map
//!   candidates take one independent draw per step.

use crate::error::CliError;
use fonav_harness::{ConfigLayers, PredictorKind};
use fonav_predictor::energy::maps;
use fonav_predictor::{
    ConstantVelocity, EnergyPredictor, NoisyConstantVelocity, SganPredictor, WtaPredictor,
};
use fonav_shared_types::raster::Grid;
use fonav_shared_types::{Prediction, Predictor, Track};
use fonav_sim::Map;
use fonav_sim::dataset::{ContinuationCase, crossroad_continuations};
use glam::DVec2;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::Serialize;
use std::path::PathBuf;

use crate::distribution::{density_on_grid, jsd, min_ade_fde, sliced_wasserstein};
use crate::prediction_figure as figure;

/// Arguments of `fonav eval-prediction`.
#[derive(Debug, Clone, clap::Args)]
pub struct EvalPredictionArgs {
    /// Scene of the evaluation; Table II is defined on the crossroad.
    #[arg(long, default_value = "crossroad")]
    pub scene: String,
    /// Predictors to compare (learned ones load the crossroad model `[predictor]` picks:
    /// `--set predictor.network=teacher` for the authors' network).
    #[arg(
        long,
        value_enum,
        value_delimiter = ',',
        default_value = "bce,kld,nll,enll,cvm,ncvm"
    )]
    pub predictors: Vec<PredictorKind>,
    /// Histories evaluated (half stop 1 m, half 2 m before the junction).
    #[arg(long, default_value_t = 100)]
    pub cases: usize,
    /// Simulated continuations per history (the ground truth).
    #[arg(long, default_value_t = 1000)]
    pub continuations: usize,
    /// Samples drawn from each map for the SWD.
    #[arg(long, default_value_t = 1000)]
    pub samples: usize,
    /// Random projections of the SWD.
    #[arg(long, default_value_t = 50)]
    pub projections: usize,
    /// Seed of histories, continuations and sampling.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Directory of the models (default: the shipped ones).
    #[arg(long)]
    pub model_dir: Option<PathBuf>,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Where the picture of case 0 (truth beside every predictor) goes.
    #[arg(long, default_value = "runs/table2-crossroad.png")]
    pub figure: PathBuf,
    /// Set one configuration key, e.g. `--set predictor.quantized=true`; repeatable.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
}

/// One Table II row.
#[derive(Debug, Clone, Serialize)]
pub struct Row {
    /// Predictor name.
    pub model: String,
    /// Mean JSD, bits.
    pub jsd: f64,
    /// Mean sliced Wasserstein distance, metres.
    pub swd: f64,
    /// Mean minADE@20, metres.
    pub min_ade_m: f64,
    /// Mean minFDE@20, metres.
    pub min_fde_m: f64,
    /// The paper's JSD, where it reports one.
    pub paper_jsd: Option<f64>,
    /// The paper's SWD (×10⁻⁵, its own units), where it reports one.
    pub paper_swd_e5: Option<f64>,
}

/// The paper's Table II (BCE, KLD, NLL; no ENLL column).
fn paper(model: &str) -> (Option<f64>, Option<f64>) {
    match model {
        "bce" => (Some(0.4036), Some(9.843)),
        "kld" => (Some(0.3407), Some(9.958)),
        "nll" => (Some(0.3482), Some(7.407)),
        _ => (None, None),
    }
}

/// One predictor's output for one case, in the form the metrics take.
struct Predicted {
    /// The crop the maps are on.
    grid: Grid,
    /// Per step, the probability of each crop pixel.
    densities: Vec<Vec<f64>>,
    /// Per step, the samples for the SWD.
    samples: Vec<Vec<DVec2>>,
    /// 20 candidate futures (one position per step each) for minADE / minFDE.
    candidates: Vec<Vec<DVec2>>,
}

/// Per-case metrics: (JSD, SWD, minADE, minFDE).
type CaseMetrics = (f64, f64, f64, f64);

/// Scores one case's prediction against its continuations.
fn score(
    case: &ContinuationCase,
    pred: &Predicted,
    args: &EvalPredictionArgs,
    seed: u64,
) -> CaseMetrics {
    let (grid, densities, samples) = (&pred.grid, &pred.densities, &pred.samples);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let steps = densities.len();
    let (mut j, mut s) = (0.0, 0.0);
    let mut truth_d = Vec::new();
    let mut truth_pts = Vec::with_capacity(case.continuations.len());
    for k in 0..steps {
        truth_pts.clear();
        truth_pts.extend(case.continuations.iter().map(|c| c[k]));
        density_on_grid(&truth_pts, grid, 1.0, &mut truth_d);
        j += jsd(&densities[k], &truth_d);
        s += sliced_wasserstein(&samples[k], &truth_pts, args.projections, &mut rng);
    }
    let truth = &case.continuations[0];
    let (ade, fde) = min_ade_fde(&pred.candidates, &truth[..steps]);
    (j / steps as f64, s / steps as f64, ade, fde)
}

/// Runs the evaluation and prints Table II.
pub fn run(args: &EvalPredictionArgs) -> Result<(), CliError> {
    if args.scene != "crossroad" {
        return Err(CliError::Usage(format!(
            "--scene {}: Table II is defined on the crossroad only (its continuations come \
             from the crossroad's three exits)",
            args.scene
        )));
    }
    if args.cases == 0 || args.continuations == 0 || args.samples == 0 {
        return Err(CliError::Usage(
            "--cases, --continuations and --samples must be at least 1".into(),
        ));
    }
    let config = crate::config::build(&ConfigLayers::with_sets(&args.sets), None)?;
    let steps = config.timing.horizon_steps;
    let map = Map::builtin("crossroad")?.geometry;
    let cases = crossroad_continuations(args.cases, args.continuations, &[1.0, 2.0], args.seed);
    let spec = fonav_predictor::InputSpec::from_config(&config.predictor);
    let hw = spec.crop_px * spec.crop_px;
    let dir = args
        .model_dir
        .clone()
        .unwrap_or_else(fonav_predictor::energy::model_dir);

    let mut rows = Vec::new();
    let sum_steps = |dens: &[Vec<f64>]| {
        let mut total = vec![0.0; hw];
        for d in dens {
            total.iter_mut().zip(d).for_each(|(t, v)| *t += v);
        }
        total
    };
    let case0 = &cases[0];
    let grid0 = spec.grid(case0.history[case0.history.len() - 1]);
    let truth0: Vec<Vec<f64>> = (0..steps)
        .map(|k| {
            let pts: Vec<DVec2> = case0.continuations.iter().map(|c| c[k]).collect();
            let mut d = Vec::new();
            density_on_grid(&pts, &grid0, 1.0, &mut d);
            d
        })
        .collect();
    let mut panels = vec![figure::Panel {
        title: format!("truth ({} futures)", args.continuations),
        values: sum_steps(&truth0),
    }];
    for &kind in &args.predictors {
        let mut per_case: Vec<Predicted> = Vec::with_capacity(cases.len());
        let mut rng = ChaCha8Rng::seed_from_u64(args.seed);
        match kind {
            PredictorKind::Enll | PredictorKind::Nll | PredictorKind::Kld | PredictorKind::Bce => {
                let path = fonav_predictor::energy::shipped_model(
                    &dir,
                    "crossroad",
                    kind.name(),
                    &config.predictor,
                );
                let tick_s = config.timing.tick_s.get();
                let mut p = EnergyPredictor::load(
                    &path,
                    &config.predictor,
                    steps,
                    tick_s,
                    map.clone(),
                    args.seed,
                )?;
                let mut buf = Vec::new();
                let mut cdf = Vec::new();
                for case in &cases {
                    let grid = p.probability_maps(&[&case.history], steps, &mut buf)?[0];
                    let mut dens = Vec::with_capacity(steps);
                    let mut samples = Vec::with_capacity(steps);
                    let mut cands: Vec<Vec<DVec2>> = vec![Vec::new(); 20];
                    for k in 0..steps {
                        let m = &buf[k * hw..(k + 1) * hw];
                        dens.push(m.iter().map(|v| f64::from(*v)).collect());
                        let mut s = Vec::new();
                        maps::sample(m, &grid, args.samples, &mut rng, &mut cdf, &mut s);
                        samples.push(s);
                        let mut c = Vec::new();
                        maps::sample(m, &grid, 20, &mut rng, &mut cdf, &mut c);
                        for (cand, p) in cands.iter_mut().zip(c) {
                            cand.push(p);
                        }
                    }
                    per_case.push(Predicted {
                        grid,
                        densities: dens,
                        samples,
                        candidates: cands,
                    });
                }
            }
            PredictorKind::Cvm | PredictorKind::Ncvm | PredictorKind::Wta | PredictorKind::Sgan => {
                let mut p: Box<dyn Predictor> = match kind {
                    PredictorKind::Cvm => Box::new(ConstantVelocity),
                    PredictorKind::Wta => Box::new(WtaPredictor::load(
                        &dir.join("crossroad-wta.onnx"),
                        &config.predictor,
                        steps,
                        config.timing.tick_s.get(),
                        map.clone(),
                    )?),
                    PredictorKind::Sgan => Box::new(SganPredictor::load(
                        &dir.join("crossroad-sgan.onnx"),
                        &config.predictor,
                        steps,
                        config.timing.tick_s.get(),
                        map.clone(),
                        args.seed,
                    )?),
                    _ => Box::new(NoisyConstantVelocity::from_config(
                        &config.predictor,
                        args.seed,
                    )),
                };
                let mut out = Prediction::default();
                for case in &cases {
                    let track = Track {
                        id: 0,
                        history: case.history.clone(),
                    };
                    p.predict(std::slice::from_ref(&track), steps, &mut out);
                    let grid = spec.grid(case.history[case.history.len() - 1]);
                    let samples: Vec<Vec<DVec2>> = out.samples[0].clone();
                    let dens = samples
                        .iter()
                        .map(|s| {
                            let mut d = Vec::new();
                            density_on_grid(s, &grid, 1.0, &mut d);
                            d
                        })
                        .collect();
                    let n = samples[0].len().min(20);
                    let cands = (0..n)
                        .map(|j| samples.iter().map(|s| s[j]).collect())
                        .collect();
                    per_case.push(Predicted {
                        grid,
                        densities: dens,
                        samples,
                        candidates: cands,
                    });
                }
            }
            PredictorKind::None => {
                return Err(CliError::Usage(
                    "--predictors: `none` predicts nothing to compare".into(),
                ));
            }
        }
        panels.push(figure::Panel {
            title: kind.name().to_uppercase(),
            values: sum_steps(&per_case[0].densities),
        });
        let scores: Vec<CaseMetrics> = cases
            .par_iter()
            .zip(&per_case)
            .enumerate()
            .map(|(i, (case, pred))| score(case, pred, args, args.seed ^ i as u64))
            .collect();
        let n = scores.len() as f64;
        let mean = |f: fn(&CaseMetrics) -> f64| scores.iter().map(f).sum::<f64>() / n;
        let (paper_jsd, paper_swd_e5) = paper(kind.name());
        rows.push(Row {
            model: kind.name().into(),
            jsd: mean(|s| s.0),
            swd: mean(|s| s.1),
            min_ade_m: mean(|s| s.2),
            min_fde_m: mean(|s| s.3),
            paper_jsd,
            paper_swd_e5,
        });
    }

    let scene = fonav_shared_types::raster::rasterise(&map, &grid0);
    let hist_px: Vec<(f64, f64)> = case0
        .history
        .iter()
        .map(|p| {
            let q = grid0.world_to_pixel(*p);
            (q.x, q.y)
        })
        .collect();
    figure::write(&args.figure, spec.crop_px, &scene, &hist_px, &panels)?;

    if args.json {
        let report = serde_json::json!({
            "figure": args.figure.display().to_string(),
            "scene": args.scene,
            "cases": args.cases,
            "continuations": args.continuations,
            "samples": args.samples,
            "projections": args.projections,
            "seed": args.seed,
            "rows": rows,
        });
        let text =
            serde_json::to_string_pretty(&report).map_err(|e| CliError::Run(e.to_string()))?;
        say!("{text}");
        return Ok(());
    }
    say!(
        "Table II, crossroad: {} histories x {} continuations (JSD in bits, SWD in metres; \
         the paper's SWD is x1e-5 in its own units)",
        args.cases,
        args.continuations
    );
    say!(
        "{:<6} | {:>7} {:>7} | {:>9} {:>9} | {:>10} {:>14}",
        "model",
        "JSD",
        "SWD m",
        "minADE m",
        "minFDE m",
        "paper JSD",
        "paper SWD e-5"
    );
    for r in &rows {
        let opt = |v: Option<f64>, p: usize| v.map_or("-".into(), |v| format!("{v:.p$}"));
        say!(
            "{:<6} | {:>7.4} {:>7.3} | {:>9.3} {:>9.3} | {:>10} {:>14}",
            r.model,
            r.jsd,
            r.swd,
            r.min_ade_m,
            r.min_fde_m,
            opt(r.paper_jsd, 4),
            opt(r.paper_swd_e5, 3)
        );
    }
    let order: Vec<&str> = panels.iter().map(|p| p.title.as_str()).collect();
    say!(
        "figure: {} (left to right: {}; 20 steps summed, sqrt scale, scene grey, history white)",
        args.figure.display(),
        order.join(", ")
    );
    Ok(())
}
