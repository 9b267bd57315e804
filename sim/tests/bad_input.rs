//! Issue 6, bad input: maps with empty, self-intersecting or concave polygons, unknown
//! scenarios and presets, and broken scenario TOML each give one line naming the file, the key
//! (polygon index) and why.

use fonav_sim::{Map, Scenario, SimError};

/// A 10 m × 10 m map with one obstacle (`obstacle`, a TOML array of points) after a good one.
fn map_text(boundary: &str, obstacle: &str) -> String {
    format!(
        "name = \"box\"\nresolution_m_px = 0.1\nboundary = {boundary}\n\
         obstacles = [[[1.0, 1.0], [2.0, 1.0], [2.0, 2.0]], {obstacle}]\n\
         [graph]\nnodes = {{ \"0\" = [0.5, 0.5], \"1\" = [9.5, 9.5] }}\nedges = [[0, 1]]\n"
    )
}

const BOX: &str = "[[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]]";

/// The `Invalid` error of a map text, as (key, message, whole line).
fn map_error(text: &str) -> (String, String, String) {
    match Map::from_toml("bad-map.toml", text) {
        Err(e @ SimError::Invalid { .. }) => {
            let line = e.to_string();
            let SimError::Invalid { file, key, message } = e else {
                unreachable!()
            };
            assert_eq!(file, "bad-map.toml");
            (key, message, line)
        }
        other => panic!("expected Invalid, got {other:?}"),
    }
}

#[test]
fn a_good_box_map_loads() {
    let map = Map::from_toml(
        "box.toml",
        &map_text(BOX, "[[5.0, 5.0], [6.0, 5.0], [6.0, 6.0]]"),
    )
    .expect("valid map");
    assert_eq!(map.geometry.obstacles.len(), 2);
    assert!(map.geometry.in_obstacle(glam::DVec2::new(5.9, 5.1)));
}

#[test]
fn self_intersecting_obstacle_names_file_index_and_edges() {
    // A "Z": edge 1→2 from (6, 5) to (5, 6) crosses edge 3→0 from (6, 6) to (5, 5).
    let (key, message, line) = map_error(&map_text(
        BOX,
        "[[5.0, 5.0], [6.0, 5.0], [5.0, 6.0], [6.0, 6.0]]",
    ));
    assert_eq!(key, "obstacles[1]");
    assert_eq!(
        message,
        "polygon is self-intersecting: edge 1→2 crosses edge 3→0"
    );
    assert_eq!(
        line,
        "bad-map.toml: key `obstacles[1]`: polygon is self-intersecting: edge 1→2 crosses edge 3→0"
    );
}

#[test]
fn empty_polygons_are_named() {
    let (key, message, _) = map_error(&map_text(BOX, "[]"));
    assert_eq!(
        (key.as_str(), message.as_str()),
        ("obstacles[1]", "polygon is empty (no vertices)")
    );
    let (key, message, _) = map_error(&map_text("[]", "[[5.0, 5.0], [6.0, 5.0], [6.0, 6.0]]"));
    assert_eq!(
        (key.as_str(), message.as_str()),
        ("boundary", "polygon is empty (no vertices)")
    );
    // Two points, or three on a line, have no area.
    let (key, message, _) = map_error(&map_text(BOX, "[[5.0, 5.0], [6.0, 6.0], [7.0, 7.0]]"));
    assert_eq!(key, "obstacles[1]");
    assert!(message.starts_with("polygon has no area"), "{message}");
}

#[test]
fn concave_obstacle_names_the_vertex() {
    // The arrow's vertex 3 at (7, 6) points into the square.
    let (key, message, _) = map_error(&map_text(
        BOX,
        "[[5.0, 5.0], [9.0, 5.0], [9.0, 9.0], [7.0, 6.0], [5.0, 9.0]]",
    ));
    assert_eq!(key, "obstacles[1]");
    assert_eq!(
        message,
        "polygon is concave at vertex 3 (only convex polygons are allowed)"
    );
}

#[test]
fn non_finite_vertex_and_node_are_named() {
    let (key, message, _) = map_error(&map_text(BOX, "[[5.0, 5.0], [nan, 5.0], [6.0, 6.0]]"));
    assert_eq!(key, "obstacles[1]");
    assert_eq!(message, "polygon vertex 1 is not finite: (NaN, 5)");
    let text =
        map_text(BOX, "[[5.0, 5.0], [6.0, 5.0], [6.0, 6.0]]").replace("[9.5, 9.5]", "[inf, 9.5]");
    let (key, message, _) = map_error(&text);
    assert_eq!(key, "graph.nodes.1");
    assert_eq!(message, "position (inf, 9.5) is not finite");
}

