//! Who was at fault in a collision: the speeds and headings at the tick of contact.

use super::MetricParams;
use crate::episode::EpisodeRecord;
use crate::world::Collision;
use glam::DVec2;
use serde::{Deserialize, Serialize};

/// What a robot collided with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CollisionKind {
    /// A person (`"robot-person"`).
    RobotPerson,
    /// Another robot (`"robot-robot"`).
    RobotRobot,
    /// A wall or obstacle, or the map's edge (`"robot-static"`).
    RobotStatic,
}

impl std::fmt::Display for CollisionKind {
    /// The serde name (`robot-person`, …).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::RobotPerson => "robot-person",
            Self::RobotRobot => "robot-robot",
            Self::RobotStatic => "robot-static",
        })
    }
}

/// The circumstances of the collision that ended an episode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CollisionDetail {
    /// What the robot hit.
    pub kind: CollisionKind,
    /// The robot (for robot-robot, the lower id).
    pub robot: u32,
    /// The person or the other robot; None for static.
    pub other: Option<u32>,
    /// |v| of the robot's command in the tick of contact (0 if it was parked), m/s.
    pub robot_speed_m_s: f64,
    /// The other's speed over that tick, m/s; None for static.
    pub other_speed_m_s: Option<f64>,
    /// The other's direction of motion minus the robot's heading, degrees in (−180, 180];
    /// None if the other did not move (or for static).
    pub relative_heading_deg: Option<f64>,
    /// The robot's velocity projected on the direction to the other at contact, m/s
    /// (robot-robot: the larger of the two robots' closing speeds); None for static.
    pub robot_closing_m_s: Option<f64>,
    /// The robot closed in faster than the passive speed (always, for static).
    pub at_fault: bool,
}

/// Below this speed (m/s) the other counts as not moving and has no heading.
const STILL_M_S: f64 = 1e-9;

/// A robot in the tick of contact.
struct Motion {
    /// Heading before the tick, radians.
    heading: f64,
    /// Applied linear speed (signed), m/s.
    v: f64,
    /// Position at contact.
    at: DVec2,
}

impl Motion {
    /// Robot `robot` in tick `t`: commands[t] moved poses[t] → poses[t + 1]; a robot parked
    /// before `t` has no command there and stands at its last pose.
    fn of(record: &EpisodeRecord, robot: usize, t: usize) -> Option<Self> {
        let trace = record.robots.get(robot)?;
        Some(match trace.commands.get(t) {
            Some(c) => Self {
                heading: trace.poses.get(t)?.theta,
                v: c.v,
                at: trace.poses.get(t + 1)?.position(),
            },
            None => {
                let last = trace.poses.last()?;
                Self {
                    heading: last.theta,
                    v: 0.0,
                    at: last.position(),
                }
            }
        })
    }

    fn velocity(&self) -> DVec2 {
        self.v * DVec2::from_angle(self.heading)
    }

    /// Speed towards `other`; centres on top of each other count the whole speed.
    fn closing(&self, other: DVec2) -> f64 {
        let vel = self.velocity();
        (other - self.at)
            .try_normalize()
            .map_or(vel.length(), |u| vel.dot(u))
    }
}

/// `velocity`'s direction minus `heading`, degrees wrapped to (−180, 180]; None when still.
fn relative_heading_deg(velocity: DVec2, heading: f64) -> Option<f64> {
    (velocity.length() > STILL_M_S).then(|| {
        let d = (velocity.to_angle() - heading)
            .to_degrees()
            .rem_euclid(360.0);
        if d > 180.0 { d - 360.0 } else { d }
    })
}

