//! The regenerated warehouse dataset (seed 1) against the authors' 580 WSD trajectories
//! (\[WTA\] `data/WSD_1t20_train/<start>/data.csv`, copied under `shared/reference`): step
//! lengths, per-trajectory mean speeds and trajectory lengths must match in distribution.
//!
//! Run with `-- --nocapture` to see both sides' statistics.

use fonav_sim::dataset::{DatasetSpec, Scene, generate};
use std::collections::BTreeMap;
use std::path::Path;
use std::time::Instant;

const REFERENCE_DIR: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../shared/reference/data/warehouse-trajectories"
);

/// The authors' files are in image pixels at 0.1 m/px.
const M_PER_PX: f64 = 0.1;
const TS: f64 = 0.2;

/// Largest two-sample Kolmogorov–Smirnov statistic accepted between the step-length samples.
///
/// About 96 k steps a side would put the textbook critical value near 0.009 (α = 0.001), but
/// steps are not independent: each trajectory draws one of 5 speeds and 5 staggers, so the
/// mixture weights, and with them the CDF, wander with the 580 trajectory-level draws. A replica
/// of the authors' own generator (`save_WSD_data`, Python, 30 seeds) gives KS 0.004–0.019 against
/// their files and up to 0.022 between its own seeds. 0.04 leaves about twice that, while a
/// systematic scale error does not fit under it: the authors' own steps scaled by 1.02 give
/// KS 0.043 against the unscaled ones, by 1.05 give 0.073.
const KS_MAX: f64 = 0.04;

/// Trajectories as position lists in metres, by id.
type Trajs = Vec<Vec<[f64; 2]>>;

fn load_reference() -> Trajs {
    let dir = Path::new(REFERENCE_DIR);
    assert!(
        dir.is_dir(),
        "the authors' warehouse trajectories are missing: looked for {} (expected \
         <start node>/data.csv files, columns t,id,index,x,y in pixels)",
        dir.display()
    );
    let mut by_id: BTreeMap<u32, Vec<(u64, [f64; 2])>> = BTreeMap::new();
    for start in 1..=29 {
        let file = dir.join(start.to_string()).join("data.csv");
        let text = std::fs::read_to_string(&file)
            .unwrap_or_else(|e| panic!("cannot read {}: {e}", file.display()));
        let mut lines = text.lines();
        assert_eq!(lines.next(), Some("t,id,index,x,y"), "{}", file.display());
        for line in lines {
            let f: Vec<&str> = line.split(',').collect();
            let num = |i: usize| -> f64 {
                f[i].parse()
                    .unwrap_or_else(|_| panic!("{}: bad field in {line}", file.display()))
            };
            let (t, id) = (num(0) as u64, num(1) as u32);
            by_id
                .entry(id)
                .or_default()
                .push((t, [num(3) * M_PER_PX, num(4) * M_PER_PX]));
        }
    }
    by_id
        .into_values()
        .map(|mut rows| {
            rows.sort_by_key(|r| r.0);
            rows.into_iter().map(|r| r.1).collect()
        })
        .collect()
}

fn step_lengths(trajs: &Trajs) -> Vec<f64> {
    trajs
        .iter()
        .flat_map(|t| {
            t.windows(2)
                .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
        })
        .collect()
}

fn mean_speeds(trajs: &Trajs) -> Vec<f64> {
    trajs
        .iter()
        .map(|t| {
            let steps: Vec<f64> = t
                .windows(2)
                .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
                .collect();
            steps.iter().sum::<f64>() / steps.len() as f64 / TS
        })
        .collect()
}

fn lengths(trajs: &Trajs) -> Vec<f64> {
    trajs.iter().map(|t| t.len() as f64).collect()
}

struct Summary {
    n: usize,
    mean: f64,
    std: f64,
    /// 0, 5, 25, 50, 75, 95, 100 %.
    quantiles: [f64; 7],
}

fn summary(v: &[f64]) -> Summary {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let n = s.len();
    let mean = s.iter().sum::<f64>() / n as f64;
    let std = (s.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64).sqrt();
    // Nearest-rank on (n − 1)·q, enough for a printed comparison.
    let q = |p: f64| s[((n - 1) as f64 * p).round() as usize];
    let quantiles = [0.0, 0.05, 0.25, 0.5, 0.75, 0.95, 1.0].map(q);
    Summary {
        n,
        mean,
        std,
        quantiles,
    }
}

