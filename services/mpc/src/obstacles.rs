//! Obstacles as half-planes around the previous iterate: the convex pieces each SCP iteration
//! hands to Clarabel (ARCHITECTURE: "each obstacle as a half-plane around the previous iterate").

use fonav_shared_types::geometry::closest_on_segment;
use fonav_shared_types::{Ellipse, Polygon};
use glam::DVec2;

/// The constraint nᵀp ≥ d on a planned position p, with the iterate's current signed distance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HalfPlane {
    /// Unit normal pointing to the free side.
    pub n: DVec2,
    /// Offset: nᵀp ≥ d keeps p out.
    pub d: f64,
    /// nᵀp̄ − d at the iterate (negative = inside).
    pub gap: f64,
}

impl HalfPlane {
    fn new(n: DVec2, on_boundary: DVec2, p_bar: DVec2) -> Self {
        let d = n.dot(on_boundary);
        Self {
            n,
            d,
            gap: n.dot(p_bar) - d,
        }
    }
}

/// Tangent half-plane of an ellipse grown by `extra` on each semi-axis, at the boundary point on
/// the ray from its centre through p̄ (the ray is well defined even when p̄ is inside).
pub fn ellipse(e: &Ellipse, extra: f64, p_bar: DVec2, fallback_dir: DVec2) -> HalfPlane {
    let (a, b) = (e.semi_axes.x + extra, e.semi_axes.y + extra);
    let (s, c) = e.angle.sin_cos();
    let rel = p_bar - e.centre;
    // Into the ellipse's frame, then scaled so the ellipse is the unit circle.
    let local = DVec2::new(c * rel.x + s * rel.y, -s * rel.x + c * rel.y);
    let mut dir = DVec2::new(local.x / a, local.y / b);
    if dir.length_squared() < 1e-18 {
        let f = DVec2::new(
            c * fallback_dir.x + s * fallback_dir.y,
            -s * fallback_dir.x + c * fallback_dir.y,
        );
        dir = if f.length_squared() > 0.0 {
            f
        } else {
            DVec2::X
        };
    }
    let dir = dir.normalize();
    let q_local = DVec2::new(a * dir.x, b * dir.y);
    let n_local = DVec2::new(q_local.x / (a * a), q_local.y / (b * b)).normalize();
    let to_world = |v: DVec2| DVec2::new(c * v.x - s * v.y, s * v.x + c * v.y);
    HalfPlane::new(to_world(n_local), e.centre + to_world(q_local), p_bar)
}

/// The tangent half-plane of an ellipse (grown by `extra`) with a given outward unit normal `n`:
/// nᵀp ≥ nᵀc + √((a·nᵀe₁)² + (b·nᵀe₂)²), the ellipse's support function.
pub fn ellipse_with_normal(e: &Ellipse, extra: f64, n: DVec2, p_bar: DVec2) -> HalfPlane {
    let (a, b) = (e.semi_axes.x + extra, e.semi_axes.y + extra);
    let (s, c) = e.angle.sin_cos();
    let (e1, e2) = (DVec2::new(c, s), DVec2::new(-s, c));
    let d = n.dot(e.centre) + ((a * n.dot(e1)).powi(2) + (b * n.dot(e2)).powi(2)).sqrt();
    HalfPlane {
        n,
        d,
        gap: n.dot(p_bar) - d,
    }
}

/// Separating half-plane of a disc (another robot): nᵀp ≥ nᵀc + radius.
pub fn disc(centre: DVec2, radius: f64, p_bar: DVec2, fallback_dir: DVec2) -> HalfPlane {
    let rel = p_bar - centre;
    let n = if rel.length_squared() > 1e-18 {
        rel.normalize()
    } else {
        fallback_dir.normalize_or(DVec2::X)
    };
    HalfPlane::new(n, centre + radius * n, p_bar)
}

/// The closest point of a convex polygon's boundary to p: the nearest of its edges' closest
/// points. (parry's projection, behind `Polygon::closest_boundary_point`, allocates in its EPA
/// on every call from inside, and SCP's iterates often are inside the inflated polygons.)
fn closest_boundary_point(poly: &Polygon, p: DVec2) -> DVec2 {
    let v = poly.vertices();
    (0..v.len())
        .map(|i| closest_on_segment(p, v[i], v[(i + 1) % v.len()]))
        .min_by(|a, b| a.distance_squared(p).total_cmp(&b.distance_squared(p)))
        .unwrap_or(p)
}