/// The detail of the record's collision, from its last tick (`record.ticks`, where the
/// episode ended); None without a collision.
pub fn collision_detail(record: &EpisodeRecord, params: &MetricParams) -> Option<CollisionDetail> {
    let t = usize::try_from(record.ticks.checked_sub(1)?).ok()?;
    let detail = match record.collision? {
        Collision::RobotStatic { robot } => {
            let m = Motion::of(record, robot as usize, t)?;
            CollisionDetail {
                kind: CollisionKind::RobotStatic,
                robot,
                other: None,
                robot_speed_m_s: m.v.abs(),
                other_speed_m_s: None,
                relative_heading_deg: None,
                robot_closing_m_s: None,
                at_fault: true,
            }
        }
        Collision::RobotPerson { robot, person } => {
            let m = Motion::of(record, robot as usize, t)?;
            let j = person as usize;
            let before = DVec2::from(*record.people.get(t)?.get(j)?);
            let at = DVec2::from(*record.people.get(t + 1)?.get(j)?);
            let velocity = (at - before) / params.tick_s;
            let closing = m.closing(at);
            CollisionDetail {
                kind: CollisionKind::RobotPerson,
                robot,
                other: Some(person),
                robot_speed_m_s: m.v.abs(),
                other_speed_m_s: Some(velocity.length()),
                relative_heading_deg: relative_heading_deg(velocity, m.heading),
                robot_closing_m_s: Some(closing),
                at_fault: closing > params.passive_speed,
            }
        }
        Collision::RobotRobot { a, b } => {
            let ma = Motion::of(record, a as usize, t)?;
            let mb = Motion::of(record, b as usize, t)?;
            let closing = ma.closing(mb.at).max(mb.closing(ma.at));
            CollisionDetail {
                kind: CollisionKind::RobotRobot,
                robot: a,
                other: Some(b),
                robot_speed_m_s: ma.v.abs(),
                other_speed_m_s: Some(mb.v.abs()),
                relative_heading_deg: relative_heading_deg(mb.velocity(), ma.heading),
                robot_closing_m_s: Some(closing),
                at_fault: closing > params.passive_speed,
            }
        }
    };
    Some(detail)
}

#[cfg(test)]
mod tests {
    use super::super::test_support::{params, record, trace};
    use super::*;
    use crate::world::EndReason;
    use fonav_shared_types::{Command, Pose};

    /// One tick of 0.2 s: the robot from `before` at speed `v`, the person from `from` to `to`.
    fn robot_meets_person(before: Pose, v: f64, from: [f64; 2], to: [f64; 2]) -> EpisodeRecord {
        let after = Pose::new(
            before.x + v * 0.2 * before.theta.cos(),
            before.y + v * 0.2 * before.theta.sin(),
            before.theta,
        );
        let robot = trace(vec![before, after], vec![Command::new(v, 0.0)]);
        let mut r = record(
            EndReason::Collision,
            1,
            vec![robot],
            vec![vec![from], vec![to]],
        );
        r.collision = Some(Collision::RobotPerson {
            robot: 0,
            person: 0,
        });
        r
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-9
    }

    #[test]
    fn a_standing_robot_walked_into_is_passive() {
        // The person walks −x from 0.6 to 0.4 (1 m/s) into the robot at the origin facing +x.
        let r = robot_meets_person(Pose::new(0.0, 0.0, 0.0), 0.0, [0.6, 0.0], [0.4, 0.0]);
        let d = collision_detail(&r, &params()).unwrap();
        assert_eq!(d.kind, CollisionKind::RobotPerson);
        assert_eq!((d.robot, d.other), (0, Some(0)));
        assert_eq!(d.robot_speed_m_s, 0.0);
        assert!(close(d.other_speed_m_s.unwrap(), 1.0));
        // Moving at 180° to the robot's heading 0°.
        assert!(close(d.relative_heading_deg.unwrap(), 180.0));
        assert_eq!(d.robot_closing_m_s, Some(0.0));
        assert!(!d.at_fault);
    }

    #[test]
    fn a_robot_backing_away_is_passive() {
        // Facing the person at +x, reversing at 0.3 m/s: closing −0.3.
        let r = robot_meets_person(Pose::new(0.0, 0.0, 0.0), -0.3, [0.6, 0.0], [0.38, 0.0]);
        let d = collision_detail(&r, &params()).unwrap();
        assert!(close(d.robot_speed_m_s, 0.3));
        assert!(close(d.robot_closing_m_s.unwrap(), -0.3));
        assert!(!d.at_fault);
    }

    #[test]
    fn a_robot_driving_in_is_at_fault() {
        // Head on: from the origin at 1 m/s to (0.2, 0), the person standing at (0.6, 0).
        let r = robot_meets_person(Pose::new(0.0, 0.0, 0.0), 1.0, [0.6, 0.0], [0.6, 0.0]);
        let d = collision_detail(&r, &params()).unwrap();
        assert!(close(d.robot_closing_m_s.unwrap(), 1.0));
        assert_eq!(d.other_speed_m_s, Some(0.0));
        assert_eq!(d.relative_heading_deg, None);
        assert!(d.at_fault);
        // The person 60° off the heading, 0.4 m from the robot at (0.2, 0): 1 · cos 60° = 0.5.
        let p = [0.2 + 0.4 * 0.5, 0.4 * 0.75f64.sqrt()];
        let r = robot_meets_person(Pose::new(0.0, 0.0, 0.0), 1.0, p, p);
        let d = collision_detail(&r, &params()).unwrap();
        assert!(close(d.robot_closing_m_s.unwrap(), 0.5));
        assert!(d.at_fault);
    }

