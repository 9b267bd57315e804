//! The generator's building blocks: a random robot route, side branches at its nodes, random
//! walks away from a node, and placing a person on its path so that it reaches the interaction
//! point when the robot does.

use super::routes::{Roads, arclengths, length, point_at};
use super::solvable::{RobotPath, Sizes, check_person};
use crate::map::Map;
use crate::scenario::{PersonEntry, RobotEntry};
use glam::DVec2;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use std::collections::BTreeSet;

/// Shortest robot route, m.
pub(crate) const MIN_ROBOT_ROUTE_M: f64 = 15.0;
/// Half-width of the seeded timing jitter, s.
pub(crate) const JITTER_S: f64 = 1.5;

/// Rounds to millimetres (positions) so the TOML stays short and exact.
pub(crate) fn mm(v: f64) -> f64 {
    (v * 1000.0).round() / 1000.0
}

/// Rounds to 0.01 (speeds, seconds, degrees).
pub(crate) fn centi(v: f64) -> f64 {
    (v * 100.0).round() / 100.0
}

/// One robot being built: its route (node ids), positions and start delay.
#[derive(Debug, Clone)]
pub(crate) struct Drive {
    pub(crate) route: Vec<u32>,
    pub(crate) poly: Vec<DVec2>,
    pub(crate) cum: Vec<f64>,
    pub(crate) delay_s: f64,
}

impl Drive {
    pub(crate) fn new(roads: &Roads, route: Vec<u32>, delay_s: f64) -> Self {
        let poly = roads.poly(&route);
        let cum = arclengths(&poly);
        Self {
            route,
            poly,
            cum,
            delay_s,
        }
    }

    /// When the robot, at its nominal speed, reaches arc length `s` of its route.
    pub(crate) fn time_at(&self, s: f64, sizes: Sizes) -> f64 {
        self.delay_s + sizes.lag_s + s / sizes.v_nom
    }

    pub(crate) fn entry(&self) -> RobotEntry {
        let d = self.poly[1] - self.poly[0];
        RobotEntry {
            start: [mm(self.poly[0].x), mm(self.poly[0].y)],
            heading_deg: centi(d.y.atan2(d.x).to_degrees()),
            route: self.route.clone(),
            start_delay_s: (self.delay_s > 0.0).then(|| centi(self.delay_s)),
        }
    }

    pub(crate) fn path(&self) -> RobotPath {
        RobotPath::new(self.poly[0], &self.poly)
    }

    /// Indices of interior nodes (not the first or last) with their side branches: usable
    /// walking neighbours that are not the route's previous or next node.
    pub(crate) fn sides(&self, roads: &Roads) -> Vec<(usize, Vec<u32>)> {
        (1..self.route.len() - 1)
            .map(|k| {
                let side = roads
                    .walk
                    .neighbours(self.route[k])
                    .iter()
                    .copied()
                    .filter(|n| *n != self.route[k - 1] && *n != self.route[k + 1])
                    .collect();
                (k, side)
            })
            .collect()
    }

    /// Interior node indices where the route turns by more than 30°.
    pub(crate) fn corners(&self) -> Vec<usize> {
        (1..self.route.len() - 1)
            .filter(|&k| {
                let a = self.poly[k] - self.poly[k - 1];
                let b = self.poly[k + 1] - self.poly[k];
                a.angle_to(b).abs() > 30f64.to_radians()
            })
            .collect()
    }
}

/// The state of one scenario being built.
pub(crate) struct Ctx<'a> {
    pub(crate) map: &'a Map,
    pub(crate) roads: &'a Roads,
    pub(crate) sizes: Sizes,
    pub(crate) rng: ChaCha8Rng,
}

