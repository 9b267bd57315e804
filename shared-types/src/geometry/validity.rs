//! The checks behind [`Polygon::new`](super::Polygon::new): repeated vertices, collinearity,
//! convexity, and — for a refusal — which edges cross or which vertex turns the wrong way.

use super::GeometryError;
use glam::DVec2;

/// The vertices without consecutive repeats and without a closing copy of the first, each with
/// its index in `vertices`.
pub(super) fn dedup_closed(vertices: &[DVec2]) -> Vec<(usize, DVec2)> {
    let mut out: Vec<(usize, DVec2)> = Vec::with_capacity(vertices.len());
    for (i, v) in vertices.iter().enumerate() {
        if out
            .last()
            .is_none_or(|(_, l)| l.distance_squared(*v) > 1e-18)
        {
            out.push((i, *v));
        }
    }
    while out.len() > 1 && out[0].1.distance_squared(out[out.len() - 1].1) <= 1e-18 {
        out.pop();
    }
    out
}

pub(super) fn signed_area(pts: &[DVec2]) -> f64 {
    let n = pts.len();
    (0..n)
        .map(|i| pts[i].perp_dot(pts[(i + 1) % n]))
        .sum::<f64>()
        * 0.5
}

/// True when every point lies on the line through the first point and the one farthest from it.
pub(super) fn all_on_one_line(pts: &[DVec2]) -> bool {
    let p0 = pts[0];
    let far = pts.iter().copied().fold(p0, |f, p| {
        if p.distance_squared(p0) > f.distance_squared(p0) {
            p
        } else {
            f
        }
    });
    let d = far - p0;
    pts.iter()
        .all(|p| (d.perp_dot(*p - p0) * 0.5).abs() < 1e-12)
}

/// Every turn goes the way of `orientation` (+1 counter-clockwise, −1 clockwise) and the ring
/// winds once around: rules out concave and self-intersecting rings.
pub(super) fn is_strictly_convex(pts: &[DVec2], orientation: f64) -> bool {
    let n = pts.len();
    let mut turning = 0.0;
    for i in 0..n {
        let e0 = pts[(i + 1) % n] - pts[i];
        let e1 = pts[(i + 2) % n] - pts[(i + 1) % n];
        let cross = orientation * e0.perp_dot(e1);
        if cross < -1e-12 {
            return false;
        }
        turning += cross.atan2(e0.dot(e1));
    }
    (turning - std::f64::consts::TAU).abs() < 1e-6
}

/// Why a ring that failed [`is_strictly_convex`] is not convex: two crossing edges, else the
/// first vertex that turns against `orientation`; `None` if neither is found (no area).
/// `index` maps positions in `pts` to the caller's vertex indices.
pub(super) fn why_not_convex(
    index: &[usize],
    pts: &[DVec2],
    orientation: f64,
) -> Option<GeometryError> {
    let n = pts.len();
    let edge = |i: usize| [index[i], index[(i + 1) % n]];
    for i in 0..n {
        // Skip the neighbours of edge i (i + 1, and n − 1 when i = 0): they share a vertex.
        for j in i + 2..n {
            if i == 0 && j == n - 1 {
                continue;
            }
            let (a, b) = (pts[i], pts[(i + 1) % n]);
            let (c, d) = (pts[j], pts[(j + 1) % n]);
            if segments_touch(a, b, c, d) {
                return Some(GeometryError::SelfIntersecting {
                    first: edge(i),
                    second: edge(j),
                });
            }
        }
    }
    if orientation == 0.0 {
        return None;
    }
    (0..n)
        .find(|&i| {
            let e0 = pts[(i + 1) % n] - pts[i];
            let e1 = pts[(i + 2) % n] - pts[(i + 1) % n];
            orientation * e0.perp_dot(e1) < -1e-12
        })
        .map(|i| GeometryError::NotConvex {
            vertex: index[(i + 1) % n],
        })
}

/// True when the closed segments `a–b` and `c–d` share at least one point.
fn segments_touch(a: DVec2, b: DVec2, c: DVec2, d: DVec2) -> bool {
    let side = |p: DVec2, q: DVec2, r: DVec2| (q - p).perp_dot(r - p);
    let within = |p: DVec2, q: DVec2, r: DVec2| {
        r.x >= p.x.min(q.x) && r.x <= p.x.max(q.x) && r.y >= p.y.min(q.y) && r.y <= p.y.max(q.y)
    };
    let (d1, d2) = (side(c, d, a), side(c, d, b));
    let (d3, d4) = (side(a, b, c), side(a, b, d));
    if d1 * d2 < 0.0 && d3 * d4 < 0.0 {
        return true;
    }
    (d1 == 0.0 && within(c, d, a))
        || (d2 == 0.0 && within(c, d, b))
        || (d3 == 0.0 && within(a, b, c))
        || (d4 == 0.0 && within(a, b, d))
}
