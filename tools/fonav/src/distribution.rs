//! Distances between predicted and true future distributions (the paper's Table II): JSD on
//! the crop grid, sliced Wasserstein distance between point sets, and minADE / minFDE.

use fonav_shared_types::raster::Grid;
use glam::DVec2;
use rand::Rng;

/// The true distribution on `grid` estimated from `points`: a histogram of the points' pixels
/// smoothed with a separable Gaussian of `sigma_px` pixels (a kernel density estimate on the
/// grid), normalised to sum 1. Points off the grid are dropped; the result is all zero if none
/// is on it.
pub fn density_on_grid(points: &[DVec2], grid: &Grid, sigma_px: f64, out: &mut Vec<f64>) {
    let (w, h) = (grid.width, grid.height);
    let mut hist = vec![0.0; w * h];
    for p in points {
        if let Some((c, r)) = grid.cell_of(*p) {
            hist[r * w + c] += 1.0;
        }
    }
    let radius = (4.0 * sigma_px).ceil() as isize;
    let kernel: Vec<f64> = (-radius..=radius)
        .map(|d| (-(d * d) as f64 / (2.0 * sigma_px * sigma_px)).exp())
        .collect();
    let blur = |src: &[f64], dst: &mut [f64], along_rows: bool| {
        for r in 0..h {
            for c in 0..w {
                let mut acc = 0.0;
                for (k, wgt) in kernel.iter().enumerate() {
                    let d = k as isize - radius;
                    let (rr, cc) = if along_rows {
                        (r as isize, c as isize + d)
                    } else {
                        (r as isize + d, c as isize)
                    };
                    if rr >= 0 && cc >= 0 && (rr as usize) < h && (cc as usize) < w {
                        acc += wgt * src[rr as usize * w + cc as usize];
                    }
                }
                dst[r * w + c] = acc;
            }
        }
    };
    let mut tmp = vec![0.0; w * h];
    out.clear();
    out.resize(w * h, 0.0);
    blur(&hist, &mut tmp, true);
    blur(&tmp, out, false);
    let total: f64 = out.iter().sum();
    if total > 0.0 {
        out.iter_mut().for_each(|v| *v /= total);
    }
}

/// Jensen–Shannon divergence of two distributions on the same cells, in bits: 0 for equal
/// distributions, 1 for disjoint ones.
pub fn jsd(p: &[f64], q: &[f64]) -> f64 {
    let kl_to_mid = |a: f64, b: f64| {
        let m = 0.5 * (a + b);
        if a > 0.0 { a * (a / m).log2() } else { 0.0 }
    };
    p.iter()
        .zip(q)
        .map(|(&a, &b)| 0.5 * kl_to_mid(a, b) + 0.5 * kl_to_mid(b, a))
        .sum()
}

/// Sliced 2-Wasserstein distance between two point sets (metres): the root mean square over
/// `projections` random directions of the 1-D W2 between the projected sets, whose quantile
/// functions are compared at `max(|a|, |b|)` levels.
pub fn sliced_wasserstein(a: &[DVec2], b: &[DVec2], projections: usize, rng: &mut impl Rng) -> f64 {
    if a.is_empty() || b.is_empty() || projections == 0 {
        return f64::NAN;
    }
    let n = a.len().max(b.len());
    let (mut pa, mut pb) = (Vec::with_capacity(a.len()), Vec::with_capacity(b.len()));
    let mut total = 0.0;
    for _ in 0..projections {
        let dir = DVec2::from_angle(rng.random_range(0.0..std::f64::consts::TAU));
        pa.clear();
        pb.clear();
        pa.extend(a.iter().map(|p| p.dot(dir)));
        pb.extend(b.iter().map(|p| p.dot(dir)));
        pa.sort_by(f64::total_cmp);
        pb.sort_by(f64::total_cmp);
        let w2: f64 = (0..n)
            .map(|i| {
                let x = pa[i * pa.len() / n];
                let y = pb[i * pb.len() / n];
                (x - y) * (x - y)
            })
            .sum::<f64>()
            / n as f64;
        total += w2;
    }
    (total / projections as f64).sqrt()
}

/// minADE and minFDE over candidate futures: `candidates[j][k]` is candidate j at step k, the
/// truth `truth[k]`. ADE averages the distance over steps; both take the best candidate.
pub fn min_ade_fde(candidates: &[Vec<DVec2>], truth: &[DVec2]) -> (f64, f64) {
    let mut ade = f64::INFINITY;
    let mut fde = f64::INFINITY;
    for c in candidates {
        let d: Vec<f64> = c.iter().zip(truth).map(|(p, t)| p.distance(*t)).collect();
        if let Some(last) = d.last() {
            ade = ade.min(d.iter().sum::<f64>() / d.len() as f64);
            fde = fde.min(*last);
        }
    }
    (ade, fde)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn jsd_is_zero_for_equal_and_one_bit_for_disjoint_distributions() {
        assert_eq!(jsd(&[0.5, 0.5], &[0.5, 0.5]), 0.0);
        assert!((jsd(&[1.0, 0.0], &[0.0, 1.0]) - 1.0).abs() < 1e-12);
        // p = (1, 0), q = (½, ½): m = (¾, ¼); ½·log2(4/3) + ½·(½·log2(2/3) + ½·log2(2)).
        let want = 0.5 * (4.0f64 / 3.0).log2() + 0.25 * (2.0f64 / 3.0).log2() + 0.25;
        assert!((jsd(&[1.0, 0.0], &[0.5, 0.5]) - want).abs() < 1e-12);
    }

    #[test]
    fn sliced_wasserstein_of_a_shift_is_the_shift_times_the_mean_cosine() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let a: Vec<DVec2> = (0..50).map(|i| DVec2::new(i as f64 * 0.1, 0.0)).collect();
        assert_eq!(sliced_wasserstein(&a, &a, 10, &mut rng), 0.0);
        // Shifting by d along x moves every projection by d·cos θ: W2 = d·√(E cos²θ) = d/√2.
        let b: Vec<DVec2> = a.iter().map(|p| *p + DVec2::new(2.0, 0.0)).collect();
        let swd = sliced_wasserstein(&a, &b, 4000, &mut rng);
        assert!((swd - 2.0 / 2f64.sqrt()).abs() < 0.03, "{swd}");
    }

    #[test]
    fn density_is_a_normalised_blur_centred_on_the_points() {
        let grid = Grid::new(DVec2::ZERO, 1.0, 9, 9);
        let mut d = Vec::new();
        density_on_grid(&[DVec2::new(4.5, 4.5)], &grid, 1.0, &mut d);
        assert!((d.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        // Peak at the centre pixel (4, 4); its right neighbour is e^−½ of it.
        assert!((d[4 * 9 + 5] / d[4 * 9 + 4] - (-0.5f64).exp()).abs() < 1e-12);
        density_on_grid(&[DVec2::new(50.0, 0.0)], &grid, 1.0, &mut d);
        assert!(d.iter().all(|v| *v == 0.0));
    }

    #[test]
    fn min_ade_fde_take_the_best_candidate_each() {
        let truth = [DVec2::new(1.0, 0.0), DVec2::new(2.0, 0.0)];
        let near_end = vec![DVec2::new(1.0, 2.0), DVec2::new(2.0, 0.5)]; // ADE 1.25, FDE 0.5
        let near_all = vec![DVec2::new(1.0, 1.0), DVec2::new(2.0, 1.0)]; // ADE 1, FDE 1
        assert_eq!(min_ade_fde(&[near_end, near_all], &truth), (1.0, 0.5));
    }
}
