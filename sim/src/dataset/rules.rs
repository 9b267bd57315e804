//! The authors' generation rules per scene: walks on the route graph, waypoint jitter, speeds
//! and stagger, and the crossroad tracks.

use super::generate::SAFETY_CAP_STEPS;
use super::spec::{Scene, TS};
use crate::error::SimError;
use crate::map::Graph;
use crate::pedestrian::Gait;
use glam::DVec2;
use rand::Rng;
use rand::seq::IndexedRandom;
use serde_json::{Value, json};
use std::ops::RangeInclusive;

/// How a graph scene draws its walks and gaits. The authors work in image pixels, so every
/// size is given in pixels and converted with `m_per_px`.
pub(super) struct WalkRules {
    map: &'static str,
    /// Start nodes; `None` = every node of the graph.
    starts: Option<RangeInclusive<u32>>,
    pub(super) per_start: usize,
    edges: RangeInclusive<usize>,
    m_per_px: f64,
    /// Speed = (base + U{1..=extra}) px/s.
    speed_px_s: (u32, u32),
    /// Stagger = (base + U{1..=extra}) px/s.
    stagger_px_s: (u32, u32),
    /// Each route point moves by U{−j..=j} px in x and y.
    jitter_px: i32,
}

/// \[MSC\] `save_WSD_data`: start nodes `range(1, 30)`, `choice(range(8, 12))` edges,
/// vmax = 10 + randint(1, 5), stagger = 3 + randint(1, 5), 0.1 m/px.
pub(super) const WAREHOUSE: WalkRules = WalkRules {
    map: "warehouse",
    starts: Some(1..=29),
    per_start: 20,
    edges: 8..=11,
    m_per_px: 0.1,
    speed_px_s: (10, 5),
    stagger_px_s: (3, 5),
    jitter_px: 0,
};

/// \[MSC\] `save_ZPD_data` + `zospital_object.return_path`: `choice(range(5, 10))` edges,
/// vmax = 8 + randint(1, 14), stagger = 1 + randint(1, 5), ±10 px jitter, 0.05 m/px.
///
/// The authors' script runs 21 start nodes (630 trajectories); the paper says 660, which is all
/// 22 nodes × 30 (§11 G), so every node starts walks here. The reference extraction says speed
/// and stagger were drawn once per call: that is the `zospital_object.py` demo; the dataset
/// function `save_ZPD_data` draws them per trajectory, as done here.
pub(super) const HOSPITAL: WalkRules = WalkRules {
    map: "hospital",
    starts: None,
    per_start: 30,
    edges: 5..=9,
    m_per_px: 0.05,
    speed_px_s: (8, 14),
    stagger_px_s: (1, 5),
    jitter_px: 10,
};

/// \[MSC\] `save_SID_data_v2` case 5: 100 per track, speed √1 = 1 m/s, stagger 0.2 m/s.
pub(super) const CROSSROAD_PER_TRACK: usize = 100;
pub(super) const CROSSROAD_SPEED: f64 = 1.0;
pub(super) const CROSSROAD_STAGGER: f64 = 0.2;
/// The right track's exit height, `uniform(3, 7)` m.
const CROSSROAD_RIGHT_EXIT_Y: (f64, f64) = (3.0, 7.0);

/// The parameters a scene's trajectories are drawn with, for `dataset.json`.
pub(super) fn generation_parameters(scene: Scene) -> Value {
    let common = json!({
        "ts_s": TS,
        "pedestrian": "noisy path follower (AUTHORS_IMPLEMENTATION.md §3.1), no social force",
        "noise": "each step adds s·(1, 1) to the velocity, s = ±U{0..10}/10 · stagger",
        "safety_cap_steps": SAFETY_CAP_STEPS,
    });
    let specific = match scene {
        Scene::Warehouse => WAREHOUSE.describe(),
        Scene::Hospital => HOSPITAL.describe(),
        Scene::Crossroad => json!({
            "map": "crossroad",
            "tracks": ["0 forward: (5,0) → (5,5) → (5,10)", "1 left: (5,0) → (5,5) → (0,5)",
                "2 right: (5,0) → (5,5) → (10, U(3,7))"],
            "per_track": CROSSROAD_PER_TRACK,
            "right_exit_y_m": [CROSSROAD_RIGHT_EXIT_Y.0, CROSSROAD_RIGHT_EXIT_Y.1],
            "speed_m_s": CROSSROAD_SPEED,
            "stagger_m_s": CROSSROAD_STAGGER,
            "noise_frame": "world (the authors simulate in metres, y up)",
        }),
    };
    let mut out = common;
    if let (Value::Object(out), Value::Object(specific)) = (&mut out, specific) {
        out.extend(specific);
    }
    out
}

