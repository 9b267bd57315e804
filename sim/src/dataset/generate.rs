//! Trajectory generation: the scene plans, the random graph walks and the noisy follower.

use super::stream_rng;
use crate::error::SimError;
use crate::map::{Graph, Map};
use crate::pedestrian::{Gait, Pedestrian};
use glam::DVec2;
use rand::Rng;
use rand::seq::IndexedRandom;
use serde::{Deserialize, Serialize};
use serde_json::{Value, json};
use std::fmt;
use std::ops::RangeInclusive;
use std::str::FromStr;

/// Tick of every dataset, seconds (all three of the authors' generators use 0.2 s).
pub const TS: f64 = 0.2;

/// Most steps one trajectory may take. The authors loop until the route is done; the cap only
/// guards against a walker that never gets within reach of a waypoint, which the rules make
/// practically impossible (the noise is always smaller than the speed). The longest of the
/// authors' 580 warehouse trajectories has 340 positions.
pub const SAFETY_CAP_STEPS: usize = 2000;

/// The scenes the authors generated datasets for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Scene {
    /// Warehouse Simulation Dataset (WSD): 29 start nodes × 20 random walks.
    Warehouse,
    /// Hospital ("zospital") dataset: 22 start nodes × 30 jittered random walks.
    Hospital,
    /// The SCUD crossroad: 100 walks each going forward, left and right.
    Crossroad,
}

impl Scene {
    /// Every scene, in the order of the paper.
    pub const ALL: [Scene; 3] = [Scene::Warehouse, Scene::Hospital, Scene::Crossroad];

    /// The scene's name, which is also its built-in map's name.
    pub fn name(self) -> &'static str {
        match self {
            Scene::Warehouse => "warehouse",
            Scene::Hospital => "hospital",
            Scene::Crossroad => "crossroad",
        }
    }
}

impl fmt::Display for Scene {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Scene {
    type Err = SimError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Scene::ALL
            .into_iter()
            .find(|scene| scene.name() == s)
            .ok_or_else(|| SimError::UnknownMap {
                name: s.to_string(),
                known: Scene::ALL.map(Scene::name).join(", "),
            })
    }
}

/// What to generate: everything a dataset is a deterministic function of.
#[derive(Debug, Clone, PartialEq)]
pub struct DatasetSpec {
    /// Which scene.
    pub scene: Scene,
    /// Seed of every random draw (walks, speeds, noise, subsampling).
    pub seed: u64,
    /// Keep only the first `n` trajectories of the plan (quick tests); `None` = the paper's
    /// count (580 / 660 / 300).
    pub trajectories: Option<usize>,
    /// Chance that each candidate sample is kept; the authors keep half (`randint(1,2) == 2`
    /// skips).
    pub keep_probability: f64,
}

impl DatasetSpec {
    /// The paper's dataset for `scene`: full count, half of the samples kept.
    pub fn paper(scene: Scene, seed: u64) -> Self {
        Self {
            scene,
            seed,
            trajectories: None,
            keep_probability: 0.5,
        }
    }
}

/// One simulated pedestrian from start to end of its route.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// Identity, 1-based in plan order as the authors' counters.
    pub id: u32,
    /// Scene group: the start node (warehouse, hospital) or the crossroad track (0 forward,
    /// 1 left, 2 right).
    pub index: u32,
    /// Positions every [`TS`] seconds, world metres, starting at the start point.
    pub positions: Vec<DVec2>,
}

/// How a graph scene draws its walks and gaits. The authors work in image pixels, so every
/// size is given in pixels and converted with `m_per_px`.
struct WalkRules {
    map: &'static str,
    /// Start nodes; `None` = every node of the graph.
    starts: Option<RangeInclusive<u32>>,
    per_start: usize,
    edges: RangeInclusive<usize>,
    m_per_px: f64,
    /// Speed = (base + U{1..=extra}) px/s.
    speed_px_s: (u32, u32),
    /// Stagger = (base + U{1..=extra}) px/s.
    stagger_px_s: (u32, u32),
    /// Each route point moves by U{−j..=j} px in x and y.
    jitter_px: i32,
}

