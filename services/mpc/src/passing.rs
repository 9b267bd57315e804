//! The keep-right passing rule: half-planes against people walking ahead and against other
//! robots ahead lean to the robot's right, so that two parties meeting head-on both yield to
//! their right instead of pushing each other straight back into a deadlock.

use crate::neighbours::Lean;
use crate::obstacles::{self, HalfPlane};
use crate::problem::TickProblem;
use fonav_shared_types::Ellipse;
use glam::DVec2;

/// How far a half-plane's normal leans to the robot's right when another robot or a moving
/// person is ahead.
const KEEP_RIGHT: f64 = 0.5;
/// A predicted ellipse this close to someone's current position is taken as a person standing.
const STANDING_M: f64 = 0.2;

/// The right-hand direction of a robot heading along the unit vector `heading`.
fn right_of(heading: DVec2) -> DVec2 {
    DVec2::new(heading.y, -heading.x)
}

/// `h`, the tangent half-plane at the iterate position `pb` of the predicted ellipse `e` grown
/// by `extra`, leaned to the right when `e` lies ahead (along `heading`) and is somebody who
/// walks: a person met head-on is then passed on the right. Not leaned where the keep-aside
/// lane already moved the reference to a side ([`Lean::None`]), nor for someone standing, who
/// may be passed on either side.
pub(crate) fn lean_predicted(
    tp: &TickProblem<'_>,
    h: HalfPlane,
    e: &Ellipse,
    extra: f64,
    pb: DVec2,
    heading: DVec2,
) -> HalfPlane {
    if tp.neighbours.lean == Lean::None {
        return h;
    }
    // A predicted ellipse where somebody stands now is someone standing.
    let standing = tp
        .forecast
        .slots
        .first()
        .is_some_and(|now| now.iter().any(|c| c.centre.distance(e.centre) < STANDING_M));
    if !standing && (e.centre - pb).dot(heading) > 0.0 {
        let n = (h.n + KEEP_RIGHT * right_of(heading)).normalize();
        obstacles::ellipse_with_normal(e, extra, n, pb)
    } else {
        h
    }
}

/// The separating normal between another robot at `c` and the iterate position `pb` (pointing
/// to `pb`; along −`heading` when they coincide), tilted to this robot's right when the other
/// is ahead.
pub(crate) fn fleet_normal(c: DVec2, pb: DVec2, heading: DVec2) -> DVec2 {
    let ahead = (c - pb).dot(heading) > 0.0;
    let away = (pb - c).normalize_or(-heading);
    if ahead {
        (away + KEEP_RIGHT * right_of(heading)).normalize()
    } else {
        away
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_robot_ahead_is_passed_on_the_right() {
        // Heading +x, the other robot 2 m ahead: away = −x, tilted by 0.5·(right = −y) →
        // (−1, −0.5)/√1.25. Behind us it is not tilted.
        let n = fleet_normal(DVec2::new(2.0, 0.0), DVec2::ZERO, DVec2::X);
        let want = DVec2::new(-1.0, -0.5) / 1.25f64.sqrt();
        assert!((n - want).length() < 1e-15, "{n}");
        let n = fleet_normal(DVec2::new(-2.0, 0.0), DVec2::ZERO, DVec2::X);
        assert_eq!(n, DVec2::X);
        // On top of each other: straight back.
        assert_eq!(fleet_normal(DVec2::ONE, DVec2::ONE, DVec2::X), -DVec2::X);
    }
}
