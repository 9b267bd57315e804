//! Hand-checkable geometry shared by the reference-shaping tests (detour, lane).

use fonav_shared_types::StaticMap;
use fonav_shared_types::geometry::MapSpec;
use glam::DVec2;

/// A corridor along x, free for the robot's centre between y = 0 and y = 2 (walls already
/// inflated), 20 m long.
pub fn corridor() -> StaticMap {
    StaticMap::from_spec(&MapSpec {
        name: "corridor".into(),
        boundary: vec![[-1.0, -2.0], [21.0, -2.0], [21.0, 4.0], [-1.0, 4.0]],
        obstacles: vec![
            vec![[-1.0, -2.0], [21.0, -2.0], [21.0, 0.0], [-1.0, 0.0]],
            vec![[-1.0, 2.0], [21.0, 2.0], [21.0, 4.0], [-1.0, 4.0]],
        ],
    })
    .unwrap()
}

/// 21 points 0.2 m apart along y = `y` from x = 0, travelling +x.
pub fn line(y: f64) -> Vec<DVec2> {
    (0..=20).map(|k| DVec2::new(0.2 * k as f64, y)).collect()
}
