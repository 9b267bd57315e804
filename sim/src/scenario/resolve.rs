//! Validation of a parsed scenario and what it resolves to: routes in metres, group formations
//! (members offset side by side or one behind the other), speeds and timings.

use super::{Formation, PersonEntry, Scenario, ScenarioFile};
use crate::error::SimError;
use crate::map::Map;
use glam::DVec2;

/// Walking speeds a scenario may give a person, m/s (the configuration's own range).
const SPEED_RANGE: (f64, f64) = (0.0, 3.0);

struct Check<'a> {
    origin: &'a str,
    map: &'a Map,
}

impl Check<'_> {
    fn invalid(&self, key: String, message: String) -> SimError {
        SimError::Invalid {
            file: self.origin.to_string(),
            key,
            message,
        }
    }

    /// A start must be finite, inside the boundary and outside every obstacle polygon.
    fn start(&self, key: String, p: DVec2) -> Result<(), SimError> {
        if !p.is_finite() {
            return Err(self.invalid(key, "start must be finite".into()));
        }
        let g = &self.map.geometry;
        if !g.boundary.contains(p) {
            return Err(self.invalid(
                key,
                format!("({}, {}) is outside the {} map", p.x, p.y, g.name),
            ));
        }
        if let Some(i) = g.obstacles.iter().position(|o| o.contains(p)) {
            return Err(self.invalid(
                key,
                format!(
                    "({:.3}, {:.3}) is inside obstacles[{i}] of the {} map",
                    p.x, p.y, g.name
                ),
            ));
        }
        Ok(())
    }

    fn route(&self, key: String, route: &[u32]) -> Result<Vec<DVec2>, SimError> {
        if route.is_empty() {
            return Err(self.invalid(key, "route is empty".into()));
        }
        self.map
            .graph
            .route(route)
            .map_err(|id| self.invalid(key, format!("node {id} is not in the map's graph")))
    }

    fn duration(&self, key: String, v: Option<f64>) -> Result<(), SimError> {
        match v {
            Some(t) if !(t.is_finite() && t >= 0.0) => {
                Err(self.invalid(key, format!("{t} is not a duration >= 0 s")))
            }
            _ => Ok(()),
        }
    }
}

/// Validates `file` against its map and resolves it.
pub(super) fn resolve(origin: &str, file: ScenarioFile) -> Result<Scenario, SimError> {
    let map = Map::load(&file.map).map_err(|e| SimError::Invalid {
        file: origin.to_string(),
        key: "map".into(),
        message: e.to_string(),
    })?;
    let check = Check { origin, map: &map };
    if let Some(preset) = &file.preset
        && !fonav_rt_config::PRESETS.contains(&preset.as_str())
    {
        return Err(check.invalid(
            "preset".into(),
            format!(
                "unknown preset `{preset}`; known presets: {}",
                fonav_rt_config::PRESETS.join(", ")
            ),
        ));
    }
    if file.robots.is_empty() {
        return Err(check.invalid(
            "robots".into(),
            "a scenario needs at least one robot".into(),
        ));
    }
    if let Some(t) = file.time_limit_s
        && !(t.is_finite() && t > 0.0)
    {
        return Err(check.invalid(
            "time_limit_s".into(),
            format!("{t} is not a positive duration"),
        ));
    }
    let mut robot_routes = Vec::with_capacity(file.robots.len());
    for (i, r) in file.robots.iter().enumerate() {
        if !r.heading_deg.is_finite() {
            return Err(check.invalid(
                format!("robots[{i}].heading_deg"),
                "heading must be finite".into(),
            ));
        }
        check.start(format!("robots[{i}].start"), DVec2::from(r.start))?;
        if r.route.len() < 2 {
            return Err(check.invalid(
                format!("robots[{i}].route"),
                "a robot route needs at least 2 nodes".into(),
            ));
        }
        check.duration(format!("robots[{i}].start_delay_s"), r.start_delay_s)?;
        robot_routes.push(check.route(format!("robots[{i}].route"), &r.route)?);
    }
    let mut person_starts = Vec::with_capacity(file.people.len());
    let mut person_routes = Vec::with_capacity(file.people.len());
    let mut person_speeds = Vec::with_capacity(file.people.len());
    for (i, p) in file.people.iter().enumerate() {
        person(&check, i, p)?;
        person_starts.push(DVec2::from(p.start));
        person_routes.push(check.route(format!("people[{i}].route"), &p.route)?);
        person_speeds.push(p.speed_m_s);
    }
    groups(
        &check,
        &file,
        &mut person_starts,
        &mut person_routes,
        &mut person_speeds,
    )?;
    for (i, s) in person_starts.iter().enumerate() {
        check.start(format!("people[{i}].start"), *s)?;
    }
    Ok(Scenario {
        file,
        map,
        robot_routes,
        person_starts,
        person_routes,
        person_speeds,
    })
}

