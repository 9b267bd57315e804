//! Network output → probability map → samples (reference §6.3, "Output → probability map").
//!
//! Each model kind has the authors' conversion; `threshold_ratio` (config, default 0.01) is
//! their cut: PELU cells below 1 % of the maximum are dropped, energy cells above
//! `max − 1 %·(max − min)` are. The maps stay in the network's layout (row 0 at the top).

use super::model::OutputKind;
use fonav_shared_types::raster::Grid;
use glam::DVec2;
use rand::Rng;

/// Turns one output map `p` into its probability map in place; it then sums to 1. A map with no
/// usable cell (all NaN, say) becomes all zero, which samples nothing.
pub fn to_probability_in_place(kind: OutputKind, p: &mut [f32], threshold_ratio: f64) {
    let (lo, hi) = p
        .iter()
        .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    let ratio = threshold_ratio as f32;
    match kind {
        OutputKind::Pelu => {
            let thr = ratio * hi;
            for v in p.iter_mut() {
                *v = if *v >= thr { *v } else { 0.0 };
            }
        }
        OutputKind::Logits => {
            for v in p.iter_mut() {
                *v = 1.0 / (1.0 + (-*v).exp());
            }
        }
        OutputKind::Energy | OutputKind::ScaledEnergy => {
            let thr = hi - ratio * (hi - lo);
            // NLL models' energies are rescaled so that the minimum sits at −10 (the authors'
            // E / (0.1·|min E|)); exp is taken relative to the minimum for range.
            let scale = if kind == OutputKind::ScaledEnergy {
                1.0 / (0.1 * lo.abs()).max(f32::MIN_POSITIVE)
            } else {
                1.0
            };
            for v in p.iter_mut() {
                *v = if *v <= thr {
                    (-(*v - lo) * scale).exp()
                } else {
                    0.0
                };
            }
        }
    }
    let total: f64 = p.iter().map(|&v| f64::from(v)).sum();
    if total.is_finite() && total > 0.0 {
        let inv = (1.0 / total) as f32;
        p.iter_mut().for_each(|v| *v *= inv);
    } else {
        p.fill(0.0);
    }
}

/// Writes the probability map of one output map `e` into `p` (same length); see
/// [`to_probability_in_place`].
pub fn to_probability(kind: OutputKind, e: &[f32], p: &mut [f32], threshold_ratio: f64) {
    debug_assert_eq!(e.len(), p.len());
    p.copy_from_slice(e);
    to_probability_in_place(kind, p, threshold_ratio);
}

/// Draws `n` pixel-centre samples from `p` on `grid` (with replacement, like the authors'
/// `torch.multinomial`), appending world positions to `out`. `cdf` is scratch space.
pub fn sample(
    p: &[f32],
    grid: &Grid,
    n: usize,
    rng: &mut impl Rng,
    cdf: &mut Vec<f64>,
    out: &mut Vec<DVec2>,
) {
    cdf.clear();
    let mut acc = 0.0f64;
    cdf.extend(p.iter().map(|&v| {
        acc += f64::from(v);
        acc
    }));
    if acc.is_nan() || acc <= 0.0 {
        return;
    }
    for _ in 0..n {
        let u = rng.random::<f64>() * acc;
        // First cell whose cumulative mass exceeds u: zero-probability cells are never chosen.
        let i = cdf.partition_point(|&c| c <= u).min(p.len() - 1);
        out.push(grid.pixel_centre(i % grid.width, i / grid.width));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn pelu_maps_drop_cells_below_one_percent_of_the_maximum() {
        let e = [10.0, 0.05, 0.2, 0.0999];
        let mut p = [0.0; 4];
        to_probability(OutputKind::Pelu, &e, &mut p, 0.01);
        // 0.05 and 0.0999 are below 0.1 = 1 % of 10; the rest keep their ratio 10 : 0.2.
        assert_eq!(p[1], 0.0);
        assert_eq!(p[3], 0.0);
        assert!((p[0] - 10.0 / 10.2).abs() < 1e-6 && (p[2] - 0.2 / 10.2).abs() < 1e-6);
    }

    #[test]
    fn energy_maps_are_boltzmann_and_nll_rescales_by_the_minimum() {
        let e = [-2.0, -1.0, 5.0];
        let mut p = [0.0; 3];
        to_probability(OutputKind::Energy, &e, &mut p, 0.01);
        // thr = 5 − 0.07: the max cell goes; P ∝ e^0 : e^−1.
        let z = 1.0 + (-1.0f32).exp();
        assert!((p[0] - 1.0 / z).abs() < 1e-6 && p[2] == 0.0);
        to_probability(OutputKind::ScaledEnergy, &e, &mut p, 0.01);
        // E / (0.1·2): −10 and −5, so P ∝ 1 : e^−5.
        let z = 1.0 + (-5.0f32).exp();
        assert!((p[0] - 1.0 / z).abs() < 1e-6);
        to_probability(OutputKind::Logits, &[0.0, 0.0], &mut p[..2], 0.01);
        assert_eq!(p[..2], [0.5, 0.5]);
        to_probability(OutputKind::Pelu, &[f32::NAN; 3], &mut p, 0.01);
        assert_eq!(p, [0.0; 3]);
    }

    #[test]
    fn samples_land_only_on_cells_with_mass_in_proportion() {
        // 2×2 grid at 1 m/px with its corner at the origin: cell 1 (top right) has ¾ of the
        // mass, cell 2 (bottom left) ¼.
        let grid = Grid::new(DVec2::ZERO, 1.0, 2, 2);
        let p = [0.0, 0.75, 0.25, 0.0];
        let (mut cdf, mut out) = (Vec::new(), Vec::new());
        sample(
            &p,
            &grid,
            4000,
            &mut ChaCha8Rng::seed_from_u64(1),
            &mut cdf,
            &mut out,
        );
        let top_right = out.iter().filter(|s| **s == DVec2::new(1.5, 1.5)).count();
        let bottom_left = out.iter().filter(|s| **s == DVec2::new(0.5, 0.5)).count();
        assert_eq!(top_right + bottom_left, 4000);
        // 3000 ± 3σ (σ ≈ 27).
        assert!((2918..=3082).contains(&top_right), "{top_right}");
        out.clear();
        sample(
            &[0.0; 4],
            &grid,
            5,
            &mut ChaCha8Rng::seed_from_u64(1),
            &mut cdf,
            &mut out,
        );
        assert!(out.is_empty());
    }
}
