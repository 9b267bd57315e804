//! Keeping out of people's way: near people, the local reference moves sideways off the route
//! line, to the side with room.
//!
//! The reference runs along the route graph's edges, and so do the people: a robot that follows
//! it meets a person head-on on the same line, or waits on the line a person turns onto at a
//! junction. A social-force pedestrian sidesteps away from a robot that is clearly to one side,
//! but one met on their own line zig-zags (the force's side flips with the heading) and walks
//! into it. Near people, the reference is therefore offset by up to `offset` to one side for
//! the whole horizon, fading in with proximity and limited in slope so it does not jump.
//! Proximity is to where a person is or, if nearer, to where they will be when the robot
//! reaches the point, so someone walking at the robot is made way for early. The
//! side: the one taken last tick while it still has room; else away from people beside the
//! route (who come in from that side), if that side has room; else the one whose narrowest point
//! near people has more room, the right on a tie. It fits each point into the free space (the
//! map inflated by the static margin), so in a passage too narrow for it the route is kept.

use crate::neighbours::Walker;
use fonav_shared_types::StaticMap;
use fonav_shared_types::geometry::{Ends, closest_on_polyline};
use glam::DVec2;

/// Bisection steps when fitting an offset into the free space (resolution offset / 2^steps).
const FIT_STEPS: usize = 5;
/// Sides whose narrowest room differs by less than this are equally good, metres.
const ROOM_TIE_M: f64 = 0.1;
/// Most change of offset per metre along the path (keeps the reference smooth).
const SLOPE: f64 = 0.5;
/// The side taken last tick is kept while its narrowest room near people is at least this
/// share of the offset.
const ROOMY: f64 = 0.5;
/// Points weighted at least this much decide the side (the stretch nearest people).
const DECIDING_WEIGHT: f64 = 0.5;
/// A person this far to one side of the path is beside it, not on it, m.
const BESIDE_M: f64 = 0.3;
/// Where a person is taken to be when deciding whether they are beside the path, s ahead.
const BESIDE_LOOKAHEAD_S: f64 = 1.0;

/// Which side of the route the reference keeps to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Side {
    /// Right of the direction of travel.
    #[default]
    Right,
    /// Left of it.
    Left,
}

impl Side {
    fn sign(self) -> f64 {
        match self {
            Side::Right => 1.0,
            Side::Left => -1.0,
        }
    }
}

/// How far to keep off the route near people.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LaneParams {
    /// Largest offset, m (0 switches the lane off).
    pub offset: f64,
    /// Full offset at points this close to a person, m.
    pub near: f64,
    /// No offset at points farther than this from every person, m.
    pub far: f64,
    /// Reference point k is k·`meet_ts` s ahead: its distance to a person is also taken to
    /// where they will be then (0: their current positions only).
    pub meet_ts: f64,
}

/// Weight of the offset at a reference point `d` metres from the nearest person: 1 within
/// `near`, 0 beyond `far`, linear between.
fn ramp(d: f64, near: f64, far: f64) -> f64 {
    if far <= near {
        return if d <= near { 1.0 } else { 0.0 };
    }
    ((far - d) / (far - near)).clamp(0.0, 1.0)
}