impl WalkRules {
    pub(super) fn start_nodes(&self, graph: &Graph) -> Result<Vec<u32>, SimError> {
        let Some(starts) = &self.starts else {
            return Ok(graph.node_ids().collect());
        };
        for id in starts.clone() {
            if graph.node(id).is_none() {
                return Err(SimError::Invalid {
                    file: format!("sim/maps/{}.toml", self.map),
                    key: "graph.nodes".into(),
                    message: format!("dataset start node {id} does not exist"),
                });
            }
        }
        Ok(starts.clone().collect())
    }

    fn describe(&self) -> Value {
        let px = |(base, extra): (u32, u32)| {
            let m = |v: u32| f64::from(v) * self.m_per_px;
            json!({
                "rule_px_s": format!("{base} + U{{1..{extra}}}"),
                "range_m_s": [m(base + 1), m(base + extra)],
            })
        };
        json!({
            "map": self.map,
            "start_nodes": match &self.starts {
                Some(r) => json!([r.start(), r.end()]),
                None => json!("all graph nodes"),
            },
            "per_start_node": self.per_start,
            "walk_edges": [self.edges.start(), self.edges.end()],
            "walk": "uniform over unvisited neighbours; a walk that gets stuck ends there",
            "m_per_px": self.m_per_px,
            "speed": px(self.speed_px_s),
            "stagger": px(self.stagger_px_s),
            "waypoint_jitter_m": f64::from(self.jitter_px) * self.m_per_px,
            "noise_frame": "image pixels (y down), i.e. s·(1, −1) in the world, as the authors",
            "drawn": "walk, jitter, speed and stagger per trajectory",
        })
    }

    /// A random route from `start` and the gait to walk it with.
    pub(super) fn draw(
        &self,
        graph: &Graph,
        start: u32,
        rng: &mut impl Rng,
    ) -> Result<(Vec<DVec2>, Gait), SimError> {
        let edges = rng.random_range(self.edges.clone());
        let walk = random_walk(graph, start, edges, rng);
        let mut route = graph.route(&walk).map_err(|id| SimError::Invalid {
            file: format!("sim/maps/{}.toml", self.map),
            key: "graph.nodes".into(),
            message: format!("node {id} does not exist"),
        })?;
        if route.len() < 2 {
            return Err(SimError::Invalid {
                file: format!("sim/maps/{}.toml", self.map),
                key: "graph.edges".into(),
                message: format!("start node {start} has no neighbours, so no walk leaves it"),
            });
        }
        if self.jitter_px > 0 {
            // The start is jittered too: the authors' `return_path` moves every point of the
            // path, and the walker starts at the moved first point.
            let j = self.jitter_px;
            for p in &mut route {
                let d = DVec2::new(
                    f64::from(rng.random_range(-j..=j)),
                    f64::from(rng.random_range(-j..=j)),
                );
                *p += d * self.m_per_px;
            }
        }
        let ((stagger_base, stagger_extra), (speed_base, speed_extra)) =
            (self.stagger_px_s, self.speed_px_s);
        let stagger = f64::from(stagger_base + rng.random_range(1..=stagger_extra)) * self.m_per_px;
        let speed = f64::from(speed_base + rng.random_range(1..=speed_extra)) * self.m_per_px;
        Ok((
            route,
            Gait {
                speed,
                stagger,
                social_force: None,
                blend_desired_heading: false,
            },
        ))
    }
}

/// A walk of up to `edges` edges from `start` that never revisits a node.
///
/// A walk that gets stuck (every neighbour already visited) ends there, as the authors'
/// `return_path` does, rather than being redrawn: the authors' shortest warehouse trajectories
/// (52 positions; 5th percentile 94) come from such walks, and redrawing walks of fewer than 8
/// edges would raise the shortest to about 90 positions.
pub(super) fn random_walk(graph: &Graph, start: u32, edges: usize, rng: &mut impl Rng) -> Vec<u32> {
    let mut walk = vec![start];
    while walk.len() <= edges {
        let here = walk[walk.len() - 1];
        let fresh: Vec<u32> = graph
            .neighbours(here)
            .into_iter()
            .filter(|n| !walk.contains(n))
            .collect();
        match fresh.choose(rng) {
            Some(&next) => walk.push(next),
            None => break,
        }
    }
    walk
}

