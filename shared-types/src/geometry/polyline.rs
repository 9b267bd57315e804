//! Nearest points on segments and polylines (reference paths): where a point lies along a path
//! and on which side of it.

use glam::DVec2;

/// Segments shorter than this are skipped by [`closest_on_polyline`] (no direction), m.
const MIN_SEGMENT_M: f64 = 1e-9;

/// The point of the segment [a, b] closest to q (a itself for a degenerate segment).
pub fn closest_on_segment(q: DVec2, a: DVec2, b: DVec2) -> DVec2 {
    let ab = b - a;
    let l2 = ab.length_squared();
    if l2 < 1e-16 {
        return a;
    }
    a + ab * ((q - a).dot(ab) / l2).clamp(0.0, 1.0)
}

/// How [`closest_on_polyline`] treats the polyline's two ends.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ends {
    /// The polyline ends at its first and last points.
    Clamped,
    /// The first and last segments run on as lines beyond the ends, so that a point just
    /// behind the start or past the end still has a foot that moves with it.
    Extended,
}

/// Where a point lies along a polyline: its foot (the nearest point), the segment holding it,
/// the arc length there and the segment's direction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PolylineFoot {
    /// Index i of the segment [points\[i\], points\[i + 1\]] that holds the foot.
    pub segment: usize,
    /// Arc length of the foot from the first point, m (with [`Ends::Extended`] negative before
    /// the start and beyond the total length after the end). Skipped segments add nothing.
    pub s: f64,
    /// The foot.
    pub at: DVec2,
    /// Unit direction of travel along the segment.
    pub tangent: DVec2,
}

impl PolylineFoot {
    /// The signed distance of `q` from the polyline across this foot's segment, positive to
    /// the left of the direction of travel.
    pub fn left_offset(&self, q: DVec2) -> f64 {
        (q - self.at).dot(self.tangent.perp())
    }
}

/// The foot of `q` on the polyline `points`: on the segment nearest to q (the first of equally
/// near ones), segments shorter than 1 nm skipped. `None` with fewer than two points or no
/// segment long enough.
pub fn closest_on_polyline(points: &[DVec2], q: DVec2, ends: Ends) -> Option<PolylineFoot> {
    let mut best: Option<(f64, PolylineFoot)> = None;
    let mut s0 = 0.0;
    let last = points.len().checked_sub(2)?;
    let extended = ends == Ends::Extended;
    for (i, w) in points.windows(2).enumerate() {
        let (a, b) = (w[0], w[1]);
        let len = a.distance(b);
        if len < MIN_SEGMENT_M {
            continue;
        }
        let tangent = (b - a) / len;
        let mut t = (q - a).dot(tangent);
        if i != 0 || !extended {
            t = t.max(0.0);
        }
        if i != last || !extended {
            t = t.min(len);
        }
        let at = a + t * tangent;
        let d = at.distance_squared(q);
        if best.as_ref().is_none_or(|(bd, _)| d < *bd) {
            let foot = PolylineFoot {
                segment: i,
                s: s0 + t,
                at,
                tangent,
            };
            best = Some((d, foot));
        }
        s0 += len;
    }
    best.map(|(_, f)| f)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// (0, 0) → (2, 0) → (2, 2): east, then north.
    fn corner() -> [DVec2; 3] {
        [DVec2::ZERO, DVec2::new(2.0, 0.0), DVec2::new(2.0, 2.0)]
    }

    #[test]
    fn closest_on_segment_clamps_to_the_ends() {
        let (a, b) = (DVec2::ZERO, DVec2::new(4.0, 0.0));
        assert_eq!(
            closest_on_segment(DVec2::new(1.0, 3.0), a, b),
            DVec2::new(1.0, 0.0)
        );
        assert_eq!(closest_on_segment(DVec2::new(-2.0, 1.0), a, b), a);
        assert_eq!(closest_on_segment(DVec2::new(7.0, -1.0), a, b), b);
        assert_eq!(closest_on_segment(DVec2::ONE, a, a), a);
    }

    #[test]
    fn the_foot_is_on_the_nearest_segment_with_its_arc_length_and_side() {
        // (1, 0.5): 0.5 above the first leg, 1 from the second → first leg, s = 1, left.
        let q = DVec2::new(1.0, 0.5);
        let f = closest_on_polyline(&corner(), q, Ends::Clamped).unwrap();
        assert_eq!(
            (f.segment, f.s, f.at, f.tangent),
            (0, 1.0, DVec2::X, DVec2::X)
        );
        assert_eq!(f.left_offset(q), 0.5);
        // (2.5, 1.5): 0.5 right of the northbound leg, 1.5 up it → s = 2 + 1.5.
        let q = DVec2::new(2.5, 1.5);
        let f = closest_on_polyline(&corner(), q, Ends::Clamped).unwrap();
        assert_eq!((f.segment, f.s, f.tangent), (1, 3.5, DVec2::Y));
        assert_eq!(f.left_offset(q), -0.5);
    }

    #[test]
    fn extended_ends_run_on_past_the_first_and_last_points() {
        let q = DVec2::new(-1.0, 0.3);
        let clamped = closest_on_polyline(&corner(), q, Ends::Clamped).unwrap();
        assert_eq!((clamped.s, clamped.at), (0.0, DVec2::ZERO));
        let extended = closest_on_polyline(&corner(), q, Ends::Extended).unwrap();
        assert_eq!((extended.s, extended.at), (-1.0, DVec2::new(-1.0, 0.0)));
        assert_eq!(extended.left_offset(q), 0.3);
        // Past the end: 1 m beyond (2, 2) on the northbound line, total length 4 → s = 5.
        let f = closest_on_polyline(&corner(), DVec2::new(2.0, 3.0), Ends::Extended).unwrap();
        assert_eq!((f.segment, f.s), (1, 5.0));
    }

    #[test]
    fn degenerate_polylines_have_no_foot_and_repeated_points_are_skipped() {
        assert_eq!(
            closest_on_polyline(&[DVec2::ONE], DVec2::ZERO, Ends::Clamped),
            None
        );
        assert_eq!(
            closest_on_polyline(&[DVec2::ONE, DVec2::ONE], DVec2::ZERO, Ends::Clamped),
            None
        );
        // A repeated point: the segment after it is index 1, and s counts only real lengths.
        let pts = [DVec2::ZERO, DVec2::ZERO, DVec2::new(3.0, 0.0)];
        let f = closest_on_polyline(&pts, DVec2::new(2.0, -1.0), Ends::Clamped).unwrap();
        assert_eq!(
            (f.segment, f.s, f.left_offset(DVec2::new(2.0, -1.0))),
            (1, 2.0, -1.0)
        );
    }
}
