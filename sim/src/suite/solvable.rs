//! The solvability check: a robot that waits long enough can pass (see the module docs of
//! [`crate::suite`] for the rules, numbered as here).

use super::routes::{length, nearest, samples};
use crate::scenario::Scenario;
use fonav_rt_config::Config;
use fonav_shared_types::geometry::StaticMap;
use glam::DVec2;

/// Sample spacing along a person's path, m.
const SAMPLE_M: f64 = 0.1;

/// The sizes and speeds the rules use, read from a configuration.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Sizes {
    /// Robot radius, m.
    pub(crate) robot: f64,
    /// Person radius, m.
    pub(crate) person: f64,
    /// Nominal robot speed (ratio · v_max), m/s.
    pub(crate) v_nom: f64,
    /// Time lost accelerating to the nominal speed, s (v_nom / (2 · acc_max)).
    pub(crate) lag_s: f64,
}

impl Sizes {
    pub(crate) fn of(config: &Config) -> Self {
        let v_nom = config.robot.nominal_speed_ratio * config.robot.v_max_m_s.get();
        Self {
            robot: config.robot.radius_m.get(),
            person: config.pedestrian.radius_m.get(),
            v_nom,
            lag_s: v_nom / (2.0 * config.robot.acc_max_m_s2.get()),
        }
    }

    /// Closest a person may come to a robot's start or goal, and the distance within which a
    /// person counts as on a robot's route: r_robot + r_person + 0.2 m.
    fn keep_off(&self) -> f64 {
        self.robot + self.person + 0.2
    }
}

/// One robot's route as the rules see it: start, goal and the polyline start → route.
#[derive(Debug, Clone)]
pub(crate) struct RobotPath {
    pub(crate) start: DVec2,
    pub(crate) goal: DVec2,
    pub(crate) path: Vec<DVec2>,
}

impl RobotPath {
    pub(crate) fn new(start: DVec2, route: &[DVec2]) -> Self {
        let mut path = vec![start];
        path.extend(route.iter().copied().skip_while(|&p| p == start));
        Self {
            start,
            goal: route.last().copied().unwrap_or(start),
            path,
        }
    }
}

/// Rules 2 and 3 for one person: `path` is the polyline start → route, `rests` where it stands
/// (end of its route, pause spot).
pub(crate) fn check_person(
    map: &StaticMap,
    robots: &[RobotPath],
    path: &[DVec2],
    rests: &[DVec2],
    sizes: Sizes,
) -> Result<(), String> {
    let near = sizes.keep_off();
    let aside = sizes.robot + sizes.person + 0.15;
    let room = sizes.robot + 0.05;
    let mut points = samples(path, SAMPLE_M);
    points.extend_from_slice(rests);
    for p in points {
        for (r, robot) in robots.iter().enumerate() {
            for (what, q) in [("start", robot.start), ("goal", robot.goal)] {
                if p.distance(q) < near {
                    return Err(format!(
                        "({:.2}, {:.2}) comes within {near:.2} m of robot {r}'s {what}",
                        p.x, p.y
                    ));
                }
            }
            let (d, _, normal) = nearest(&robot.path, p);
            if d < near {
                let free = |c: DVec2| map.boundary.contains(c) && map.obstacle_distance(c) >= room;
                if !free(p + aside * normal) && !free(p - aside * normal) {
                    return Err(format!(
                        "no room to pass robot {r} beside ({:.2}, {:.2}): neither side {aside:.2} m \
                         across its route is {room:.2} m clear of obstacles",
                        p.x, p.y
                    ));
                }
            }
        }
    }
    Ok(())
}

fn robot_paths(scenario: &Scenario) -> Vec<RobotPath> {
    scenario
        .file
        .robots
        .iter()
        .zip(&scenario.robot_routes)
        .map(|(r, route)| RobotPath::new(DVec2::from(r.start), route))
        .collect()
}

/// A person's resolved path (start → route) and resting spots (end of route, pause node).
fn person_path(scenario: &Scenario, i: usize) -> (Vec<DVec2>, Vec<DVec2>) {
    let mut path = vec![scenario.person_starts[i]];
    path.extend_from_slice(&scenario.person_routes[i]);
    let mut rests = vec![*path.last().unwrap_or(&DVec2::ZERO)];
    let entry = &scenario.file.people[i];
    if let (Some(node), Some(_)) = (entry.pause_at, entry.pause_s)
        && let Some(k) = entry.route.iter().position(|&n| n == node)
    {
        rests.push(scenario.person_routes[i][k]);
    }
    (path, rests)
}

