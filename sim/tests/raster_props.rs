//! Properties of the scene rasteriser over random grids, and the facts the generated map files
//! must keep (they come from `fonav-import-maps`, so a rerun that changed them shows up here).

use fonav_shared_types::geometry::StaticMap;
use fonav_sim::map::Map;
use fonav_sim::raster::{EDGE_TOLERANCE_M, Grid, rasterise};
use glam::DVec2;
use proptest::prelude::*;
use std::sync::LazyLock;

static CROSSROAD: LazyLock<Map> =
    LazyLock::new(|| Map::builtin("crossroad").expect("crossroad map loads"));
static WAREHOUSE: LazyLock<Map> =
    LazyLock::new(|| Map::builtin("warehouse").expect("warehouse map loads"));

/// Pixels whose centre is this close to an outline are left to the unit tests of the tie rule:
/// `is_free` (GJK) and the rasteriser may round such exact ties differently.
const NEAR_OUTLINE_M: f64 = 1e-6;

fn near_an_outline(map: &StaticMap, p: DVec2) -> bool {
    map.boundary.signed_distance(p).abs() < NEAR_OUTLINE_M
        || map
            .obstacles
            .iter()
            .any(|o| o.signed_distance(p).abs() < NEAR_OUTLINE_M)
}

/// Every pixel not on an outline is 1 exactly when its centre is free, 0 when it lies in an
/// obstacle or outside the boundary.
fn check_against_is_free(map: &StaticMap, grid: &Grid) -> Result<(), TestCaseError> {
    let r = rasterise(map, grid);
    prop_assert_eq!(r.len(), grid.width * grid.height);
    for row in 0..grid.height {
        for col in 0..grid.width {
            let p = grid.pixel_centre(col, row);
            if near_an_outline(map, p) {
                continue;
            }
            let v = r[row * grid.width + col];
            if map.in_obstacle(p) || !map.boundary.contains(p) {
                prop_assert_eq!(v, 0.0, "pixel ({}, {}) at {} is occupied", col, row, p);
            }
            if map.is_free(p) {
                prop_assert_eq!(v, 1.0, "pixel ({}, {}) at {} is free", col, row, p);
            }
        }
    }
    Ok(())
}

proptest! {
    // No regression files: they would land beside this file, and a failure prints its case anyway.
    #![proptest_config(ProptestConfig {
        cases: 256,
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn world_pixel_world_round_trip(
        min_x in -100.0..100.0f64, min_y in -100.0..100.0f64, res in 0.01..2.0f64,
        w in 1usize..500, h in 1usize..500, x in -200.0..200.0f64, y in -200.0..200.0f64,
    ) {
        let g = Grid::new(DVec2::new(min_x, min_y), res, w, h);
        let p = DVec2::new(x, y);
        let back = g.pixel_to_world(g.world_to_pixel(p));
        prop_assert!((back - p).abs().max_element() < 1e-9, "{} -> {}", p, back);
        // And the pixel a point falls in really contains it.
        if let Some((c, r)) = g.cell_of(p) {
            let px = g.world_to_pixel(p);
            prop_assert!(px.x >= c as f64 && px.x < c as f64 + 1.0);
            prop_assert!(px.y >= r as f64 && px.y < r as f64 + 1.0);
        }
    }

    #[test]
    fn crossroad_raster_agrees_with_is_free(
        cx in -1.0..11.0f64, cy in -1.0..11.0f64, res in 0.02..0.5f64,
        w in 1usize..48, h in 1usize..48,
    ) {
        let g = Grid::centred(DVec2::new(cx, cy), res, w, h);
        check_against_is_free(&CROSSROAD.geometry, &g)?;
    }

    #[test]
    fn warehouse_raster_agrees_with_is_free(
        cx in -16.0..19.0f64, cy in -16.0..15.0f64, res in 0.03..0.5f64,
        w in 1usize..48, h in 1usize..48,
    ) {
        let g = Grid::centred(DVec2::new(cx, cy), res, w, h);
        check_against_is_free(&WAREHOUSE.geometry, &g)?;
    }

    #[test]
    fn whole_pixel_shifts_shift_the_raster(
        cx in -1.0..11.0f64, cy in -1.0..11.0f64, res in 0.05..0.5f64,
        w in 1usize..40, h in 1usize..40,
        kx in -12i64..12, ky in -12i64..12,
    ) {
        let map = &CROSSROAD.geometry;
        let a = Grid::centred(DVec2::new(cx, cy), res, w, h);
        let b = Grid::new(a.min + DVec2::new(kx as f64, ky as f64) * res, res, w, h);
        let (ra, rb) = (rasterise(map, &a), rasterise(map, &b));
        // Moving the grid right by kx pixels moves column c of b onto column c + kx of a;
        // moving it up by ky pixels moves row r of b onto row r - ky of a (rows count down).
        for row in 0..h {
            for col in 0..w {
                let (ac, ar) = (col as i64 + kx, row as i64 - ky);
                if ac < 0 || ar < 0 || ac >= w as i64 || ar >= h as i64 {
                    continue;
                }
                let va = ra[ar as usize * w + ac as usize];
                prop_assert_eq!(rb[row * w + col], va, "b({}, {}) vs a({}, {})", col, row, ac, ar);
            }
        }
    }
}

