//! Gap acceptance where someone crosses: a walker whose constant-velocity path crosses the
//! reference ahead, and who will be there while the robot would be, is let by — the reference
//! stops `yield_gap_m` short of their path. Someone walking along the route (head-on, ahead or
//! behind) is not crossing; the keep-aside lane passes them. A robot that can no longer stop
//! before the crossing goes on (standing in the walker's path is the worst place to be).

use crate::neighbours::Walker;
use crate::reference::LocalReference;
use fonav_shared_types::geometry::closest_on_segment;
use glam::DVec2;

/// A walker whose path meets the reference at less than this angle walks along it, not across.
const ALONG_COS: f64 = std::f64::consts::FRAC_1_SQRT_2;
/// Slower than this a person is not walking anywhere (the standing detour's business), m/s.
const WALKING_M_S: f64 = 0.2;

/// What the gap acceptance needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Crossing {
    /// Centre distance at which robot and walker touch, plus the hard margin, m.
    pub contact: f64,
    /// Stop this far before the walker's path, m.
    pub gap: f64,
    /// The robot's and the walker's times at the crossing must be this far apart, s.
    pub margin_s: f64,
    /// How far along their velocity a walker's path is taken, s (the horizon).
    pub horizon_s: f64,
    /// The robot's braking deceleration, m/s² (> 0).
    pub braking: f64,
}

/// The arc length along `local` at which the robot should stop to let a crossing walker by,
/// or `None` when nobody needs letting by (or it can no longer stop in time). `speed` is the
/// robot's speed now.
pub fn yield_point(
    local: &LocalReference,
    walkers: &[Walker],
    speed: f64,
    c: &Crossing,
) -> Option<f64> {
    let pts = &local.points;
    if pts.len() < 2 || local.v_ref <= 0.0 {
        return None;
    }
    let mut stop: Option<f64> = None;
    for w in walkers {
        let vw = w.velocity.length();
        if vw < WALKING_M_S {
            continue;
        }
        let Some((j, s)) = first_on_path(pts, w, c.horizon_s, c.contact) else {
            continue;
        };
        // The first point of the reference on their path: are they crossing it?
        let (a, b) = (pts[j.saturating_sub(1)], pts[(j + 1).min(pts.len() - 1)]);
        let Some(t) = (b - a).try_normalize() else {
            continue;
        };
        if (t.dot(w.velocity) / vw).abs() > ALONG_COS {
            continue;
        }
        let Some((t1, t2)) = occupancy(w, pts[j], c.contact) else {
            continue;
        };
        // At the reference speed the robot is within contact of the point over [in, out].
        let (r_in, r_out) = ((s - c.contact) / local.v_ref, (s + c.contact) / local.v_ref);
        let conflict = r_in < t2 + c.margin_s && r_out > t1 - c.margin_s;
        let at = s - c.contact - c.gap;
        let can_stop = at >= speed * speed / (2.0 * c.braking);
        if conflict && can_stop {
            stop = Some(stop.map_or(at, |x: f64| x.min(at)));
        }
    }
    stop.map(|x| x.max(0.0))
}

/// The first point of `points` within `contact` of walker `w`'s constant-velocity path over
/// `horizon_s`: its index and arc length along the points.
pub(crate) fn first_on_path(
    points: &[DVec2],
    w: &Walker,
    horizon_s: f64,
    contact: f64,
) -> Option<(usize, f64)> {
    let end = w.at(horizon_s);
    let mut s = 0.0;
    for (j, &q) in points.iter().enumerate() {
        if j > 0 {
            s += q.distance(points[j - 1]);
        }
        if closest_on_segment(q, w.position, end).distance(q) < contact {
            return Some((j, s));
        }
    }
    None
}

/// When walker `w` is within `r` of `q`: the times (≥ 0) of entering and leaving.
fn occupancy(w: &Walker, q: DVec2, r: f64) -> Option<(f64, f64)> {
    let d = w.position - q;
    let (a, b, cc) = (
        w.velocity.length_squared(),
        2.0 * w.velocity.dot(d),
        d.length_squared() - r * r,
    );
    let disc = b * b - 4.0 * a * cc;
    if a <= 0.0 || disc < 0.0 {
        return None;
    }
    let root = disc.sqrt();
    let (t1, t2) = ((-b - root) / (2.0 * a), (-b + root) / (2.0 * a));
    (t2 >= 0.0).then_some((t1.max(0.0), t2))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn straight() -> LocalReference {
        LocalReference {
            points: (0..=20).map(|k| DVec2::new(0.24 * k as f64, 0.0)).collect(),
            final_heading: 0.0,
            v_ref: 1.2,
        }
    }

    const C: Crossing = Crossing {
        contact: 0.55,
        gap: 1.0,
        margin_s: 1.0,
        horizon_s: 4.0,
        braking: 1.0,
    };

    #[test]
    fn a_walker_who_reaches_the_crossing_with_the_robot_is_let_by() {
        // Crossing at x = 3 from 2 m to the side at 1 m/s. The first reference point within
        // 0.55 m of their path is x = 2.64; they are within 0.55 m of it over [1.58, 2.42] s,
        // the robot at 1.2 m/s over [2.09 / 1.2, 3.19 / 1.2] = [1.74, 2.66] s. Conflict: stop
        // at 2.64 − 0.55 − 1.0 = 1.09 m, reachable from 0.8 m/s (0.32 m to stop).
        let w = Walker {
            position: DVec2::new(3.0, -2.0),
            velocity: DVec2::new(0.0, 1.0),
        };
        let at = yield_point(&straight(), &[w], 0.8, &C).expect("yields");
        assert!((at - 1.09).abs() < 1e-9, "{at}");
    }

    #[test]
    fn one_who_is_long_past_or_far_off_is_not() {
        // 6 m to the side at 1 m/s: their 4 s path ends 2 m short of the reference.
        let late = Walker {
            position: DVec2::new(3.0, -6.0),
            velocity: DVec2::new(0.0, 1.0),
        };
        assert_eq!(yield_point(&straight(), &[late], 0.8, &C), None);
        // Walking head-on along the reference: not a crosser.
        let head_on = Walker {
            position: DVec2::new(4.0, 0.1),
            velocity: DVec2::new(-1.0, 0.0),
        };
        assert_eq!(yield_point(&straight(), &[head_on], 0.8, &C), None);
    }

    #[test]
    fn a_robot_too_fast_to_stop_before_the_crossing_goes_on() {
        // The first case at 1.5 m/s: stopping needs 1.125 m, more than the 1.09 m left.
        let w = Walker {
            position: DVec2::new(3.0, -2.0),
            velocity: DVec2::new(0.0, 1.0),
        };
        assert_eq!(yield_point(&straight(), &[w], 1.5, &C), None);
    }
}