    #[test]
    fn creeping_below_the_passive_speed_is_passive() {
        // 0.04 m/s straight at a person standing at (0.45, 0): closing 0.04 < 0.05.
        let r = robot_meets_person(Pose::new(0.0, 0.0, 0.0), 0.04, [0.45, 0.0], [0.45, 0.0]);
        let d = collision_detail(&r, &params()).unwrap();
        assert!(close(d.robot_closing_m_s.unwrap(), 0.04));
        assert!(!d.at_fault);
        // At 0.06 m/s it is the robot's fault.
        let r = robot_meets_person(Pose::new(0.0, 0.0, 0.0), 0.06, [0.45, 0.0], [0.45, 0.0]);
        assert!(collision_detail(&r, &params()).unwrap().at_fault);
    }

    #[test]
    fn the_heading_is_relative_to_the_robot() {
        // Robot facing +y (90°); the person walks +x: 0° − 90° = −90°.
        let r = robot_meets_person(
            Pose::new(0.0, 0.0, std::f64::consts::FRAC_PI_2),
            0.0,
            [-0.5, 0.1],
            [-0.3, 0.1],
        );
        let d = collision_detail(&r, &params()).unwrap();
        assert!(close(d.relative_heading_deg.unwrap(), -90.0));
    }

    #[test]
    fn robot_robot_takes_the_faster_closing_and_a_parked_robot_is_still() {
        // Robot 0 parked at the origin since tick 1 (one command); robot 1 drives −x at
        // 0.5 m/s from (0.55, 0) to (0.45, 0) in tick 1, the tick of contact.
        let mut parked = trace(
            vec![Pose::new(0.0, 0.0, 0.0), Pose::new(0.0, 0.0, 0.0)],
            vec![Command::new(0.0, 0.0)],
        );
        parked.completed_at = Some(1);
        let pi = std::f64::consts::PI;
        let moving = trace(
            vec![
                Pose::new(0.65, 0.0, pi),
                Pose::new(0.55, 0.0, pi),
                Pose::new(0.45, 0.0, pi),
            ],
            vec![Command::new(0.5, 0.0), Command::new(0.5, 0.0)],
        );
        let mut r = record(
            EndReason::Collision,
            2,
            vec![parked, moving],
            vec![vec![]; 3],
        );
        r.collision = Some(Collision::RobotRobot { a: 0, b: 1 });
        let d = collision_detail(&r, &params()).unwrap();
        assert_eq!(d.kind, CollisionKind::RobotRobot);
        assert_eq!((d.robot, d.other), (0, Some(1)));
        assert_eq!(d.robot_speed_m_s, 0.0);
        assert_eq!(d.other_speed_m_s, Some(0.5));
        // Robot 1 moves at 180° to robot 0's heading 0°; it closes at 0.5, robot 0 at 0.
        assert!(close(d.relative_heading_deg.unwrap(), 180.0));
        assert!(close(d.robot_closing_m_s.unwrap(), 0.5));
        assert!(d.at_fault);
    }

    #[test]
    fn static_is_always_at_fault_and_no_collision_has_no_detail() {
        let robot = trace(
            vec![Pose::new(0.0, 0.0, 0.0), Pose::new(0.0, 0.0, 0.0)],
            vec![Command::new(0.0, 0.0)],
        );
        let mut r = record(EndReason::Collision, 1, vec![robot], vec![vec![]; 2]);
        r.collision = Some(Collision::RobotStatic { robot: 0 });
        let d = collision_detail(&r, &params()).unwrap();
        assert_eq!(d.kind, CollisionKind::RobotStatic);
        assert_eq!(
            (d.other, d.other_speed_m_s, d.robot_closing_m_s),
            (None, None, None)
        );
        assert!(d.at_fault);
        r.collision = None;
        assert_eq!(collision_detail(&r, &params()), None);
    }

    #[test]
    fn serialises_with_kebab_case_kinds() {
        let j = serde_json::to_value(CollisionKind::RobotPerson).unwrap();
        assert_eq!(j, "robot-person");
        let j = serde_json::to_value(CollisionKind::RobotStatic).unwrap();
        assert_eq!(j, "robot-static");
    }
}
