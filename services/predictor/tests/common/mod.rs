//! Helpers shared by the predictor's integration tests.

use fonav_shared_types::{MapSpec, StaticMap};

/// 30 m of open floor around the origin.
pub fn open_floor() -> StaticMap {
    StaticMap::from_spec(&MapSpec {
        name: "t".into(),
        boundary: vec![[-15.0, -15.0], [15.0, -15.0], [15.0, 15.0], [-15.0, 15.0]],
        obstacles: vec![],
    })
    .unwrap()
}