fn person(check: &Check<'_>, i: usize, p: &PersonEntry) -> Result<(), SimError> {
    if let Some(v) = p.speed_m_s
        && !(v.is_finite() && v > SPEED_RANGE.0 && v <= SPEED_RANGE.1)
    {
        return Err(check.invalid(
            format!("people[{i}].speed_m_s"),
            format!("{v} is outside ({}, {}] m/s", SPEED_RANGE.0, SPEED_RANGE.1),
        ));
    }
    check.duration(format!("people[{i}].start_delay_s"), p.start_delay_s)?;
    check.duration(format!("people[{i}].pause_s"), p.pause_s)?;
    match (p.pause_at, p.pause_s) {
        (Some(node), Some(_)) if !p.route.contains(&node) => Err(check.invalid(
            format!("people[{i}].pause_at"),
            format!("node {node} is not on the person's route {:?}", p.route),
        )),
        (Some(_), None) => Err(check.invalid(
            format!("people[{i}].pause_at"),
            "pause_at needs pause_s (how long to stand there)".into(),
        )),
        (None, Some(_)) => Err(check.invalid(
            format!("people[{i}].pause_s"),
            "pause_s needs pause_at (the route node to stand at)".into(),
        )),
        _ => Ok(()),
    }
}

/// Checks the groups and places their members: member k of n stands (k − (n−1)/2)·spacing to
/// the left of the shared path (abreast), or k·spacing behind the first member (file). A group
/// walks at its slowest member's speed, so it stays together.
fn groups(
    check: &Check<'_>,
    file: &ScenarioFile,
    starts: &mut [DVec2],
    routes: &mut [Vec<DVec2>],
    speeds: &mut [Option<f64>],
) -> Result<(), SimError> {
    for (i, p) in file.people.iter().enumerate() {
        if let Some(g) = &p.group
            && !file.groups.contains_key(g)
        {
            return Err(check.invalid(
                format!("people[{i}].group"),
                format!(
                    "no group `{g}`; groups: {}",
                    file.groups.keys().cloned().collect::<Vec<_>>().join(", ")
                ),
            ));
        }
    }
    for (name, group) in &file.groups {
        let key = format!("groups.{name}");
        if !(group.spacing_m.is_finite() && group.spacing_m > 0.0 && group.spacing_m <= 5.0) {
            return Err(check.invalid(
                format!("{key}.spacing_m"),
                format!("{} is outside (0, 5] m", group.spacing_m),
            ));
        }
        let members: Vec<usize> = (0..file.people.len())
            .filter(|&i| file.people[i].group.as_deref() == Some(name))
            .collect();
        let Some(&first) = members.first() else {
            return Err(check.invalid(key, "the group has no members".into()));
        };
        for &m in &members[1..] {
            let (a, b) = (&file.people[first], &file.people[m]);
            if a.route != b.route || a.start != b.start {
                return Err(check.invalid(
                    format!("people[{m}].group"),
                    format!(
                        "members of group `{name}` share a start and route (people[{first}]'s)"
                    ),
                ));
            }
        }
        let speed = members.iter().filter_map(|&m| speeds[m]).reduce(f64::min);
        let n = members.len() as f64;
        let path: Vec<DVec2> = std::iter::once(starts[first])
            .chain(routes[first].iter().copied())
            .collect();
        for (k, &m) in members.iter().enumerate() {
            let k = k as f64;
            speeds[m] = speed;
            match group.formation {
                Formation::Abreast => {
                    let offset = (k - (n - 1.0) / 2.0) * group.spacing_m;
                    let moved = offset_left(&path, offset);
                    starts[m] = moved[0];
                    routes[m] = moved[1..].to_vec();
                }
                Formation::File => {
                    starts[m] = starts[first] - k * group.spacing_m * first_direction(&path);
                }
            }
        }
    }
    Ok(())
}

/// Direction of the first leg of non-zero length (+x for a path that never moves).
fn first_direction(path: &[DVec2]) -> DVec2 {
    path.windows(2)
        .find_map(|w| (w[1] - w[0]).try_normalize())
        .unwrap_or(DVec2::X)
}

/// The path moved `d` metres to its left: each vertex along the bisector of its two legs'
/// normals (a mitre, its length capped at 2·d at sharp turns).
fn offset_left(path: &[DVec2], d: f64) -> Vec<DVec2> {
    let normal = |a: DVec2, b: DVec2| (b - a).try_normalize().map(|t| t.perp());
    (0..path.len())
        .map(|i| {
            let before = (i > 0).then(|| normal(path[i - 1], path[i])).flatten();
            let after = (i + 1 < path.len())
                .then(|| normal(path[i], path[i + 1]))
                .flatten();
            let n = match (before, after) {
                (Some(a), Some(b)) => {
                    let m = (a + b).try_normalize().unwrap_or(a);
                    m / m.dot(a).max(0.5)
                }
                (Some(a), None) | (None, Some(a)) => a,
                (None, None) => first_direction(path).perp(),
            };
            path[i] + d * n
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_l_path_moved_left_keeps_its_distance_on_both_legs() {
        // East 4 m then north 4 m; 1 m to the left is y = 1 then x = 3.
        let path = [DVec2::ZERO, DVec2::new(4.0, 0.0), DVec2::new(4.0, 4.0)];
        let moved = offset_left(&path, 1.0);
        assert!((moved[0] - DVec2::new(0.0, 1.0)).length() < 1e-12);
        assert!((moved[1] - DVec2::new(3.0, 1.0)).length() < 1e-12);
        assert!((moved[2] - DVec2::new(3.0, 4.0)).length() < 1e-12);
    }
}
