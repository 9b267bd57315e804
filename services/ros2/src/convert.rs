//! fonav's domain values ⇄ ROS 2 messages.

use crate::msg::{
    ColorRgba, Header, Marker, MarkerArray, Path, Point, Pose, PoseStamped, Quaternion, Time,
    Twist, Vector3,
};
use fonav_shared_types::{Command, ObstacleForecast, Plan};
use glam::DVec2;

/// A header stamped `stamp_ns` (the bridge's monotonic clock) in `frame`.
pub fn header(stamp_ns: u64, frame: &str) -> Header {
    Header {
        stamp: Time::from_ns(stamp_ns),
        frame_id: frame.to_owned(),
    }
}

/// A unicycle command as a body-frame twist.
pub fn twist(c: Command) -> Twist {
    Twist {
        linear: Vector3 {
            x: c.v,
            ..Default::default()
        },
        angular: Vector3 {
            z: c.omega,
            ..Default::default()
        },
    }
}

/// The MPC's plan as a path.
pub fn plan_path(plan: &Plan, h: &Header) -> Path {
    Path {
        header: h.clone(),
        poses: plan
            .states
            .iter()
            .map(|s| PoseStamped {
                header: h.clone(),
                pose: Pose {
                    position: Point {
                        x: s.x,
                        y: s.y,
                        z: 0.0,
                    },
                    orientation: Quaternion::from_yaw(s.theta),
                },
            })
            .collect(),
    }
}

/// The predicted ellipses: a DELETEALL, then one flat cylinder per ellipse and horizon step in
/// namespace `step_<k>`, opaque now and paler later (a person's 4 s future fades out).
pub fn ellipse_markers(f: &ObstacleForecast, h: &Header) -> MarkerArray {
    let mut markers = vec![Marker {
        header: h.clone(),
        action: Marker::DELETEALL,
        ..Default::default()
    }];
    let steps = f.slots.len().max(1) as f32;
    for (k, slot) in f.slots.iter().enumerate() {
        for (i, e) in slot.iter().enumerate() {
            markers.push(Marker {
                header: h.clone(),
                ns: format!("step_{k}"),
                id: i as i32,
                kind: Marker::CYLINDER,
                action: Marker::ADD,
                pose: Pose {
                    position: Point {
                        x: e.centre.x,
                        y: e.centre.y,
                        z: 0.0,
                    },
                    orientation: Quaternion::from_yaw(e.angle),
                },
                scale: Vector3 {
                    x: 2.0 * e.semi_axes.x,
                    y: 2.0 * e.semi_axes.y,
                    z: 0.02,
                },
                color: ColorRgba {
                    r: 0.9,
                    g: 0.3,
                    b: 0.1,
                    a: 0.6 * (1.0 - k as f32 / steps) + 0.05,
                },
                ..Default::default()
            });
        }
    }
    MarkerArray { markers }
}

/// A path's positions, thinned to points at least `spacing` apart (the first and last kept):
/// a planner's path has a pose every few centimetres, the MPC resamples the route anyway.
pub fn route_nodes(path: &Path, spacing: f64, out: &mut Vec<DVec2>) {
    out.clear();
    let point = |p: &PoseStamped| DVec2::new(p.pose.position.x, p.pose.position.y);
    for p in path.poses.iter().map(point) {
        if out.last().is_none_or(|l| l.distance(p) >= spacing) {
            out.push(p);
        }
    }
    let Some(end) = path.poses.last().map(point) else {
        return;
    };
    if out.last() != Some(&end) {
        // A last node closer than half the spacing gives way to the end.
        if out.len() > 1 && out.last().is_some_and(|l| l.distance(end) < spacing / 2.0) {
            out.pop();
        }
        out.push(end);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fonav_shared_types::{Ellipse, Pose as FPose};

    fn path(xs: &[f64]) -> Path {
        Path {
            header: Header::default(),
            poses: xs
                .iter()
                .map(|&x| PoseStamped {
                    header: Header::default(),
                    pose: Pose {
                        position: Point { x, y: 0.0, z: 0.0 },
                        ..Default::default()
                    },
                })
                .collect(),
        }
    }

    #[test]
    fn a_dense_path_is_thinned_to_the_spacing_keeping_both_ends() {
        // Every 5 cm over 2.02 m, thinned at 0.5 m: 0, 0.5, 1.0, 1.5, 2.0 and the end 2.02
        // replacing 2.0 (closer than half the spacing).
        let xs: Vec<f64> = (0..=40).map(|i| i as f64 * 0.05).chain([2.02]).collect();
        let mut out = Vec::new();
        route_nodes(&path(&xs), 0.5, &mut out);
        let got: Vec<f64> = out.iter().map(|p| (p.x * 100.0).round() / 100.0).collect();
        assert_eq!(got, [0.0, 0.5, 1.0, 1.5, 2.02]);
    }

    #[test]
    fn a_command_is_a_body_frame_twist_and_a_plan_a_path() {
        let t = twist(Command::new(0.7, -0.3));
        assert_eq!((t.linear.x, t.linear.y, t.angular.z), (0.7, 0.0, -0.3));
        let plan = Plan {
            robot_id: 0,
            states: vec![FPose::new(1.0, 2.0, 0.0), FPose::new(1.2, 2.0, 0.1)],
            margin_m: 0.0,
        };
        let p = plan_path(&plan, &header(0, "map"));
        assert_eq!(p.poses.len(), 2);
        assert_eq!(p.poses[1].pose.position.x, 1.2);
        assert!((p.poses[1].pose.orientation.yaw() - 0.1).abs() < 1e-12);
    }

    #[test]
    fn each_ellipse_is_a_cylinder_of_its_diameters_fading_with_the_step() {
        let e = Ellipse {
            centre: DVec2::new(3.0, 4.0),
            semi_axes: DVec2::new(0.5, 0.25),
            angle: 0.4,
            weight: 1.0,
        };
        let f = ObstacleForecast {
            slots: vec![vec![e], vec![e, e]],
        };
        let m = ellipse_markers(&f, &header(0, "map"));
        assert_eq!(m.markers.len(), 4, "DELETEALL + 3 ellipses");
        assert_eq!(m.markers[0].action, Marker::DELETEALL);
        let first = &m.markers[1];
        assert_eq!((first.scale.x, first.scale.y), (1.0, 0.5));
        assert!((first.pose.orientation.yaw() - 0.4).abs() < 1e-12);
        assert!(m.markers[2].color.a < first.color.a);
        assert_eq!((m.markers[3].ns.as_str(), m.markers[3].id), ("step_1", 1));
    }
}