/// [MSC] `save_WSD_data`: start nodes `range(1, 30)`, `choice(range(8, 12))` edges,
/// vmax = 10 + randint(1, 5), stagger = 3 + randint(1, 5), 0.1 m/px.
const WAREHOUSE: WalkRules = WalkRules {
    map: "warehouse",
    starts: Some(1..=29),
    per_start: 20,
    edges: 8..=11,
    m_per_px: 0.1,
    speed_px_s: (10, 5),
    stagger_px_s: (3, 5),
    jitter_px: 0,
};

/// [MSC] `save_ZPD_data` + `zospital_object.return_path`: `choice(range(5, 10))` edges,
/// vmax = 8 + randint(1, 14), stagger = 1 + randint(1, 5), ±10 px jitter, 0.05 m/px.
///
/// The authors' script runs 21 start nodes (630 trajectories); the paper says 660, which is all
/// 22 nodes × 30 (§11 G), so every node starts walks here. The reference extraction says speed
/// and stagger were drawn once per call: that is the `zospital_object.py` demo; the dataset
/// function `save_ZPD_data` draws them per trajectory, as done here.
const HOSPITAL: WalkRules = WalkRules {
    map: "hospital",
    starts: None,
    per_start: 30,
    edges: 5..=9,
    m_per_px: 0.05,
    speed_px_s: (8, 14),
    stagger_px_s: (1, 5),
    jitter_px: 10,
};

/// [MSC] `save_SID_data_v2` case 5: 100 per track, speed √1 = 1 m/s, stagger 0.2 m/s.
const CROSSROAD_PER_TRACK: usize = 100;
const CROSSROAD_SPEED: f64 = 1.0;
const CROSSROAD_STAGGER: f64 = 0.2;
/// The right track's exit height, `uniform(3, 7)` m.
const CROSSROAD_RIGHT_EXIT_Y: (f64, f64) = (3.0, 7.0);

/// One trajectory to simulate: its identity and scene group.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Slot {
    id: u32,
    index: u32,
}