impl Ctx<'_> {
    pub(crate) fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.rng.random_range(lo..=hi)
    }

    pub(crate) fn jitter(&mut self) -> f64 {
        self.uniform(-JITTER_S, JITTER_S)
    }

    pub(crate) fn pick<T: Copy>(&mut self, items: &[T]) -> Option<T> {
        (!items.is_empty()).then(|| items[self.rng.random_range(0..items.len())])
    }

    /// The nodes robots may use, less `avoid`.
    pub(crate) fn drive_nodes_except(&self, avoid: &BTreeSet<u32>) -> Vec<u32> {
        let mut nodes = self.roads.drive.nodes();
        nodes.retain(|n| !avoid.contains(n));
        nodes
    }

    /// A random robot route of at least 15 m between two usable nodes (a shortest path),
    /// avoiding `avoid` as start and goal.
    pub(crate) fn robot_route(&mut self, avoid: &BTreeSet<u32>) -> Option<Drive> {
        let nodes = self.drive_nodes_except(avoid);
        for _ in 0..40 {
            let (a, b) = (self.pick(&nodes)?, self.pick(&nodes)?);
            if self
                .roads
                .drive
                .distance(a, b)
                .is_some_and(|d| d >= MIN_ROBOT_ROUTE_M)
            {
                let route = self.roads.drive.path(self.roads, a, b)?;
                return Some(Drive::new(self.roads, route, 0.0));
            }
        }
        None
    }

    /// A random walk `[from, first, …]` on the people's graph that does not revisit a node and
    /// prefers nodes outside `avoid`, until it is `want_m` long or stuck.
    pub(crate) fn walk_away(
        &mut self,
        from: u32,
        first: u32,
        want_m: f64,
        avoid: &BTreeSet<u32>,
    ) -> Vec<u32> {
        let mut out = vec![from, first];
        let mut len = self.roads.pos(from).distance(self.roads.pos(first));
        while len < want_m {
            let last = out[out.len() - 1];
            let fresh: Vec<u32> = self
                .roads
                .walk
                .neighbours(last)
                .iter()
                .copied()
                .filter(|n| !out.contains(n))
                .collect();
            let off: Vec<u32> = fresh
                .iter()
                .copied()
                .filter(|n| !avoid.contains(n))
                .collect();
            let Some(next) = self.pick(if off.is_empty() { &fresh } else { &off }) else {
                break;
            };
            len += self.roads.pos(last).distance(self.roads.pos(next));
            out.push(next);
        }
        out
    }

    /// The path `[…, from]` that leads into `from` through `first` (a walk away, reversed).
    pub(crate) fn walk_in(
        &mut self,
        from: u32,
        first: u32,
        want_m: f64,
        avoid: &BTreeSet<u32>,
    ) -> Vec<u32> {
        let mut w = self.walk_away(from, first, want_m, avoid);
        w.reverse();
        w
    }

    /// Rules 2 and 3 for a person walking `nodes` from `start`, against `drives`.
    pub(crate) fn person_ok(&self, drives: &[Drive], person: &PersonEntry) -> bool {
        let mut path = vec![DVec2::from(person.start)];
        path.extend(self.roads.poly(&person.route));
        let mut rests = vec![*path.last().unwrap_or(&DVec2::ZERO)];
        if let Some(node) = person.pause_at {
            rests.push(self.roads.pos(node));
        }
        let robots: Vec<RobotPath> = drives.iter().map(Drive::path).collect();
        check_person(&self.map.geometry, &robots, &path, &rests, self.sizes).is_ok()
    }
}

/// Least time a person placed without a given start is in view before the meeting, s: a robot
/// at v_max needs one tick to see them move and 1.5 s to stand.
const MIN_IN_VIEW_S: f64 = 2.0;

/// Places a person on the node path `nodes` so that it reaches arc length `x` of that path at
/// time `t` at `speed`: it starts at arc length `start_s` (or as far upstream as needed, at most
/// the path's beginning) and waits out the rest of the time as `start_delay_s`.
pub(crate) fn place(
    roads: &Roads,
    nodes: &[u32],
    speed: f64,
    x: f64,
    t: f64,
    start_s: Option<f64>,
) -> Option<PersonEntry> {
    let speed = centi(speed);
    let poly = roads.poly(nodes);
    let total = length(&poly);
    if !(x >= 0.0 && x <= total + 1e-9 && t.is_finite()) {
        return None;
    }
    let s = start_s.unwrap_or(x - speed * t).clamp(0.0, x);
    let (p, leg) = point_at(&poly, s);
    let cum = arclengths(&poly);
    let route = if (cum[leg] - s).abs() < 1e-9 {
        nodes[leg..].to_vec()
    } else {
        nodes[leg + 1..].to_vec()
    };
    if route.is_empty() {
        return None;
    }
    let delay = t - (x - s) / speed;
    // Someone who waits out of view (no start given) comes into view long enough before the
    // meeting for a robot to notice and stop: not materialising on its route.
    if delay < -1e-6 || (start_s.is_none() && delay >= 0.05 && (x - s) / speed < MIN_IN_VIEW_S) {
        return None;
    }
    Some(PersonEntry {
        start: [mm(p.x), mm(p.y)],
        route,
        speed_m_s: Some(centi(speed)),
        start_delay_s: (delay >= 0.05).then(|| centi(delay)),
        ..PersonEntry::default()
    })
}

/// The set of a route's nodes.
pub(crate) fn node_set(routes: &[&Drive]) -> BTreeSet<u32> {
    routes
        .iter()
        .flat_map(|d| d.route.iter().copied())
        .collect()
}
