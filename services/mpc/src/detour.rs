//! Local detours of the reference around people standing on it.
//!
//! The MPC tracks a fixed reference path, and its obstacle terms are tangent half-planes at the
//! iterate, so a person who stands on the path pushes the robot straight back or towards the
//! wall nearest the robot. In a narrow corridor this is a deadlock: the robot waits in front of
//! someone who will never move (a person whose route has ended stands for good). Shifting the
//! local reference sideways, to a side that has room, turns the wait into a pass. People who
//! walk are left to the predicted ellipses: their space changes every tick.

use crate::neighbours::OWN_ELLIPSE_M;
use fonav_shared_types::geometry::{Ends, closest_on_polyline};
use fonav_shared_types::{ObstacleForecast, StaticMap};
use glam::DVec2;

/// Length over which the reference returns to the path on either side of the detour's flat part.
const RAMP_M: f64 = 1.5;
/// Offsets of less than this count as equal when choosing a side.
const OFFSET_TIE_M: f64 = 0.05;

/// A person standing still, as the detour sees them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Standing {
    /// Where they stand.
    pub centre: DVec2,
    /// The distance the reference keeps from `centre`, metres.
    pub clearance: f64,
}

/// The people standing at `standing` (see [`crate::neighbours::stands`]), each with the
/// clearance `extra` beyond the largest semi-axis of the forecast ellipses at their position
/// (at least their slot-0 circle).
pub fn standing_people(
    standing: &[DVec2],
    forecast: &ObstacleForecast,
    extra: f64,
) -> Vec<Standing> {
    standing
        .iter()
        .map(|&now| {
            let radius = forecast
                .slots
                .iter()
                .flatten()
                .filter(|e| e.centre.distance(now) < OWN_ELLIPSE_M)
                .map(|e| e.semi_axes.max_element())
                .fold(0.0, f64::max);
            Standing {
                centre: now,
                clearance: radius + extra,
            }
        })
        .collect()
}

/// How far `q` lies inside the obstacles of `map` (0 in free space or on an edge; infinite
/// outside the boundary).
fn depth(map: &StaticMap, q: DVec2) -> f64 {
    if !map.boundary.contains(q) {
        return f64::INFINITY;
    }
    map.obstacles
        .iter()
        .map(|o| -o.signed_distance(q))
        .fold(0.0, f64::max)
}