/// The crossroad route of `track` (0 forward, 1 left, 2 right).
pub(super) fn crossroad_route(track: u32, rng: &mut impl Rng) -> Vec<DVec2> {
    let end = match track {
        0 => DVec2::new(5.0, 10.0),
        1 => DVec2::new(0.0, 5.0),
        _ => DVec2::new(
            10.0,
            rng.random_range(CROSSROAD_RIGHT_EXIT_Y.0..CROSSROAD_RIGHT_EXIT_Y.1),
        ),
    };
    vec![DVec2::new(5.0, 0.0), DVec2::new(5.0, 5.0), end]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dataset::stream_rng;
    use crate::map::Map;

    fn graph(scene: Scene) -> Graph {
        Map::builtin(scene.name()).unwrap().graph
    }

    #[test]
    fn warehouse_walks_never_repeat_a_node_and_follow_edges() {
        let g = graph(Scene::Warehouse);
        let mut rng = stream_rng(3, 0);
        let mut stuck = 0;
        for start in 1..=29 {
            for _ in 0..200 {
                let edges = rng.random_range(WAREHOUSE.edges.clone());
                let walk = random_walk(&g, start, edges, &mut rng);
                assert_eq!(walk[0], start);
                assert!((2..=edges + 1).contains(&walk.len()), "{walk:?}");
                let mut seen = walk.clone();
                seen.sort_unstable();
                seen.dedup();
                assert_eq!(seen.len(), walk.len(), "repeated node in {walk:?}");
                assert!(
                    walk.windows(2).all(|w| g.neighbours(w[0]).contains(&w[1])),
                    "{walk:?}"
                );
                if walk.len() <= edges {
                    // Stuck walks end where every neighbour is already visited.
                    let last = walk[walk.len() - 1];
                    assert!(g.neighbours(last).iter().all(|n| walk.contains(n)));
                    stuck += 1;
                }
            }
        }
        // The authors keep stuck walks; about a tenth of them get stuck.
        assert!(stuck > 0);
    }

    #[test]
    fn warehouse_gaits_and_routes_follow_the_pixel_rules() {
        let g = graph(Scene::Warehouse);
        let mut rng = stream_rng(5, 0);
        let (mut speeds, mut staggers) = (Vec::new(), Vec::new());
        for _ in 0..500 {
            let (route, gait) = WAREHOUSE.draw(&g, 1, &mut rng).unwrap();
            assert_eq!(route[0], g.node(1).unwrap(), "no jitter in the warehouse");
            speeds.push((gait.speed * 10.0).round() as u32);
            staggers.push((gait.stagger * 10.0).round() as u32);
        }
        speeds.sort_unstable();
        speeds.dedup();
        staggers.sort_unstable();
        staggers.dedup();
        // 11..15 px/s and 4..8 px/s at 0.1 m/px.
        assert_eq!(speeds, vec![11, 12, 13, 14, 15]);
        assert_eq!(staggers, vec![4, 5, 6, 7, 8]);
    }

    #[test]
    fn hospital_routes_are_jittered_by_at_most_half_a_metre() {
        let g = graph(Scene::Hospital);
        let mut rng = stream_rng(9, 0);
        let mut moved = 0;
        for start in g.node_ids().collect::<Vec<_>>() {
            for _ in 0..20 {
                let (route, gait) = HOSPITAL.draw(&g, start, &mut rng).unwrap();
                assert!(
                    (0.45 - 1e-12..=1.1 + 1e-12).contains(&gait.speed),
                    "{}",
                    gait.speed
                );
                assert!(
                    (0.1 - 1e-12..=0.3 + 1e-12).contains(&gait.stagger),
                    "{}",
                    gait.stagger
                );
                assert!((2..=10).contains(&route.len()), "5–9 edges, fewer if stuck");
                let d = route[0] - g.node(start).unwrap();
                assert!(d.x.abs() <= 0.5 + 1e-9 && d.y.abs() <= 0.5 + 1e-9, "{d}");
                // Jitter comes in whole pixels of 0.05 m.
                assert!(
                    ((d / 0.05).round() * 0.05 - d).abs().max_element() < 1e-9,
                    "{d}"
                );
                moved += usize::from(d != DVec2::ZERO);
            }
        }
        assert!(moved > 0);
    }

    #[test]
    fn crossroad_right_exits_lie_in_3_to_7_m() {
        let mut rng = stream_rng(11, 0);
        for _ in 0..1000 {
            let y = crossroad_route(2, &mut rng)[2].y;
            assert!((3.0..=7.0).contains(&y), "{y}");
        }
    }
}
