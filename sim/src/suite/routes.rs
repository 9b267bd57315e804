//! The map's route graph as the generator uses it (shortest paths by edge length, with
//! `petgraph`), and the polyline arithmetic both the generator and the solvability check need.

use crate::map::Map;
use fonav_shared_types::geometry::StaticMap;
use glam::DVec2;
use petgraph::graph::{NodeIndex, UnGraph};
use std::collections::BTreeMap;

/// One usable sub-graph: the nodes that are in free space for a body of some radius and the
/// edges whose straight leg stays clear for it, with all-pairs shortest distances.
#[derive(Debug, Clone)]
pub(crate) struct Net {
    /// Node → neighbours, ascending (only usable nodes and edges).
    adj: BTreeMap<u32, Vec<u32>>,
    /// (from, to) → shortest distance, for every connected pair.
    dist: BTreeMap<(u32, u32), f64>,
}

impl Net {
    fn new(map: &Map, clearance: &StaticMap) -> Self {
        let graph = &map.graph;
        let ok_node = |id: u32| graph.node(id).is_some_and(|p| clearance.is_free(p));
        let mut adj: BTreeMap<u32, Vec<u32>> = graph
            .node_ids()
            .filter(|&id| ok_node(id))
            .map(|id| (id, Vec::new()))
            .collect();
        let mut g: UnGraph<u32, f64> = UnGraph::new_undirected();
        let index: BTreeMap<u32, NodeIndex> = adj.keys().map(|&id| (id, g.add_node(id))).collect();
        for &[a, b] in graph.edges() {
            let (Some(pa), Some(pb)) = (graph.node(a), graph.node(b)) else {
                continue;
            };
            if a == b || !ok_node(a) || !ok_node(b) || !clearance.segment_clear(pa, pb) {
                continue;
            }
            if adj[&a].contains(&b) {
                continue;
            }
            for (from, to) in [(a, b), (b, a)] {
                if let Some(v) = adj.get_mut(&from) {
                    v.push(to);
                }
            }
            g.add_edge(index[&a], index[&b], pa.distance(pb));
        }
        for v in adj.values_mut() {
            v.sort_unstable();
        }
        let mut dist = BTreeMap::new();
        for (&from, &i) in &index {
            let scores = petgraph::algo::dijkstra(&g, i, None, |e| *e.weight());
            for (j, d) in scores {
                dist.insert((from, g[j]), d);
            }
        }
        Self { adj, dist }
    }

    /// Usable node ids, ascending.
    pub(crate) fn nodes(&self) -> Vec<u32> {
        self.adj.keys().copied().collect()
    }

    /// Usable neighbours of `id`, ascending.
    pub(crate) fn neighbours(&self, id: u32) -> &[u32] {
        self.adj.get(&id).map_or(&[], Vec::as_slice)
    }

    /// Shortest distance from `a` to `b`, if connected.
    pub(crate) fn distance(&self, a: u32, b: u32) -> Option<f64> {
        self.dist.get(&(a, b)).copied()
    }

    /// A shortest path from `a` to `b` as node ids (ties broken towards the lower id), if
    /// connected.
    pub(crate) fn path(&self, roads: &Roads, a: u32, b: u32) -> Option<Vec<u32>> {
        self.distance(a, b)?;
        let mut out = vec![a];
        let mut u = a;
        while u != b {
            let du = self.distance(u, b)?;
            let next = self.neighbours(u).iter().copied().find(|&v| {
                self.distance(v, b)
                    .is_some_and(|dv| (roads.pos(u).distance(roads.pos(v)) + dv - du).abs() < 1e-9)
            })?;
            out.push(next);
            u = next;
        }
        Some(out)
    }
}

/// The map's graph for robots (legs clear of obstacles inflated by the robot radius) and for
/// people (inflated by the person radius).
#[derive(Debug, Clone)]
pub(crate) struct Roads {
    pos: BTreeMap<u32, DVec2>,
    /// Robots' sub-graph.
    pub(crate) drive: Net,
    /// People's sub-graph.
    pub(crate) walk: Net,
}

impl Roads {
    /// The usable graphs of `map` for the given body radii.
    pub(crate) fn new(map: &Map, robot_radius: f64, person_radius: f64) -> Self {
        Self {
            pos: map.graph.nodes().collect(),
            drive: Net::new(map, &map.geometry.inflated(robot_radius)),
            walk: Net::new(map, &map.geometry.inflated(person_radius)),
        }
    }

    /// Position of node `id` (the origin for an unknown id).
    pub(crate) fn pos(&self, id: u32) -> DVec2 {
        self.pos.get(&id).copied().unwrap_or(DVec2::ZERO)
    }

    /// Positions of a route.
    pub(crate) fn poly(&self, ids: &[u32]) -> Vec<DVec2> {
        ids.iter().map(|&id| self.pos(id)).collect()
    }
}

/// Length of a polyline.
pub(crate) fn length(path: &[DVec2]) -> f64 {
    path.windows(2).map(|w| w[0].distance(w[1])).sum()
}