/// When the last person reaches its resting place: start delay + path length / speed + pause.
fn last_person_rest_s(scenario: &Scenario, config: &Config) -> f64 {
    (0..scenario.file.people.len())
        .map(|i| {
            let entry = &scenario.file.people[i];
            let speed = scenario.person_speeds[i].unwrap_or(config.pedestrian.speed_m_s.get());
            let (path, _) = person_path(scenario, i);
            entry.start_delay_s.unwrap_or(0.0)
                + length(&path) / speed
                + entry.pause_s.unwrap_or(0.0)
        })
        .fold(0.0, f64::max)
}

/// The time limit rule 5 asks for: the smallest multiple of 5 s (at least 30 s) that is, for
/// every robot, >= its start delay + route length / (0.5 · nominal speed) and >= the last
/// person's arrival at its resting place + route length / nominal speed + 10 s.
pub fn required_time_limit(scenario: &Scenario, config: &Config) -> f64 {
    let sizes = Sizes::of(config);
    let people = last_person_rest_s(scenario, config);
    let need = scenario
        .file
        .robots
        .iter()
        .zip(robot_paths(scenario))
        .map(|(r, p)| {
            let len = length(&p.path);
            let alone = r.start_delay_s.unwrap_or(0.0) + len / (0.5 * sizes.v_nom);
            alone.max(people + len / sizes.v_nom + 10.0)
        })
        .fold(30.0, f64::max);
    ((need - 1e-9) / 5.0).ceil() * 5.0
}

/// Checks that a robot that waits long enough can finish `scenario` (`Err` says why not):
///
/// 1. every robot starts in free space (obstacles inflated by its radius) and every leg of its
///    route is clear of those inflated obstacles;
/// 2. no person's path (start → route, sampled every 0.1 m) or resting place (end of route,
///    pause node) comes within r_robot + r_person + 0.2 m of a robot's start or goal;
/// 3. wherever a person's path or resting place comes that close to a robot's route, one of the
///    two points r_robot + r_person + 0.15 m across the route from the person is inside the
///    boundary and at least r_robot + 0.05 m from every obstacle (room to pass);
/// 4. every robot's start and goal are at least 2·r_robot + 0.3 m from the other robots'
///    routes (a parked or waiting robot must not block another);
/// 5. the time limit (the file's, else the configuration's) is at least
///    [`required_time_limit`].
pub fn check_solvable(scenario: &Scenario, config: &Config) -> Result<(), String> {
    let sizes = Sizes::of(config);
    let map = &scenario.map.geometry;
    let inflated = map.inflated(sizes.robot);
    let robots = robot_paths(scenario);
    for (r, robot) in robots.iter().enumerate() {
        if !inflated.is_free(robot.start) {
            return Err(format!("robot {r}'s start is not in free space"));
        }
        for w in robot.path.windows(2) {
            if !inflated.segment_clear(w[0], w[1]) || !inflated.is_free(w[1]) {
                return Err(format!(
                    "robot {r}'s leg ({:.2}, {:.2}) → ({:.2}, {:.2}) is not clear of obstacles \
                     inflated by {} m",
                    w[0].x, w[0].y, w[1].x, w[1].y, sizes.robot
                ));
            }
        }
    }
    for i in 0..scenario.file.people.len() {
        let (path, rests) = person_path(scenario, i);
        check_person(map, &robots, &path, &rests, sizes)
            .map_err(|e| format!("people[{i}]: {e}"))?;
    }
    let apart = 2.0 * sizes.robot + 0.3;
    for (a, ra) in robots.iter().enumerate() {
        for (b, rb) in robots.iter().enumerate() {
            for (what, q) in [("start", ra.start), ("goal", ra.goal)] {
                if a != b && nearest(&rb.path, q).0 < apart {
                    return Err(format!(
                        "robot {a}'s {what} is within {apart:.2} m of robot {b}'s route"
                    ));
                }
            }
        }
    }
    let limit = scenario
        .file
        .time_limit_s
        .unwrap_or(config.eval.time_limit_s.get());
    let need = required_time_limit(scenario, config);
    if limit + 1e-9 < need {
        return Err(format!("time limit {limit} s is under the {need} s needed"));
    }
    Ok(())
}