fn print_pair(what: &str, ours: &Summary, theirs: &Summary) {
    println!("{what}  (quantiles 0/5/25/50/75/95/100 %)");
    for (who, s) in [("ours   ", ours), ("authors", theirs)] {
        let q: Vec<String> = s.quantiles.iter().map(|x| format!("{x:.4}")).collect();
        println!(
            "  {who}  n {:6}  mean {:.4}  std {:.4}  q [{}]",
            s.n,
            s.mean,
            s.std,
            q.join(", ")
        );
    }
}

/// Two-sample Kolmogorov–Smirnov statistic: the largest gap between the empirical CDFs.
fn ks_statistic(a: &[f64], b: &[f64]) -> f64 {
    let (mut a, mut b) = (a.to_vec(), b.to_vec());
    a.sort_by(f64::total_cmp);
    b.sort_by(f64::total_cmp);
    let (n, m) = (a.len() as f64, b.len() as f64);
    let (mut i, mut j, mut d) = (0, 0, 0.0f64);
    while i < a.len() && j < b.len() {
        let x = a[i].min(b[j]);
        // Step past every value equal to x on both sides so ties do not open false gaps.
        while i < a.len() && a[i] <= x {
            i += 1;
        }
        while j < b.len() && b[j] <= x {
            j += 1;
        }
        d = d.max((i as f64 / n - j as f64 / m).abs());
    }
    d
}

fn relative_gap(ours: f64, theirs: f64) -> f64 {
    (ours - theirs).abs() / theirs
}

#[test]
fn ks_statistic_is_right_on_hand_checked_samples() {
    assert_eq!(ks_statistic(&[1.0, 2.0, 3.0], &[1.0, 2.0, 3.0]), 0.0);
    assert_eq!(ks_statistic(&[1.0, 2.0], &[3.0, 4.0]), 1.0);
    // CDFs after 1, 2, 3: (1/2, 1, 1) vs (0, 1/2, 1).
    assert_eq!(ks_statistic(&[1.0, 2.0], &[2.0, 3.0]), 0.5);
}

#[test]
fn warehouse_dataset_matches_the_authors_distributions() {
    let theirs = load_reference();
    let rows: usize = theirs.iter().map(Vec::len).sum();
    // The authors' facts (§6.6): 580 ids, 96,723 position rows (96,752 lines with headers).
    assert_eq!(
        (theirs.len(), rows),
        (580, 96_723),
        "unexpected reference data"
    );

    let started = Instant::now();
    let generated = generate(&DatasetSpec::paper(Scene::Warehouse, 1)).unwrap();
    let elapsed = started.elapsed();
    let ours: Trajs = generated
        .iter()
        .map(|t| t.positions.iter().map(|p| [p.x, p.y]).collect())
        .collect();
    let our_rows: usize = ours.iter().map(Vec::len).sum();
    println!(
        "generated {} trajectories, {our_rows} rows in {:.0} ms (authors: {} / {rows})",
        ours.len(),
        elapsed.as_secs_f64() * 1e3,
        theirs.len()
    );
    assert_eq!(ours.len(), 580);

    // (a) Step length, metres per 0.2 s step.
    let (our_steps, their_steps) = (step_lengths(&ours), step_lengths(&theirs));
    let (a, b) = (summary(&our_steps), summary(&their_steps));
    print_pair("step length [m]", &a, &b);
    let ks = ks_statistic(&our_steps, &their_steps);
    println!("  KS statistic {ks:.4} (limit {KS_MAX})");

    // (b) Per-trajectory mean speed.
    let (c, d) = (summary(&mean_speeds(&ours)), summary(&mean_speeds(&theirs)));
    print_pair("per-trajectory mean speed [m/s]", &c, &d);

    // (c) Trajectory length in positions.
    let (e, f) = (summary(&lengths(&ours)), summary(&lengths(&theirs)));
    print_pair("trajectory length [positions]", &e, &f);

    assert!(
        relative_gap(a.mean, b.mean) < 0.05,
        "mean step {} vs {}",
        a.mean,
        b.mean
    );
    assert!(ks < KS_MAX, "step-length KS {ks} ≥ {KS_MAX}");
    assert!(
        relative_gap(c.mean, d.mean) < 0.05,
        "mean speed {} vs {}",
        c.mean,
        d.mean
    );
    let (our_median, their_median) = (e.quantiles[3], f.quantiles[3]);
    assert!(
        relative_gap(our_median, their_median) < 0.20,
        "median length {our_median} vs {their_median}"
    );
}
