//! The 3D scene of an episode as `foxglove.SceneUpdate`s: the static map once, then per tick
//! the robots, the people, each robot's plan and the forecast ellipses the controllers saw.

use super::EpisodeView;
use super::foxglove::{
    ArrowPrimitive, Color, CylinderPrimitive, LinePrimitive, LineType, Pose, SceneEntity,
    SceneUpdate, Time,
};
use fonav_shared_types::{Ellipse, Plan};

/// Robot colours by id (the GIFs' palette).
const ROBOT_RGB: [(u8, u8, u8); 4] = [
    (31, 119, 180),
    (44, 160, 44),
    (148, 103, 189),
    (255, 127, 14),
];
/// People and their predicted ellipses.
const PERSON_RGB: (u8, u8, u8) = (214, 39, 40);
/// Walls and obstacle outlines.
const WALL_RGB: (u8, u8, u8) = (60, 60, 60);
/// A person is drawn this tall, m.
const PERSON_HEIGHT_M: f64 = 1.7;
/// A robot's body is drawn this tall, m.
const ROBOT_HEIGHT_M: f64 = 0.4;
/// Forecast ellipses are discs this thick, m.
const ELLIPSE_HEIGHT_M: f64 = 0.02;

fn robot_colour(i: usize, a: f64) -> Color {
    let (r, g, b) = ROBOT_RGB[i % ROBOT_RGB.len()];
    Color::rgb8(r, g, b, a)
}

fn person_colour(a: f64) -> Color {
    let (r, g, b) = PERSON_RGB;
    Color::rgb8(r, g, b, a)
}

/// The map as outlines (`map`, frame-locked) and each robot's reference route (`route/<i>`).
pub(crate) fn map_update(ep: &EpisodeView<'_>, t: Time) -> SceneUpdate {
    let geometry = &ep.scenario.map.geometry;
    let (r, g, b) = WALL_RGB;
    let wall = Color::rgb8(r, g, b, 1.0);
    let outline = |vs: &[glam::DVec2]| {
        LinePrimitive::planar(
            LineType::Loop,
            vs.iter().map(|v| (v.x, v.y)),
            0.0,
            0.05,
            wall,
        )
    };
    let mut map = SceneEntity::new("map", t)
        .with_meta("name", &geometry.name)
        .with_meta("scenario", &ep.scenario.file.name);
    map.frame_locked = true;
    map.lines.push(outline(geometry.boundary.vertices()));
    map.lines
        .extend(geometry.obstacles.iter().map(|o| outline(o.vertices())));
    let mut entities = vec![map];
    for (i, task) in ep.tasks.iter().enumerate() {
        let mut route = SceneEntity::new(format!("route/{i}"), t);
        route.frame_locked = true;
        route.lines.push(LinePrimitive::planar(
            LineType::Strip,
            task.reference.iter().map(|s| (s.position.x, s.position.y)),
            0.01,
            0.03,
            robot_colour(i, 0.35),
        ));
        entities.push(route);
    }
    SceneUpdate {
        deletions: [],
        entities,
    }
}

/// Tick `k` of the episode: every robot (`robot/<i>`) and person (`person/<j>`, empty while
/// absent) and, where the episode was watched in-process, each robot's plan (`plan/<i>`, empty
/// without one) and the forecast (`forecast`) of the controllers' tick `k`.
pub(crate) fn scene_update(ep: &EpisodeView<'_>, k: usize, t: Time) -> SceneUpdate {
    let robot_r = ep.config.robot.radius_m.get();
    let person_r = ep.config.pedestrian.radius_m.get();
    let mut entities = Vec::new();
    for (i, trace) in ep.record.robots.iter().enumerate() {
        let Some(p) = trace.poses.get(k).or(trace.poses.last()) else {
            continue;
        };
        let done = trace.completed_at.is_some_and(|c| k as u64 >= c);
        entities.push(robot(i, p, robot_r, t).with_meta("done", done));
    }
    let people = ep.record.people.get(k).map_or(&[][..], Vec::as_slice);
    for (j, p) in people.iter().enumerate() {
        let mut e = SceneEntity::new(format!("person/{j}"), t);
        if ep.record.person_present(j, k) {
            e.cylinders.push(CylinderPrimitive::upright(
                (p[0], p[1]),
                (2.0 * person_r, 2.0 * person_r),
                0.0,
                0.0,
                PERSON_HEIGHT_M,
                person_colour(0.9),
            ));
        }
        entities.push(e);
    }
    if let Some(seen) = ep.seen {
        let now = seen.get(k);
        for i in 0..ep.record.robots.len() {
            let plan = now.and_then(|s| s.plans.iter().find(|p| p.robot_id as usize == i));
            entities.push(plan_entity(i, plan, t));
        }
        entities.push(forecast_entity(now.map_or(&[][..], |s| &s.forecast[..]), t));
    }
    SceneUpdate {
        deletions: [],
        entities,
    }
}

/// A robot: its disc (the collision radius) and an arrow along its heading.
pub(crate) fn robot(i: usize, p: &fonav_shared_types::Pose, radius: f64, t: Time) -> SceneEntity {
    let mut e = SceneEntity::new(format!("robot/{i}"), t);
    e.cylinders.push(CylinderPrimitive::upright(
        (p.x, p.y),
        (2.0 * radius, 2.0 * radius),
        0.0,
        0.0,
        ROBOT_HEIGHT_M,
        robot_colour(i, 0.9),
    ));
    e.arrows.push(ArrowPrimitive {
        pose: Pose::planar(p.x, p.y, ROBOT_HEIGHT_M + 0.05, p.theta),
        shaft_length: 1.4 * radius,
        shaft_diameter: 0.08,
        head_length: 0.6 * radius,
        head_diameter: 0.2,
        color: Color::rgb8(0, 0, 0, 1.0),
    });
    e
}

fn plan_entity(i: usize, plan: Option<&Plan>, t: Time) -> SceneEntity {
    let mut e = SceneEntity::new(format!("plan/{i}"), t);
    if let Some(plan) = plan {
        e.lines.push(LinePrimitive::planar(
            LineType::Strip,
            plan.states.iter().map(|s| (s.x, s.y)),
            0.05,
            0.05,
            robot_colour(i, 1.0),
        ));
    }
    e
}

/// Every ellipse of every slot as a flat elliptic disc: slot 0 (the people now) strongest,
/// later slots fainter, each scaled by its mode weight.
fn forecast_entity(slots: &[Vec<Ellipse>], t: Time) -> SceneEntity {
    let n: usize = slots.iter().map(Vec::len).sum();
    let mut e = SceneEntity::new("forecast", t)
        .with_meta("slots", slots.len())
        .with_meta("ellipses", n);
    for (s, slot) in slots.iter().enumerate() {
        let fade = if s == 0 {
            0.6
        } else {
            0.25 * (1.0 - s as f64 / 21.0).max(0.1)
        };
        for el in slot {
            e.cylinders.push(CylinderPrimitive::upright(
                (el.centre.x, el.centre.y),
                (2.0 * el.semi_axes.x, 2.0 * el.semi_axes.y),
                el.angle,
                // Later slots a hair higher, so overlapping discs do not flicker.
                0.001 * s as f64,
                ELLIPSE_HEIGHT_M,
                person_colour(fade * el.weight.clamp(0.2, 1.0)),
            ));
        }
    }
    e
}