// The properties skip pixels within NEAR_OUTLINE_M of an outline; that band must contain every
// pixel the tie rule can decide differently from `is_free`.
const _: () = assert!(EDGE_TOLERANCE_M < NEAR_OUTLINE_M);

#[test]
fn crossroad_at_native_resolution() {
    let map = &CROSSROAD;
    assert_eq!(map.resolution_m_px, 0.025);
    let g = Grid::covering(&map.geometry, map.resolution_m_px);
    assert_eq!((g.width, g.height), (400, 400));
    assert_eq!(g.min, DVec2::ZERO);
    // The squares take 160 x 160 pixels each. Each triangle (legs of 160 pixels) takes the
    // pixels (i, j) with i + j <= 159, its hypotenuse's 160 tie pixels included: 160 * 161 / 2.
    let occupied = 2 * 160 * 160 + 2 * (160 * 161 / 2);
    let free = rasterise(&map.geometry, &g)
        .iter()
        .filter(|v| **v == 1.0)
        .count();
    assert_eq!(free, 400 * 400 - occupied);
    for id in 1..=5 {
        let p = map.graph.node(id).expect("node exists");
        assert!(
            !map.geometry.in_obstacle(p),
            "node {id} at {p} is in an obstacle"
        );
    }
}

fn assert_node(map: &Map, id: u32, x: f64, y: f64) {
    let p = map
        .graph
        .node(id)
        .unwrap_or_else(|| panic!("node {id} missing"));
    assert!(
        (p - DVec2::new(x, y)).length() < 1e-12,
        "node {id} is at {p}, expected ({x}, {y})"
    );
}

#[test]
fn warehouse_map_facts() {
    let map = &WAREHOUSE;
    assert_eq!(map.geometry.obstacles.len(), 55);
    assert_eq!(map.graph.node_ids().count(), 32);
    assert_eq!(map.graph.edges().len(), 55);
    assert_node(map, 17, 8.5, -3.2);
    assert_node(map, 1, -4.0, 12.3);
    assert_eq!(map.resolution_m_px, 0.1);
    let (lo, hi) = map.geometry.boundary.bounds();
    assert!(
        (lo - DVec2::new(-15.0, -15.0)).length() < 1e-12
            && (hi - DVec2::new(18.0, 14.3)).length() < 1e-12
    );
    let g = Grid::covering(&map.geometry, map.resolution_m_px);
    assert_eq!((g.width, g.height), (330, 293));
}

#[test]
fn hospital_map_facts() {
    let map = Map::builtin("hospital").expect("hospital map loads");
    assert_eq!(map.geometry.obstacles.len(), 8);
    assert_eq!(map.graph.node_ids().count(), 22);
    assert_node(&map, 10, -11.25, 5.85);
    assert_eq!(map.resolution_m_px, 0.05);
    let g = Grid::covering(&map.geometry, map.resolution_m_px);
    assert_eq!((g.width, g.height), (321, 321));
}
