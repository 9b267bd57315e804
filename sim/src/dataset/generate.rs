//! Trajectory generation: the scene plans and the noisy follower walking each planned route.

use super::rules::{
    CROSSROAD_PER_TRACK, CROSSROAD_SPEED, CROSSROAD_STAGGER, HOSPITAL, WAREHOUSE, crossroad_route,
};
use super::spec::{DatasetSpec, Scene, TS, Trajectory};
use super::stream_rng;
use crate::error::SimError;
use crate::map::{Graph, Map};
use crate::pedestrian::{Gait, Pedestrian};
use glam::DVec2;
use rand::Rng;

/// Most steps one trajectory may take. The authors loop until the route is done; the cap only
/// guards against a walker that never gets within reach of a waypoint, which the zero-mean noise
/// makes practically impossible. The longest of the authors' 580 warehouse trajectories has 340
/// positions.
pub const SAFETY_CAP_STEPS: usize = 2000;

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
///
/// The follower decides that a waypoint is reached from the position's projection on the route
/// (§3.1, the navigation simulator's rule), where the dataset generators use the position itself;
/// the warehouse distribution test shows no measurable difference.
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
    fn crossroad_tracks_end_where_they_should() {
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