#[test]
fn map_syntax_error_is_one_line_with_position() {
    let err =
        Map::from_toml("bad-map.toml", "name = \"box\"\nresolution_m_px = = 0.1\n").unwrap_err();
    assert_eq!(
        err.to_string(),
        "bad-map.toml: line 2, column 19: extra `=`, expected nothing; in `resolution_m_px = = 0.1`"
    );
}

#[test]
fn scenario_naming_a_bad_map_file_names_both_files() {
    let dir = std::env::temp_dir().join(format!("fonav-sim-bad-input-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let map_path = dir.join("z.toml");
    std::fs::write(
        &map_path,
        map_text(BOX, "[[5.0, 5.0], [6.0, 5.0], [5.0, 6.0], [6.0, 6.0]]"),
    )
    .unwrap();
    let scenario = format!(
        "name = \"x\"\ndescription = \"x\"\nmap = \"{}\"\n\
         [[robots]]\nstart = [0.5, 0.5]\nheading_deg = 0.0\nroute = [0, 1]\n",
        map_path.display()
    );
    let err = Scenario::from_toml("scen.toml", &scenario).unwrap_err();
    // The same map, well formed, loads through the scenario.
    std::fs::write(
        &map_path,
        map_text(BOX, "[[5.0, 5.0], [6.0, 5.0], [6.0, 6.0]]"),
    )
    .unwrap();
    let ok = Scenario::from_toml("scen.toml", &scenario);
    std::fs::remove_dir_all(&dir).unwrap();
    assert_eq!(
        err.to_string(),
        format!(
            "scen.toml: key `map`: {}: key `obstacles[1]`: polygon is self-intersecting: \
             edge 1→2 crosses edge 3→0",
            map_path.display()
        )
    );
    let ok = ok.expect("scenario on a good map file");
    assert_eq!(
        ok.robot_routes[0],
        vec![glam::DVec2::new(0.5, 0.5), glam::DVec2::new(9.5, 9.5)]
    );
}

#[test]
fn unknown_scenario_and_map_list_the_known_names() {
    let err = Scenario::load("nosuch").unwrap_err();
    assert_eq!(
        err.to_string(),
        "unknown scenario `nosuch`; known scenarios: s1, s2, s3, s4, group-vs-individual, \
         long-term (or give a path to a scenario TOML file)"
    );
    let err = Map::load("moon").unwrap_err();
    assert_eq!(
        err.to_string(),
        "unknown map `moon`; known maps: warehouse, hospital, crossroad \
         (or give a path to a map TOML file)"
    );
    // A path that does not exist is an I/O error naming it.
    let err = Scenario::load("no/such/scenario.toml").unwrap_err();
    assert!(
        matches!(&err, SimError::Io { file, .. } if file == "no/such/scenario.toml"),
        "{err:?}"
    );
}

const HEAD: &str = "name = \"x\"\ndescription = \"x\"\nmap = \"warehouse\"\n";
const ROBOT: &str = "[[robots]]\nstart = [1.0, 0.0]\nheading_deg = 0.0\nroute = [12, 11]\n";

#[test]
fn scenario_with_unknown_preset_lists_the_presets() {
    let text = format!("{HEAD}preset = \"ral2026\"\n{ROBOT}");
    let err = Scenario::from_toml("bad.toml", &text).unwrap_err();
    assert_eq!(
        err.to_string(),
        "bad.toml: key `preset`: unknown preset `ral2026`; known presets: default, \
         ral2025-table1, ral2025-s4-longterm"
    );
    let text = format!("{HEAD}preset = \"ral2025-table1\"\n{ROBOT}");
    assert!(Scenario::from_toml("good.toml", &text).is_ok());
}

#[test]
fn scenario_parse_errors_are_one_line_with_position_and_text() {
    let err = Scenario::from_toml("bad.toml", &format!("{HEAD}speed = 3\n{ROBOT}")).unwrap_err();
    let msg = err.to_string();
    assert!(
        msg.starts_with("bad.toml: line 4, column 1: unknown field `speed`, expected one of"),
        "{msg}"
    );
    assert!(msg.ends_with("; in `speed = 3`"), "{msg}");
    assert!(!msg.contains('\n'), "{msg}");
    // A bad pedestrian model names the allowed ones.
    let person = "[[people]]\nstart = [1.0, 0.0]\nroute = [12]\nmodel = \"crowd\"\n";
    let msg = Scenario::from_toml("bad.toml", &format!("{HEAD}{ROBOT}{person}"))
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("unknown variant `crowd`") && msg.contains("`minisf`"),
        "{msg}"
    );
    assert!(msg.ends_with("; in `model = \"crowd\"`"), "{msg}");
}