/// The largest s in [0, want] with the segment p → p + s·n in `free` (monotone in s, so a
/// bisection finds it).
fn fit(free: &StaticMap, p: DVec2, n: DVec2, want: f64) -> f64 {
    let ok = |s: f64| {
        let q = p + s * n;
        free.is_free(q) && free.segment_clear(p, q)
    };
    if ok(want) {
        return want;
    }
    let (mut lo, mut hi) = (0.0, want);
    for _ in 0..FIT_STEPS {
        let mid = 0.5 * (lo + hi);
        if ok(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// The side to keep to, given the narrowest room on the right and on the left near people and
/// `beside`, the weighted sum of the sides people are on (positive: right). The side taken
/// before is kept while it has room (at least `roomy`): a side that flips as a person's
/// offset from the route crosses a threshold swings the reference across their line. Else
/// away from people beside the route unless that side has less than half the room of the other;
/// else the roomier side, on a tie the right.
fn choose_side(room: [f64; 2], beside: f64, previous: Option<Side>, roomy: f64) -> Side {
    let [r, l] = room;
    if let Some(p) = previous
        && room[usize::from(p == Side::Left)] >= roomy
    {
        return p;
    }
    let roomier = if (r - l).abs() < ROOM_TIE_M {
        previous.unwrap_or_default()
    } else if r > l {
        Side::Right
    } else {
        Side::Left
    };
    if beside == 0.0 {
        return roomier;
    }
    let (away, its_room) = if beside > 0.0 {
        (Side::Left, l)
    } else {
        (Side::Right, r)
    };
    if its_room + ROOM_TIE_M >= 0.5 * r.max(l) {
        away
    } else {
        roomier
    }
}

/// The keep-aside lane of one robot: the side it took last tick and the buffers it reuses.
#[derive(Debug, Clone, Default)]
pub struct Lane {
    side: Option<Side>,
    weight: Vec<f64>,
    right: Vec<DVec2>,
    room: Vec<[f64; 2]>,
    offset: Vec<f64>,
}

impl Lane {
    /// A lane that took `side` last tick (for tests; the controller's lane learns its side).
    #[cfg(test)]
    fn with_side(side: Side) -> Self {
        Self {
            side: Some(side),
            ..Self::default()
        }
    }

    /// Forgets the side (a new episode).
    pub fn reset(&mut self) {
        self.side = None;
    }

    /// Moves `points` sideways off the route near `walkers` (see the module documentation)
    /// within `free` (the map inflated by the static margin). Returns the side taken and its
    /// narrowest room near people, or `None` when no point moved (which also forgets the side,
    /// so the next encounter chooses afresh).
    pub fn keep_aside(
        &mut self,
        points: &mut [DVec2],
        walkers: &[Walker],
        lp: &LaneParams,
        free: &StaticMap,
    ) -> Option<(Side, f64)> {
        let taken = self.place(points, walkers, lp, free, None);
        self.side = taken.map(|(side, _)| side);
        taken
    }

    /// Moves `points` off the route near `walkers` to `side`, as far as it has room (the pass
    /// candidates: the side is decided by solving both). Returns the narrowest room near
    /// people, or `None` when no point moved; the side remembered by `keep_aside` is kept.
    pub fn aside_to(
        &mut self,
        points: &mut [DVec2],
        walkers: &[Walker],
        lp: &LaneParams,
        free: &StaticMap,
        side: Side,
    ) -> Option<f64> {
        self.place(points, walkers, lp, free, Some(side))
            .map(|(_, room)| room)
    }

    fn place(
        &mut self,
        points: &mut [DVec2],
        walkers: &[Walker],
        lp: &LaneParams,
        free: &StaticMap,
        force: Option<Side>,
    ) -> Option<(Side, f64)> {
        let n = points.len();
        if n < 2 || lp.offset <= 0.0 || walkers.is_empty() {
            return None;
        }
        // Per point: weight, right-hand normal, and the room on each side.
        let (weight, right, room) = (&mut self.weight, &mut self.right, &mut self.room);
        weight.clear();
        weight.resize(n, 0.0);
        right.clear();
        right.resize(n, DVec2::ZERO);
        room.clear();
        room.resize(n, [0.0; 2]);
        for k in 0..n {
            // Where they are, or where they will be when the robot gets here if that is nearer.
            let when = k as f64 * lp.meet_ts;
            let d = walkers
                .iter()
                .map(|w| {
                    w.position
                        .distance(points[k])
                        .min(w.at(when).distance(points[k]))
                })
                .fold(f64::INFINITY, f64::min);
            let (a, b) = (points[k.saturating_sub(1)], points[(k + 1).min(n - 1)]);
            let Some(t) = (b - a).try_normalize() else {
                continue;
            };
            weight[k] = ramp(d, lp.near, lp.far);
            if weight[k] <= 0.0 {
                continue;
            }
            right[k] = DVec2::new(t.y, -t.x);
            let want = lp.offset * weight[k];
            room[k] = [
                fit(free, points[k], right[k], want),
                fit(free, points[k], -right[k], want),
            ];
        }
        let deciding = if weight.iter().any(|&w| w >= DECIDING_WEIGHT) {
            DECIDING_WEIGHT
        } else {
            f64::MIN_POSITIVE
        };
        let narrowest = |i: usize| {
            (0..n)
                .filter(|&k| weight[k] >= deciding)
                .map(|k| room[k][i])
                .fold(f64::INFINITY, f64::min)
        };
        let (r, l) = (narrowest(0), narrowest(1));
        if !r.is_finite() {
            return None;
        }
        // People beside the path (where they will be in a moment) push the lane to the other
        // side: stepping aside towards someone who is coming in from that side meets them.
        let mut beside = 0.0;
        for w in walkers {
            let q = w.at(BESIDE_LOOKAHEAD_S);
            let Some(foot) = closest_on_polyline(points, q, Ends::Clamped) else {
                continue;
            };
            // Positive to the right of travel, as `beside`.
            let (k, lat) = (foot.segment, -foot.left_offset(q));
            if lat.abs() >= BESIDE_M {
                beside += lat.signum() * ramp(points[k].distance(q), lp.near, lp.far);
            }
        }
        let side =
            force.unwrap_or_else(|| choose_side([r, l], beside, self.side, ROOMY * lp.offset));
        let i = usize::from(side == Side::Left);
        let offset = &mut self.offset;
        offset.clear();
        offset.extend(room.iter().map(|r| r[i]));
        // Limit the slope by shrinking only: a smaller offset on the same side stays in free
        // space.
        for k in 1..n {
            let step = SLOPE * points[k].distance(points[k - 1]);
            offset[k] = offset[k].min(offset[k - 1] + step);
        }
        for k in (0..n - 1).rev() {
            let step = SLOPE * points[k].distance(points[k + 1]);
            offset[k] = offset[k].min(offset[k + 1] + step);
        }
        let mut moved = false;
        for k in 0..n {
            if offset[k] > 0.0 {
                points[k] += side.sign() * offset[k] * right[k];
                moved = true;
            }
        }
        moved.then_some((side, if side == Side::Right { r } else { l }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures::{corridor, line};

    fn standing_at(x: f64, y: f64) -> Walker {
        Walker {
            position: DVec2::new(x, y),
            velocity: DVec2::ZERO,
        }
    }

    const LANE: LaneParams = LaneParams {
        offset: 0.6,
        near: 3.0,
        far: 5.0,
        meet_ts: 0.0,
    };

    /// `lane` along y = `y` past `walkers` in the corridor: what it returned and the points.
    fn aside(mut lane: Lane, y: f64, walkers: &[Walker]) -> (Option<(Side, f64)>, Vec<DVec2>) {
        let mut pts = line(y);
        let side = lane.keep_aside(&mut pts, walkers, &LANE, &corridor());
        (side, pts)
    }

    #[test]
    fn someone_on_the_route_ahead_is_passed_on_the_right() {
        // Mid-corridor, a person on the path 3 m ahead: every point is within `near` of them,
        // both sides have the full 0.6 m, so the right (−y) wins: y = 1 − 0.6.
        let (side, pts) = aside(Lane::default(), 1.0, &[standing_at(3.0, 1.0)]);
        assert_eq!(side, Some((Side::Right, 0.6)));
        assert!(pts.iter().all(|p| (p.y - 0.4).abs() < 1e-9), "{pts:?}");
        // The shift is across the path only.
        assert!(
            pts.iter()
                .zip(line(1.0))
                .all(|(p, q)| (p.x - q.x).abs() < 1e-12)
        );
    }

    #[test]
    fn the_side_with_room_wins_and_what_does_not_fit_shrinks() {
        // Along y = 0.3: 0.3 m of room on the right, 0.6 m on the left → left, y = 0.9.
        let (side, pts) = aside(Lane::default(), 0.3, &[standing_at(3.0, 0.3)]);
        assert_eq!(side, Some((Side::Left, 0.6)));
        assert!((pts[10].y - 0.9).abs() < 1e-9, "{}", pts[10]);
        // Along y = 1.75 with the last side "left": the left's 0.25 m is no tie with the
        // right's 0.6 m, so right it is.
        let (side, pts) = aside(Lane::with_side(Side::Left), 1.75, &[standing_at(3.0, 1.75)]);
        assert_eq!(side.map(|(s, _)| s), Some(Side::Right));
        assert!((pts[10].y - 1.15).abs() < 1e-9, "{}", pts[10]);
    }

    #[test]
    fn someone_beside_the_route_is_given_the_other_side() {
        // A person 0.7 m right of the path: stepping right would meet them, so left, y = 1.6.
        let (side, pts) = aside(Lane::default(), 1.0, &[standing_at(2.0, 0.3)]);
        assert_eq!(side.map(|(s, _)| s), Some(Side::Left));
        assert!((pts[10].y - 1.6).abs() < 1e-9, "{}", pts[10]);
        // …but a side taken in this encounter is kept while it has room: flipping as people's
        // offsets cross a threshold swings the reference across their line.
        let (side, _) = aside(Lane::with_side(Side::Right), 1.0, &[standing_at(2.0, 0.3)]);
        assert_eq!(side.map(|(s, _)| s), Some(Side::Right));
        // Where they will be in a second counts: walking in from the left at 1 m/s, they are
        // 0.7 m left of the path in a second → right.
        let walker = Walker {
            position: DVec2::new(2.0, 2.7),
            velocity: DVec2::new(0.0, -1.0),
        };
        let (side, _) = aside(Lane::default(), 1.0, &[walker]);
        assert_eq!(side.map(|(s, _)| s), Some(Side::Right));
    }

    #[test]
    fn someone_walking_at_the_robot_is_met_where_they_will_be() {
        // 10 m ahead on the route, walking at the robot at 1.5 m/s: 6 m from the last point
        // now (beyond `far`), but point k (x = 0.2 k, reached at 0.2 k s) is 10 − 0.5 k m
        // from where they will be then: within `near` from k = 14 on, so the end of the
        // reference keeps right, y = 1 − 0.6, and the start stays on the route.
        let walker = |vx| Walker {
            position: DVec2::new(10.0, 1.0),
            velocity: DVec2::new(vx, 0.0),
        };
        let meeting = LaneParams {
            meet_ts: 0.2,
            ..LANE
        };
        let mut pts = line(1.0);
        let side = Lane::default().keep_aside(&mut pts, &[walker(-1.5)], &meeting, &corridor());
        assert_eq!(side.map(|(s, _)| s), Some(Side::Right));
        assert!((pts[20].y - 0.4).abs() < 1e-9 && pts[0].y == 1.0, "{pts:?}");
        // Without the meeting, or walking away, nobody is near.
        assert_eq!(aside(Lane::default(), 1.0, &[walker(-1.5)]).0, None);
        let mut pts = line(1.0);
        let away = Lane::default().keep_aside(&mut pts, &[walker(1.5)], &meeting, &corridor());
        assert_eq!(away, None);
    }

    #[test]
    fn far_from_everyone_the_route_is_kept_and_the_offset_fades_in() {
        let (none, pts) = aside(Lane::default(), 1.0, &[standing_at(15.0, 1.0)]);
        assert_eq!(none, None);
        assert_eq!(pts, line(1.0));
        // A person at x = 8: points within 3 m of them (x ≥ 5) get the full offset, the start
        // (8 m away) none, and the ramp between rises by at most 0.5 m per metre.
        let (_, pts) = aside(Lane::default(), 1.0, &[standing_at(8.0, 1.0)]);
        assert_eq!(pts[0], DVec2::new(0.0, 1.0));
        for w in pts.windows(2) {
            assert!((w[1].y - w[0].y).abs() <= 0.5 * 0.2 + 1e-9, "{w:?}");
        }
        assert!(pts[20].y < 1.0);
    }
}