/// Supporting half-plane of a convex polygon facing p̄: through the polygon's closest boundary
/// point, normal towards p̄ (outwards through the nearest face when p̄ is inside).
pub fn polygon(poly: &Polygon, p_bar: DVec2) -> HalfPlane {
    let q = closest_boundary_point(poly, p_bar);
    let inside = poly.contains(p_bar);
    let rel = if inside { q - p_bar } else { p_bar - q };
    let n = if rel.length_squared() > 1e-18 {
        rel.normalize()
    } else {
        // On the boundary: the outward normal of the face it lies on.
        let v = poly.vertices();
        let (mut best, mut best_d) = (DVec2::X, f64::INFINITY);
        for (i, n) in poly.normals().iter().enumerate() {
            let d = (n.dot(p_bar - v[i])).abs();
            if d < best_d {
                best_d = d;
                best = *n;
            }
        }
        best
    };
    HalfPlane::new(n, q, p_bar)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circle_tangent_by_hand() {
        let e = Ellipse {
            centre: DVec2::new(1.0, 0.0),
            semi_axes: DVec2::splat(0.5),
            angle: 0.0,
            weight: 1.0,
        };
        // p̄ at (3, 0): tangent at (1 + 0.5 + 0.5, 0) with normal +x; gap 1.
        let h = ellipse(&e, 0.5, DVec2::new(3.0, 0.0), DVec2::X);
        assert!(
            (h.n - DVec2::X).length() < 1e-12
                && (h.d - 2.0).abs() < 1e-12
                && (h.gap - 1.0).abs() < 1e-12
        );
        // Inside: same plane, negative gap.
        let h = ellipse(&e, 0.5, DVec2::new(1.5, 0.0), DVec2::X);
        assert!((h.gap + 0.5).abs() < 1e-12);
    }

    #[test]
    fn rotated_ellipse_normal_is_rotated() {
        // Long axis (2) along 90°: a point straight above meets it at (0, 2 + 0) with normal +y.
        let e = Ellipse {
            centre: DVec2::ZERO,
            semi_axes: DVec2::new(2.0, 1.0),
            angle: std::f64::consts::FRAC_PI_2,
            weight: 1.0,
        };
        let h = ellipse(&e, 0.0, DVec2::new(0.0, 5.0), DVec2::X);
        assert!((h.n - DVec2::Y).length() < 1e-9, "{}", h.n);
        assert!((h.d - 2.0).abs() < 1e-9 && (h.gap - 3.0).abs() < 1e-9);
    }

    #[test]
    fn support_function_tangent_of_a_rotated_ellipse() {
        // Semi-axes 2 (along 90°) and 1: along +x the support is b = 1, along +y it is a = 2.
        let e = Ellipse {
            centre: DVec2::new(1.0, 1.0),
            semi_axes: DVec2::new(2.0, 1.0),
            angle: std::f64::consts::FRAC_PI_2,
            weight: 1.0,
        };
        assert!((ellipse_with_normal(&e, 0.0, DVec2::X, DVec2::ZERO).d - 2.0).abs() < 1e-12);
        assert!((ellipse_with_normal(&e, 0.0, DVec2::Y, DVec2::ZERO).d - 3.0).abs() < 1e-12);
        // It agrees with the ray construction where that one's normal is the same.
        let h = ellipse(&e, 0.3, DVec2::new(1.0, 6.0), DVec2::X);
        let g = ellipse_with_normal(&e, 0.3, h.n, DVec2::new(1.0, 6.0));
        assert!((h.d - g.d).abs() < 1e-12 && (h.gap - g.gap).abs() < 1e-12);
    }

    #[test]
    fn the_closest_boundary_point_is_parrys() {
        let sq = Polygon::rectangle(DVec2::new(-1.0, 0.0), DVec2::new(2.0, 1.5)).unwrap();
        for p in [(0.3, 0.2), (1.9, 1.0), (-3.0, 4.0), (0.5, -0.7), (2.0, 0.7)] {
            let p = DVec2::from(p);
            let (ours, theirs) = (closest_boundary_point(&sq, p), sq.closest_boundary_point(p));
            assert!((ours - theirs).length() < 1e-9, "{p}: {ours} vs {theirs}");
        }
    }

    #[test]
    fn polygon_face_inside_and_out() {
        let sq = Polygon::rectangle(DVec2::ZERO, DVec2::ONE).unwrap();
        let h = polygon(&sq, DVec2::new(1.5, 0.5));
        assert!(
            (h.n - DVec2::X).length() < 1e-12
                && (h.d - 1.0).abs() < 1e-12
                && (h.gap - 0.5).abs() < 1e-12
        );
        let h = polygon(&sq, DVec2::new(0.9, 0.5));
        assert!((h.n - DVec2::X).length() < 1e-12 && (h.gap + 0.1).abs() < 1e-12);
        let h = disc(DVec2::ZERO, 1.0, DVec2::new(0.0, 3.0), DVec2::X);
        assert!((h.n - DVec2::Y).length() < 1e-12 && (h.gap - 2.0).abs() < 1e-12);
    }
}
