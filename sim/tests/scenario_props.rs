//! Property tests over the scenario and map parsers: arbitrary or mangled text never panics and
//! every refusal names its file; every generated valid scenario parses back to what was written.

use fonav_rt_config::{PRESETS, PedestrianModel};
use fonav_sim::scenario::{BUILTIN_SCENARIOS, PersonEntry, RobotEntry, ScenarioFile};
use fonav_sim::{Map, Scenario, SimError};
use glam::DVec2;
use proptest::prelude::*;
use std::sync::LazyLock;

static WAREHOUSE: LazyLock<Map> =
    LazyLock::new(|| Map::builtin("warehouse").expect("warehouse map loads"));

/// Warehouse graph nodes inside the boundary (a valid start may sit on any of them).
fn inner_nodes() -> Vec<u32> {
    let map = &*WAREHOUSE;
    map.graph
        .nodes()
        .filter(|(_, p)| map.geometry.boundary.contains(*p))
        .map(|(id, _)| id)
        .collect()
}

/// Asserts a refusal is a single line that starts with the file it is about.
fn names_origin(err: &SimError, origin: &str) -> Result<(), TestCaseError> {
    let msg = err.to_string();
    prop_assert!(!msg.contains('\n'), "one line: {msg:?}");
    match err {
        SimError::Parse { file, .. } | SimError::Invalid { file, .. } => {
            prop_assert_eq!(file.as_str(), origin, "{}", msg)
        }
        other => prop_assert!(false, "unexpected error kind: {other:?}"),
    }
    Ok(())
}

/// A built-in scenario's text with one random edit: a cut, an insertion or a replaced byte.
fn mangled_scenario() -> impl Strategy<Value = String> {
    let texts: Vec<&'static str> = BUILTIN_SCENARIOS.iter().map(|(_, t)| *t).collect();
    (
        prop::sample::select(texts),
        any::<prop::sample::Index>(),
        0usize..40,
        "[ -~\n]{0,8}",
    )
        .prop_map(|(text, at, len, insert)| {
            let mut bytes = text.as_bytes().to_vec();
            let i = at.index(bytes.len() + 1);
            let end = (i + len).min(bytes.len());
            bytes.splice(i..end, insert.bytes());
            // Cutting inside a multi-byte character leaves invalid UTF-8: keep what is valid.
            String::from_utf8_lossy(&bytes).into_owned()
        })
}

fn model() -> impl Strategy<Value = Option<PedestrianModel>> {
    prop::option::of(prop::sample::select(vec![
        PedestrianModel::None,
        PedestrianModel::Sf,
        PedestrianModel::Minisf,
    ]))
}

/// A valid warehouse scenario: robots and people start on the first node of their routes.
fn valid_scenario() -> impl Strategy<Value = ScenarioFile> {
    let nodes = inner_nodes();
    let route = |min: usize| prop::collection::vec(prop::sample::select(inner_nodes()), min..8);
    let start = |route: &[u32]| {
        let p = WAREHOUSE.graph.node(route[0]).expect("a graph node");
        [p.x, p.y]
    };
    assert!(nodes.len() > 10, "{} nodes", nodes.len());
    let robots = prop::collection::vec((route(2), -360.0..360.0f64), 1..4).prop_map(move |rs| {
        rs.into_iter()
            .map(|(route, heading_deg)| RobotEntry {
                start: start(&route),
                heading_deg,
                route,
                ..Default::default()
            })
            .collect::<Vec<_>>()
    });
    let people = prop::collection::vec((route(1), model()), 0..8).prop_map(move |ps| {
        ps.into_iter()
            .map(|(route, model)| PersonEntry {
                start: start(&route),
                route,
                model,
                ..Default::default()
            })
            .collect::<Vec<_>>()
    });
    (
        robots,
        people,
        prop::option::of(prop::sample::select(PRESETS.to_vec())),
        prop::option::of(0.1..1000.0f64),
        "[a-z0-9-]{1,12}",
    )
        .prop_map(
            |(robots, people, preset, time_limit_s, name)| ScenarioFile {
                description: format!("generated {name}"),
                name,
                map: "warehouse".into(),
                preset: preset.map(str::to_string),
                time_limit_s,
                robots,
                people,
                ..Default::default()
            },
        )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn arbitrary_text_never_panics(text in "\\PC{0,300}") {
        if let Err(err) = Scenario::from_toml("x.toml", &text) {
            names_origin(&err, "x.toml")?;
        }
        if let Err(err) = Map::from_toml("m.toml", &text) {
            names_origin(&err, "m.toml")?;
        }
    }

    #[test]
    fn mangled_builtin_scenarios_never_panic(text in mangled_scenario()) {
        match Scenario::from_toml("x.toml", &text) {
            Err(err) => names_origin(&err, "x.toml")?,
            Ok(s) => prop_assert!(!s.robot_routes.is_empty()),
        }
    }

    #[test]
    fn valid_scenarios_parse_back_exactly(file in valid_scenario()) {
        let text = toml::to_string(&file).map_err(|e| TestCaseError::fail(e.to_string()))?;
        let s = Scenario::from_toml("gen.toml", &text)
            .map_err(|e| TestCaseError::fail(format!("{e}\n{text}")))?;
        prop_assert_eq!(&s.file, &file);
        prop_assert_eq!(s.robot_routes.len(), file.robots.len());
        prop_assert_eq!(s.person_routes.len(), file.people.len());
        for (route, entry) in s.robot_routes.iter().zip(&file.robots) {
            let expected: Vec<DVec2> =
                entry.route.iter().map(|&id| WAREHOUSE.graph.node(id).unwrap()).collect();
            prop_assert_eq!(route, &expected);
        }
    }

    #[test]
    fn a_route_through_a_missing_node_is_named(file in valid_scenario(), who in 0usize..4) {
        let mut file = file;
        let i = who % file.robots.len();
        file.robots[i].route.push(9999);
        let text = toml::to_string(&file).map_err(|e| TestCaseError::fail(e.to_string()))?;
        let err = Scenario::from_toml("gen.toml", &text).unwrap_err();
        let expected = format!("robots[{i}].route");
        let named = matches!(&err, SimError::Invalid { key, message, .. }
            if key == &expected && message == "node 9999 is not in the map's graph");
        prop_assert!(named, "{err:?}");
    }
}
