//! Gaussian fitting of clusters: mean, population covariance (ddof 0, as `np.std` in the
//! authors' code) and the enlarged ellipse the MPC avoids.

use fonav_rt_config::CovarianceModel;
use fonav_shared_types::Ellipse;
use glam::DVec2;

use crate::dbscan::NOISE;

/// Sample count, mean and population covariance of one cluster.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Moments {
    /// Number of points.
    pub count: usize,
    /// Mean position.
    pub mean: DVec2,
    /// Population variance of x.
    pub var_x: f64,
    /// Population covariance of x and y.
    pub cov_xy: f64,
    /// Population variance of y.
    pub var_y: f64,
}

impl Moments {
    /// Moments of a plain set of points (`None` if it is empty).
    pub fn of(points: &[DVec2]) -> Option<Self> {
        let mut out = [Moments::default()];
        let labels = std::iter::repeat_n(0, points.len());
        accumulate(points, labels, &mut out);
        (out[0].count > 0).then_some(out[0])
    }

    /// The ellipse `k_sigma` standard deviations wide plus `radius` on every semi-axis, so that
    /// a cluster of one point (or of coincident points) still is a person-sized disc.
    ///
    /// `Full` uses the principal axes of the covariance: semi-axes `(k·√λ₁ + r, k·√λ₂ + r)` with
    /// λ₁ ≥ λ₂ and `angle` the direction of the first, in (−π/2, π/2]. `AxisAligned` is the
    /// authors' fit: per-axis standard deviations, angle 0.
    pub fn ellipse(
        &self,
        model: CovarianceModel,
        k_sigma: f64,
        radius: f64,
        weight: f64,
    ) -> Ellipse {
        let (sigma, angle) = match model {
            CovarianceModel::AxisAligned => (
                DVec2::new(self.var_x, self.var_y).max(DVec2::ZERO).sqrt(),
                0.0,
            ),
            CovarianceModel::Full => {
                let half_diff = 0.5 * (self.var_x - self.var_y);
                let mid = 0.5 * (self.var_x + self.var_y);
                let r = half_diff.hypot(self.cov_xy);
                // Rounding can push the minor eigenvalue of a degenerate (line) cluster just
                // below zero; the clamp keeps √ real.
                let l1 = (mid + r).max(0.0);
                let l2 = (mid - r).max(0.0);
                // atan2(0, 0) = 0: an isotropic cluster gets angle 0, not an arbitrary one.
                let angle = 0.5 * self.cov_xy.atan2(half_diff);
                (DVec2::new(l1.sqrt(), l2.sqrt()), angle)
            }
        };
        Ellipse {
            centre: self.mean,
            semi_axes: k_sigma * sigma + DVec2::splat(radius),
            angle,
            weight,
        }
    }
}

/// Moments of every cluster in one go: `out[c]` receives the points whose label is `c`; points
/// labelled [`NOISE`] (or beyond `out.len()`) are skipped.
///
/// Two passes (mean first, then centred products) because the naive `E[x²] − E[x]²` loses all
/// precision for samples a few centimetres apart at world coordinates of tens of metres.
pub fn accumulate(
    points: &[DVec2],
    labels: impl Iterator<Item = u32> + Clone,
    out: &mut [Moments],
) {
    out.fill(Moments::default());
    for (p, l) in points.iter().zip(labels.clone()) {
        if let Some(m) = slot(out, l) {
            m.count += 1;
            m.mean += *p;
        }
    }
    for m in out.iter_mut().filter(|m| m.count > 0) {
        m.mean /= m.count as f64;
    }
    for (p, l) in points.iter().zip(labels) {
        if let Some(m) = slot(out, l) {
            let d = *p - m.mean;
            m.var_x += d.x * d.x;
            m.cov_xy += d.x * d.y;
            m.var_y += d.y * d.y;
        }
    }
    for m in out.iter_mut().filter(|m| m.count > 0) {
        let n = m.count as f64;
        m.var_x /= n;
        m.cov_xy /= n;
        m.var_y /= n;
    }
}

fn slot(out: &mut [Moments], label: u32) -> Option<&mut Moments> {
    if label == NOISE {
        None
    } else {
        out.get_mut(label as usize)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_4;

    #[test]
    fn square_cluster_has_sigma_equal_to_its_half_side() {
        // Corners c ± (a, ±a): every |x − x̄| = a, so σx = σy = a and the covariance is 0.
        let c = DVec2::new(3.0, -2.0);
        let a = 0.125;
        let pts = [
            c + DVec2::new(a, a),
            c + DVec2::new(-a, a),
            c + DVec2::new(a, -a),
            c + DVec2::new(-a, -a),
        ];
        let m = Moments::of(&pts).unwrap();
        assert_eq!(m.count, 4);
        assert!((m.mean - c).length() < 1e-15);
        assert!((m.var_x - a * a).abs() < 1e-15 && (m.var_y - a * a).abs() < 1e-15);
        assert!(m.cov_xy.abs() < 1e-15);
        for model in [CovarianceModel::Full, CovarianceModel::AxisAligned] {
            let e = m.ellipse(model, 3.0, 0.2, 1.0);
            // 3 · 0.125 + 0.2 = 0.575
            assert!(
                (e.semi_axes - DVec2::splat(0.575)).abs().max_element() < 1e-12,
                "{model:?}: {e:?}"
            );
            assert_eq!(e.angle, 0.0);
        }
    }

    #[test]
    fn diagonal_line_rotates_only_the_full_model() {
        let pts: Vec<DVec2> = (0..11).map(|i| DVec2::splat(0.1 * i as f64)).collect();
        let m = Moments::of(&pts).unwrap();
        let full = m.ellipse(CovarianceModel::Full, 3.0, 0.2, 1.0);
        assert!((full.angle - FRAC_PI_4).abs() < 1e-12);
        assert!(full.semi_axes.x > full.semi_axes.y);
        // A line has no spread across itself: the minor semi-axis is the radius alone.
        assert!((full.semi_axes.y - 0.2).abs() < 1e-6);
        let axis = m.ellipse(CovarianceModel::AxisAligned, 3.0, 0.2, 1.0);
        assert_eq!(axis.angle, 0.0);
        assert!((axis.semi_axes.x - axis.semi_axes.y).abs() < 1e-12);
        // Full's major axis holds both per-axis variances: σ₁ = √2 · σx.
        let sx = (axis.semi_axes.x - 0.2) / 3.0;
        assert!(((full.semi_axes.x - 0.2) / 3.0 - 2f64.sqrt() * sx).abs() < 1e-12);
    }

    #[test]
    fn noise_and_unknown_labels_are_skipped() {
        let pts = [DVec2::ZERO, DVec2::X, DVec2::new(9.0, 9.0), DVec2::Y];
        let labels = [0, 0, NOISE, 7];
        let mut out = [Moments::default()];
        accumulate(&pts, labels.into_iter(), &mut out);
        assert_eq!(out[0].count, 2);
        assert_eq!(out[0].mean, DVec2::new(0.5, 0.0));
        assert!((out[0].var_x - 0.25).abs() < 1e-15);
    }
}