/// Simulates the trajectories of `spec`.
///
/// Each trajectory draws from its own stream of `spec.seed` (stream = id), so
/// `trajectories: Some(n)` yields exactly the first `n` trajectories of the full dataset.
pub fn generate(spec: &DatasetSpec) -> Result<Vec<Trajectory>, SimError> {
    if !(0.0..=1.0).contains(&spec.keep_probability) {
        return Err(SimError::Invalid {
            file: "dataset spec".into(),
            key: "keep_probability".into(),
            message: format!("{} is not a probability in [0, 1]", spec.keep_probability),
        });
    }
    let map = Map::builtin(spec.scene.name())?;
    let mut slots = plan(spec.scene, &map.graph)?;
    if let Some(n) = spec.trajectories {
        slots.truncate(n);
    }
    slots
        .into_iter()
        .map(|slot| simulate(spec.scene, &map.graph, slot, spec.seed))
        .collect()
}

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
    fn start_nodes(&self, graph: &Graph) -> Result<Vec<u32>, SimError> {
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
    fn draw(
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
fn random_walk(graph: &Graph, start: u32, edges: usize, rng: &mut impl Rng) -> Vec<u32> {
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
fn crossroad_route(track: u32, rng: &mut impl Rng) -> Vec<DVec2> {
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

/// The trajectories of a scene in the authors' order, before truncation.
fn plan(scene: Scene, graph: &Graph) -> Result<Vec<Slot>, SimError> {
    let groups: Vec<(u32, usize)> = match scene {
        Scene::Warehouse => WAREHOUSE
            .start_nodes(graph)?
            .into_iter()
            .map(|n| (n, WAREHOUSE.per_start))
            .collect(),
        Scene::Hospital => HOSPITAL
            .start_nodes(graph)?
            .into_iter()
            .map(|n| (n, HOSPITAL.per_start))
            .collect(),
        Scene::Crossroad => (0..3).map(|track| (track, CROSSROAD_PER_TRACK)).collect(),
    };
    Ok(groups
        .into_iter()
        .flat_map(|(index, n)| std::iter::repeat_n(index, n))
        .zip(1u32..)
        .map(|(index, id)| Slot { id, index })
        .collect())
}

fn simulate(scene: Scene, graph: &Graph, slot: Slot, seed: u64) -> Result<Trajectory, SimError> {
    let mut rng = stream_rng(seed, u64::from(slot.id));
    let (route, gait, pixel_frame) = match scene {
        Scene::Warehouse => {
            let (route, gait) = WAREHOUSE.draw(graph, slot.index, &mut rng)?;
            (route, gait, true)
        }
        Scene::Hospital => {
            let (route, gait) = HOSPITAL.draw(graph, slot.index, &mut rng)?;
            (route, gait, true)
        }
        Scene::Crossroad => {
            let gait = Gait {
                speed: CROSSROAD_SPEED,
                stagger: CROSSROAD_STAGGER,
                social_force: None,
                blend_desired_heading: false,
            };
            (crossroad_route(slot.index, &mut rng), gait, false)
        }
    };
    let positions = follow(slot.id, &route, gait, pixel_frame, &mut rng);
    Ok(Trajectory {
        id: slot.id,
        index: slot.index,
        positions,
    })
}

/// Walks `route` with the noisy follower until it is done (or the safety cap).
///
/// With `pixel_frame` the walk runs mirrored in y: the authors simulate the warehouse and the
/// hospital in image pixels (y down), so their noise s·(1, 1) px is s·(1, −1) in the world, while
/// the follower adds s·(1, 1) in its own frame.
fn follow(
    id: u32,
    route: &[DVec2],
    gait: Gait,
    pixel_frame: bool,
    rng: &mut impl Rng,
) -> Vec<DVec2> {
    let frame = |p: DVec2| {
        if pixel_frame {
            DVec2::new(p.x, -p.y)
        } else {
            p
        }
    };
    let route: Vec<DVec2> = route.iter().map(|&p| frame(p)).collect();
    let mut walker = Pedestrian::new(id, route[0], &route, gait);
    let mut steps = 0;
    while !walker.is_done() && steps < SAFETY_CAP_STEPS {
        walker.step(TS, &[], rng);
        steps += 1;
    }
    walker.history.iter().map(|&p| frame(p)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeMap;

    fn graph(scene: Scene) -> Graph {
        Map::builtin(scene.name()).unwrap().graph
    }

    fn quick(scene: Scene, seed: u64, n: usize) -> Vec<Trajectory> {
        generate(&DatasetSpec {
            trajectories: Some(n),
            ..DatasetSpec::paper(scene, seed)
        })
        .unwrap()
    }

    #[test]
    fn scene_names_round_trip() {
        for scene in Scene::ALL {
            assert_eq!(scene.to_string().parse::<Scene>().unwrap(), scene);
        }
        let err = "office".parse::<Scene>().unwrap_err().to_string();
        assert!(err.contains("warehouse, hospital, crossroad"), "{err}");
    }

    #[test]
    fn plans_have_the_papers_counts_and_groups() {
        let count = |scene| {
            let slots = plan(scene, &graph(scene)).unwrap();
            let mut groups = BTreeMap::<u32, usize>::new();
            for s in &slots {
                *groups.entry(s.index).or_default() += 1;
            }
            // Ids are 1..=n in plan order.
            assert!(slots.iter().zip(1u32..).all(|(s, id)| s.id == id));
            (slots.len(), groups)
        };
        let (n, groups) = count(Scene::Warehouse);
        assert_eq!(n, 580);
        assert_eq!(
            groups.keys().copied().collect::<Vec<_>>(),
            (1..=29).collect::<Vec<_>>()
        );
        assert!(groups.values().all(|&c| c == 20));
        let (n, groups) = count(Scene::Hospital);
        assert_eq!(n, 660);
        assert_eq!(groups.len(), 22);
        assert!(groups.values().all(|&c| c == 30));
        let (n, groups) = count(Scene::Crossroad);
        assert_eq!(n, 300);
        assert_eq!(groups, BTreeMap::from([(0, 100), (1, 100), (2, 100)]));
    }

    #[test]
    fn same_seed_same_data_other_seed_other_data() {
        for scene in Scene::ALL {
            let a = quick(scene, 1, 6);
            assert_eq!(a.len(), 6);
            assert_eq!(a, quick(scene, 1, 6), "{scene}");
            assert_ne!(a, quick(scene, 2, 6), "{scene}");
            // Truncation keeps a prefix: trajectory k does not depend on how many are made.
            assert_eq!(a[..3], quick(scene, 1, 3)[..], "{scene}");
        }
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
                assert!(
                    (3..=10).contains(&route.len()),
                    "5–9 edges (fewer if stuck)"
                );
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
    fn crossroad_tracks_end_where_they_should() {
        let mut rng = stream_rng(11, 0);
        for _ in 0..1000 {
            let y = crossroad_route(2, &mut rng)[2].y;
            assert!((3.0..=7.0).contains(&y), "{y}");
        }
        let trajs = generate(&DatasetSpec::paper(Scene::Crossroad, 4)).unwrap();
        assert_eq!(trajs.len(), 300);
        let (mut low, mut high) = (f64::INFINITY, f64::NEG_INFINITY);
        for t in &trajs {
            let (first, last) = (t.positions[0], t.positions[t.positions.len() - 1]);
            assert_eq!(first, DVec2::new(5.0, 0.0));
            // The walker stops within one step (speed·ts = 0.2 m) of the track's end.
            match t.index {
                0 => assert!((last - DVec2::new(5.0, 10.0)).length() < 0.2, "{last}"),
                1 => assert!((last - DVec2::new(0.0, 5.0)).length() < 0.2, "{last}"),
                _ => {
                    assert!(
                        (last.x - 10.0).abs() < 0.2 && (2.8..7.2).contains(&last.y),
                        "{last}"
                    );
                    (low, high) = (low.min(last.y), high.max(last.y));
                }
            }
        }
        // 100 uniform exits spread over most of [3, 7].
        assert!(low < 3.5 && high > 6.5, "{low} {high}");
    }

    #[test]
    fn warehouse_trajectories_start_at_their_node_and_end_near_the_walks_end() {
        let g = graph(Scene::Warehouse);
        for t in quick(Scene::Warehouse, 2, 40) {
            assert_eq!(t.positions[0], g.node(t.index).unwrap());
            assert!(t.positions.len() > 20 && t.positions.len() < SAFETY_CAP_STEPS);
            // Every step moves at most (speed + √2·stagger)·ts = (1.5 + 1.14)·0.2 m.
            assert!(
                t.positions
                    .windows(2)
                    .all(|w| (w[1] - w[0]).length() <= 0.53)
            );
        }
    }

    #[test]
    fn pixel_frame_noise_lies_on_the_world_anti_diagonal() {
        // A noisy walk east: in the image frame the noise is s·(1, 1) px, i.e. (s, −s) in the
        // world, so the world y offset mirrors the x one.
        let gait = Gait {
            speed: 1.0,
            stagger: 0.5,
            social_force: None,
            blend_desired_heading: false,
        };
        let route = [DVec2::ZERO, DVec2::new(50.0, 0.0)];
        let mut rng = stream_rng(1, 0);
        let p = follow(1, &route, gait.clone(), true, &mut rng);
        let d = p[1] - p[0];
        assert!(d.y != 0.0, "pick a seed whose first draw is noisy");
        assert!((d.x - 0.2 + d.y).abs() < 1e-12, "{d}");
        let mut rng = stream_rng(1, 0);
        let q = follow(1, &route, gait, false, &mut rng);
        let e = q[1] - q[0];
        assert!((e.x - 0.2 - e.y).abs() < 1e-12, "{e}");
    }

    #[test]
    fn a_bad_keep_probability_is_refused() {
        let spec = DatasetSpec {
            keep_probability: 1.5,
            ..DatasetSpec::paper(Scene::Warehouse, 1)
        };
        assert!(
            generate(&spec)
                .unwrap_err()
                .to_string()
                .contains("keep_probability")
        );
    }
}