/// Moves the reference `points` sideways around every person in `people` it passes closer than
/// their clearance, on the side where the shifted path stays in `free` space (the map with its
/// obstacles inflated by the MPC's static margin). With room on both sides the smaller shift
/// wins, then the side the robot at `robot` is on, then its right. With room on neither the
/// reference is left as it is: the robot waits. Returns how many detours were made.
pub fn around_standing(
    points: &mut [DVec2],
    robot: DVec2,
    people: &[Standing],
    free: &StaticMap,
) -> usize {
    let mut made = 0;
    let mut shifted = Vec::new();
    for person in people {
        // The first and last segments extend the path, so a person just behind the robot or
        // just past the horizon still has a well-defined place along it.
        let Some(f) = closest_on_polyline(points, person.centre, Ends::Extended) else {
            break;
        };
        let normal = f.tangent.perp();
        let lateral = f.left_offset(person.centre);
        let r = person.clearance;
        if lateral.abs() >= r {
            continue;
        }
        let arcs: Vec<f64> = std::iter::once(0.0)
            .chain(points.windows(2).scan(0.0, |s, w| {
                *s += w[0].distance(w[1]);
                Some(*s)
            }))
            .collect();
        // Full offset within r of the person along the path, fading out over RAMP_M beyond.
        let weight = |s: f64| ((r + RAMP_M - (s - f.s).abs()) / RAMP_M).clamp(0.0, 1.0);
        // Shift only where the path runs along the person's stretch of it: moving the points of
        // a leg before a corner along that leg would cut the corner (and leave the docking
        // point behind on the old leg).
        let along: Vec<f64> = (0..points.len())
            .map(|k| {
                let (a, b) = if k + 1 < points.len() {
                    (points[k], points[k + 1])
                } else {
                    (points[k.saturating_sub(1)], points[k])
                };
                (b - a).normalize_or_zero().dot(f.tangent).max(0.0)
            })
            .collect();
        let fits = |offset: f64, out: &mut Vec<DVec2>| {
            let apex = f.at + offset * normal;
            if !free.is_free(apex) || !free.segment_clear(f.at, apex) {
                return false;
            }
            out.clear();
            out.extend(
                points
                    .iter()
                    .zip(&arcs)
                    .zip(&along)
                    .map(|((&p, &s), &a)| p + a * weight(s) * offset * normal),
            );
            // No moved point may end deeper in the inflated map than it was: a path already
            // inside it (a doorway tighter than the margin) may still detour, but not into a wall.
            out.iter()
                .zip(points.iter())
                .all(|(&q, &p)| q == p || depth(free, q) <= depth(free, p) + 1e-9)
        };
        let side_of_robot = (robot - person.centre).dot(normal);
        let mut sides = [lateral + r, lateral - r];
        // Smaller shift first; on a tie the robot's side, then the right (negative normal).
        sides.sort_by(|a, b| a.abs().total_cmp(&b.abs()));
        if (sides[0].abs() - sides[1].abs()).abs() < OFFSET_TIE_M {
            let prefer_left = side_of_robot > OFFSET_TIE_M;
            sides.sort_by_key(|o| (*o > 0.0) != prefer_left);
        }
        for offset in sides {
            if fits(offset, &mut shifted) {
                points.copy_from_slice(&shifted);
                made += 1;
                break;
            }
        }
    }
    made
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures::{corridor, line};
    use fonav_shared_types::geometry::MapSpec;
    use fonav_shared_types::{Ellipse, ObstacleForecast, Track};

    #[test]
    fn a_person_standing_near_the_upper_wall_is_passed_below() {
        // Path at y = 1.8, person on it at x = 2, clearance 0.75: above would need y = 2.55,
        // in the wall; below, y = 1.05, is free. The offset is −0.75 within 0.75 m of x = 2
        // and fades out linearly over the 1.5 m beyond.
        let mut pts = line(1.8);
        let person = Standing {
            centre: DVec2::new(2.0, 1.8),
            clearance: 0.75,
        };
        // The robot is above the person: the tie would go up, but up does not fit.
        let n = around_standing(&mut pts, DVec2::new(0.0, 1.9), &[person], &corridor());
        assert_eq!(n, 1);
        assert!(
            (pts[10] - DVec2::new(2.0, 1.05)).length() < 1e-12,
            "{}",
            pts[10]
        );
        // x = 2.6 (k = 13): 0.6 m past, in the flat part → full offset.
        assert!((pts[13].y - 1.05).abs() < 1e-12);
        // x = 3.0 (k = 15): 1 m past: weight (0.75 + 1.5 − 1)/1.5 = 5/6 → y = 1.8 − 0.625.
        assert!((pts[15].y - 1.175).abs() < 1e-12, "{}", pts[15]);
        // x = 4.0 (k = 20): 2 m past: weight (0.75 + 1.5 − 2)/1.5 = 1/6 → y = 1.8 − 0.125.
        assert!((pts[20].y - (1.8 - 0.125)).abs() < 1e-12, "{}", pts[20]);
        // x = 0 (k = 0): 2 m before → the same 1/6.
        assert!((pts[0].y - (1.8 - 0.125)).abs() < 1e-12);
        // The shift is across the path only.
        assert!(pts.iter().zip(line(1.8)).all(|(p, q)| p.x == q.x));
    }

    #[test]
    fn the_smaller_shift_wins_then_the_robots_side() {
        // Mid-corridor (y = 1), person 0.2 m left of the path, clearance 0.5: passing on their
        // left shifts the path by 0.2 + 0.5 = 0.7, on their right by 0.2 − 0.5 = −0.3; the
        // smaller wins, so the apex is at y = 0.7.
        let person = Standing {
            centre: DVec2::new(2.0, 1.2),
            clearance: 0.5,
        };
        let mut pts = line(1.0);
        around_standing(&mut pts, DVec2::ZERO, &[person], &corridor());
        assert!((pts[10].y - 0.7).abs() < 1e-12, "{}", pts[10]);
        // Person exactly on the path: a tie, decided by the robot's side (left here).
        let person = Standing {
            centre: DVec2::new(2.0, 1.0),
            clearance: 0.5,
        };
        let mut pts = line(1.0);
        around_standing(&mut pts, DVec2::new(0.0, 1.1), &[person], &corridor());
        assert!((pts[10].y - 1.5).abs() < 1e-12, "{}", pts[10]);
        // …and with the robot on the path, keep right.
        let mut pts = line(1.0);
        around_standing(&mut pts, DVec2::new(0.0, 1.0), &[person], &corridor());
        assert!((pts[10].y - 0.5).abs() < 1e-12, "{}", pts[10]);
    }

    #[test]
    fn no_room_or_no_conflict_leaves_the_reference_alone() {
        let original = line(1.0);
        // Clearance 1.2 in a 2 m corridor: neither y = 2.2 nor y = −0.2 is free.
        let mut pts = original.clone();
        let blocked = Standing {
            centre: DVec2::new(2.0, 1.0),
            clearance: 1.2,
        };
        assert_eq!(
            around_standing(&mut pts, DVec2::ZERO, &[blocked], &corridor()),
            0
        );
        assert_eq!(pts, original);
        // A person 0.6 m beside the path with clearance 0.5 is no obstacle to it.
        let aside = Standing {
            centre: DVec2::new(2.0, 1.6),
            clearance: 0.5,
        };
        assert_eq!(
            around_standing(&mut pts, DVec2::ZERO, &[aside], &corridor()),
            0
        );
        assert_eq!(pts, original);
    }

    #[test]
    fn a_detour_may_not_push_the_path_deeper_into_an_obstacle() {
        // The corridor plus a pillar over x ≤ 0.6, y ≥ 0.9: the path's first points (y = 1)
        // are 0.1 m inside it. Someone stands at (2, 1), clearance 0.5; the robot's side
        // (y = 1.2) would pick the left, y = 1.5, whose ramp lifts (0.6, 1) by
        // 0.5·(0.5 + 1.5 − 1.4)/1.5 = 0.2, 0.3 m deep into the pillar: refused. The right
        // lowers it to y = 0.8, out of the pillar, and is taken.
        let mut spec = corridor().to_spec();
        spec.obstacles
            .push(vec![[-1.0, 0.9], [0.6, 0.9], [0.6, 2.0], [-1.0, 2.0]]);
        let map = StaticMap::from_spec(&spec).unwrap();
        let person = Standing {
            centre: DVec2::new(2.0, 1.0),
            clearance: 0.5,
        };
        let mut pts = line(1.0);
        assert_eq!(
            around_standing(&mut pts, DVec2::new(0.0, 1.2), &[person], &map),
            1
        );
        assert!((pts[10].y - 0.5).abs() < 1e-12, "{}", pts[10]);
        assert!(
            (pts[3] - DVec2::new(0.6, 0.8)).length() < 1e-12,
            "{}",
            pts[3]
        );
    }

    #[test]
    fn the_leg_before_a_corner_is_not_shifted() {
        // North along x = 0 from y = −1 to the corner (0, 0), then east along y = 0 (0.25 m
        // spacing); someone stands on the east leg at x = 1. Passing them needs ±0.5 m across
        // the east leg: the north leg runs across that direction and keeps its points, else the
        // detour would cut the corner.
        let open = StaticMap::from_spec(&MapSpec {
            name: "open".into(),
            boundary: vec![[-5.0, -5.0], [5.0, -5.0], [5.0, 5.0], [-5.0, 5.0]],
            obstacles: vec![],
        })
        .unwrap();
        let original: Vec<DVec2> = (0..4)
            .map(|k| DVec2::new(0.0, -1.0 + 0.25 * k as f64))
            .chain((0..=12).map(|k| DVec2::new(0.25 * k as f64, 0.0)))
            .collect();
        let person = Standing {
            centre: DVec2::new(1.0, 0.0),
            clearance: 0.5,
        };
        let mut pts = original.clone();
        // The robot is below the path at the start: the tie goes to its side (right, −y).
        let n = around_standing(&mut pts, DVec2::new(0.1, -1.0), &[person], &open);
        assert_eq!(n, 1);
        assert_eq!(&pts[..4], &original[..4]);
        // (0, 0) is 1 m before the person: weight (0.5 + 1.5 − 1)/1.5 = 2/3 → y = −1/3.
        assert!(
            (pts[4] - DVec2::new(0.0, -1.0 / 3.0)).length() < 1e-12,
            "{}",
            pts[4]
        );
        // (1, 0), beside the person: the full −0.5.
        assert!(
            (pts[8] - DVec2::new(1.0, -0.5)).length() < 1e-12,
            "{}",
            pts[8]
        );
    }

    #[test]
    fn standing_is_read_from_the_track_and_sized_by_the_forecast() {
        let still = Track {
            id: 0,
            history: vec![
                DVec2::new(2.0, 1.0),
                DVec2::new(2.01, 1.0),
                DVec2::new(2.02, 1.0),
            ],
        };
        let walking = Track {
            id: 1,
            history: vec![
                DVec2::new(5.0, 1.0),
                DVec2::new(5.16, 1.0),
                DVec2::new(5.32, 1.0),
            ],
        };
        let circle = |x: f64, r: f64| Ellipse {
            centre: DVec2::new(x, 1.0),
            semi_axes: DVec2::splat(r),
            angle: 0.0,
            weight: 1.0,
        };
        let forecast = ObstacleForecast {
            slots: vec![
                vec![circle(2.02, 0.2), circle(5.32, 0.2)],
                vec![circle(2.02, 0.35), circle(5.5, 0.9)],
            ],
        };
        // Under 0.02 m/tick: 0.02 m over 2 ticks is (0.01 m/tick), 0.32 m is not.
        let mut at = Vec::new();
        crate::neighbours::standing_from_tracks(&[still, walking], 0.02, &mut at);
        let s = standing_people(&at, &forecast, 0.45);
        assert_eq!(s.len(), 1);
        assert_eq!(s[0].centre, DVec2::new(2.02, 1.0));
        assert!((s[0].clearance - 0.8).abs() < 1e-12);
    }
}