/// Arc length at each vertex of a polyline (the first is 0).
pub(crate) fn arclengths(path: &[DVec2]) -> Vec<f64> {
    let mut out = Vec::with_capacity(path.len());
    let mut s = 0.0;
    for (i, p) in path.iter().enumerate() {
        if i > 0 {
            s += path[i - 1].distance(*p);
        }
        out.push(s);
    }
    out
}

/// The point at arc length `s` (clamped) and the leg it lies on: `(point, i)` with the point on
/// `path[i] → path[i + 1]`, `i` the last vertex at or before `s`.
pub(crate) fn point_at(path: &[DVec2], s: f64) -> (DVec2, usize) {
    let cum = arclengths(path);
    let n = path.len();
    if n < 2 || s <= 0.0 {
        return (path.first().copied().unwrap_or(DVec2::ZERO), 0);
    }
    for i in 0..n - 1 {
        if s < cum[i + 1] {
            let t = (s - cum[i]) / (cum[i + 1] - cum[i]);
            return (path[i].lerp(path[i + 1], t), i);
        }
    }
    (path[n - 1], n - 1)
}

/// Points along a polyline every `step` metres, both ends included.
pub(crate) fn samples(path: &[DVec2], step: f64) -> Vec<DVec2> {
    let mut out = vec![path.first().copied().unwrap_or(DVec2::ZERO)];
    for w in path.windows(2) {
        let d = w[0].distance(w[1]);
        let k = (d / step).ceil().max(1.0) as usize;
        out.extend((1..=k).map(|j| w[0].lerp(w[1], j as f64 / k as f64)));
    }
    out
}

/// The nearest point of a polyline to `p`: `(distance, arc length there, unit normal of that
/// leg)`.
pub(crate) fn nearest(path: &[DVec2], p: DVec2) -> (f64, f64, DVec2) {
    if path.len() < 2 {
        let q = path.first().copied().unwrap_or(DVec2::ZERO);
        return (q.distance(p), 0.0, DVec2::Y);
    }
    let mut best = (f64::INFINITY, 0.0, DVec2::Y);
    let mut s0 = 0.0;
    for w in path.windows(2) {
        let d = w[1] - w[0];
        let len = d.length();
        let t = if len > 0.0 {
            ((p - w[0]).dot(d) / (len * len)).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let dist = (w[0] + t * d).distance(p);
        if dist < best.0 {
            let normal = d.try_normalize().map_or(DVec2::Y, DVec2::perp);
            best = (dist, s0 + t * len, normal);
        }
        s0 += len;
    }
    best
}

/// The first point of `path` (sampled every `step` m) within `within` m of `other`: its arc
/// length along `path` and the arc length of the nearest point of `other`.
pub(crate) fn first_near(
    path: &[DVec2],
    other: &[DVec2],
    within: f64,
    step: f64,
) -> Option<(f64, f64)> {
    let mut s = 0.0;
    for w in path.windows(2) {
        let d = w[0].distance(w[1]);
        let k = (d / step).ceil().max(1.0) as usize;
        for j in 0..=k {
            let f = j as f64 / k as f64;
            let (dist, so, _) = nearest(other, w[0].lerp(w[1], f));
            if dist < within {
                return Some((s + f * d, so));
            }
        }
        s += d;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn warehouse_shortest_path_from_node_1_to_node_9_goes_down_then_right() {
        // 1 (-4, 12.3) → 2 (-4, 6.8) → 9 (1, 6.8): 5.5 + 5 = 10.5 m; via 8 it is 5 + 5.5 too,
        // so the tie goes to the lower id (2).
        let map = Map::builtin("warehouse").unwrap();
        let roads = Roads::new(&map, 0.25, 0.2);
        assert!((roads.drive.distance(1, 9).unwrap() - 10.5).abs() < 1e-9);
        assert_eq!(roads.drive.path(&roads, 1, 9).unwrap(), vec![1, 2, 9]);
    }

    #[test]
    fn hospital_nodes_inside_walls_are_not_usable() {
        // Node 16 (-3, 0.05) lies inside the central block obstacles[1]; node 4 in the top wall.
        let map = Map::builtin("hospital").unwrap();
        let roads = Roads::new(&map, 0.25, 0.2);
        assert!(!roads.walk.nodes().contains(&16));
        assert!(!roads.walk.nodes().contains(&4));
        assert!(roads.drive.nodes().contains(&17));
    }

    #[test]
    fn polyline_helpers_on_an_l() {
        let l = [DVec2::ZERO, DVec2::new(4.0, 0.0), DVec2::new(4.0, 3.0)];
        assert_eq!(length(&l), 7.0);
        assert_eq!(point_at(&l, 5.0), (DVec2::new(4.0, 1.0), 1));
        assert_eq!(point_at(&l, 4.0), (DVec2::new(4.0, 0.0), 1));
        let (d, s, n) = nearest(&l, DVec2::new(2.0, 1.0));
        assert_eq!((d, s, n), (1.0, 2.0, DVec2::Y));
        assert_eq!(samples(&l, 1.0).len(), 8);
    }
}
