//! Scenario files: who starts where and which graph route each robot and person follows.
//!
//! Format (TOML, see `sim/scenarios/README.md`):
//! ```toml
//! name = "s1"
//! description = "abrupt appearance"
//! map = "warehouse"              # a built-in map name, or a map TOML file
//! preset = "ral2025-table1"      # optional: the config preset this scenario was published with
//! time_limit_s = 40.0            # optional: overrides eval.time_limit_s
//! [[robots]]
//! start = [1.0, -1.7]
//! heading_deg = 90.0
//! route = [12, 11, 10, 9, 8]     # graph node ids; legs are straight lines
//! [[people]]
//! start = [-4.0, 12.3]
//! route = [1, 2, 9, 32]
//! model = "sf"                   # optional: overrides pedestrian.model
//! ```

use crate::error::SimError;
use crate::map::Map;
use fonav_rt_config::PedestrianModel;
use glam::DVec2;
use serde::{Deserialize, Serialize};

/// A robot's entry in a scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotEntry {
    /// Start position, world metres.
    pub start: [f64; 2],
    /// Start heading, degrees counter-clockwise from +x.
    pub heading_deg: f64,
    /// Route as graph node ids.
    pub route: Vec<u32>,
}

/// A person's entry in a scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PersonEntry {
    /// Start position, world metres.
    pub start: [f64; 2],
    /// Route as graph node ids.
    pub route: Vec<u32>,
    /// Interaction model; the configuration's `pedestrian.model` when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<PedestrianModel>,
}

/// A scenario file as written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// Short name (`s1`).
    pub name: String,
    /// One line on what it tests.
    pub description: String,
    /// Built-in map name, or the path of a map TOML file.
    pub map: String,
    /// Configuration preset the scenario was published with.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub preset: Option<String>,
    /// Episode time limit, overriding the configuration's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time_limit_s: Option<f64>,
    /// The robots, in id order.
    pub robots: Vec<RobotEntry>,
    /// The people, in id order.
    #[serde(default)]
    pub people: Vec<PersonEntry>,
}

/// A validated scenario with its map and resolved routes.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// The file it came from, as parsed.
    pub file: ScenarioFile,
    /// The map it runs on.
    pub map: Map,
    /// Robot routes in world metres.
    pub robot_routes: Vec<Vec<DVec2>>,
    /// Person routes in world metres.
    pub person_routes: Vec<Vec<DVec2>>,
}

/// The scenarios that ship with fonav (name, TOML).
pub const BUILTIN_SCENARIOS: &[(&str, &str)] = &[
    ("s1", include_str!("../scenarios/s1.toml")),
    ("s2", include_str!("../scenarios/s2.toml")),
    ("s3", include_str!("../scenarios/s3.toml")),
    ("s4", include_str!("../scenarios/s4.toml")),
    (
        "group-vs-individual",
        include_str!("../scenarios/group-vs-individual.toml"),
    ),
    ("long-term", include_str!("../scenarios/long-term.toml")),
];

impl Scenario {
    /// A built-in scenario by name, or a scenario file by path.
    pub fn load(name_or_path: &str) -> Result<Self, SimError> {
        if let Some((_, text)) = BUILTIN_SCENARIOS.iter().find(|(n, _)| *n == name_or_path) {
            return Self::from_toml(&format!("sim/scenarios/{name_or_path}.toml"), text);
        }
        let path = std::path::Path::new(name_or_path);
        if path.extension().is_some_and(|e| e == "toml") || path.exists() {
            let text = std::fs::read_to_string(path).map_err(|source| SimError::Io {
                file: name_or_path.to_string(),
                source,
            })?;
            return Self::from_toml(name_or_path, &text);
        }
        Err(SimError::UnknownScenario {
            name: name_or_path.to_string(),
            known: BUILTIN_SCENARIOS
                .iter()
                .map(|(n, _)| *n)
                .collect::<Vec<_>>()
                .join(", "),
        })
    }

    /// Parses and validates scenario text; `origin` names it in errors.
    pub fn from_toml(origin: &str, text: &str) -> Result<Self, SimError> {
        let file: ScenarioFile = toml::from_str(text).map_err(|e| SimError::Parse {
            file: origin.to_string(),
            message: fonav_rt_config::describe_toml_error(text, &e),
        })?;
        let map = Map::load(&file.map).map_err(|e| SimError::Invalid {
            file: origin.to_string(),
            key: "map".into(),
            message: e.to_string(),
        })?;
        let invalid = |key: String, message: String| SimError::Invalid {
            file: origin.to_string(),
            key,
            message,
        };
        if let Some(preset) = &file.preset
            && !fonav_rt_config::PRESETS.contains(&preset.as_str())
        {
            return Err(invalid(
                "preset".into(),
                format!(
                    "unknown preset `{preset}`; known presets: {}",
                    fonav_rt_config::PRESETS.join(", ")
                ),
            ));
        }
        if file.robots.is_empty() {
            return Err(invalid(
                "robots".into(),
                "a scenario needs at least one robot".into(),
            ));
        }
        if let Some(t) = file.time_limit_s
            && !(t.is_finite() && t > 0.0)
        {
            return Err(invalid(
                "time_limit_s".into(),
                format!("{t} is not a positive duration"),
            ));
        }
        let resolve = |kind: &str,
                       i: usize,
                       start: [f64; 2],
                       route: &[u32]|
         -> Result<Vec<DVec2>, SimError> {
            if !(start[0].is_finite() && start[1].is_finite()) {
                return Err(invalid(
                    format!("{kind}[{i}].start"),
                    "start must be finite".into(),
                ));
            }
            if !map.geometry.boundary.contains(DVec2::from(start)) {
                return Err(invalid(
                    format!("{kind}[{i}].start"),
                    format!(
                        "({}, {}) is outside the {} map",
                        start[0], start[1], map.geometry.name
                    ),
                ));
            }
            if route.is_empty() {
                return Err(invalid(
                    format!("{kind}[{i}].route"),
                    "route is empty".into(),
                ));
            }
            map.graph.route(route).map_err(|id| {
                invalid(
                    format!("{kind}[{i}].route"),
                    format!("node {id} is not in the map's graph"),
                )
            })
        };
        let robot_routes = file
            .robots
            .iter()
            .enumerate()
            .map(|(i, r)| {
                if !r.heading_deg.is_finite() {
                    return Err(invalid(
                        format!("robots[{i}].heading_deg"),
                        "heading must be finite".into(),
                    ));
                }
                if r.route.len() < 2 {
                    return Err(invalid(
                        format!("robots[{i}].route"),
                        "a robot route needs at least 2 nodes".into(),
                    ));
                }
                resolve("robots", i, r.start, &r.route)
            })
            .collect::<Result<Vec<_>, _>>()?;
        let person_routes = file
            .people
            .iter()
            .enumerate()
            .map(|(i, p)| resolve("people", i, p.start, &p.route))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Self {
            file,
            map,
            robot_routes,
            person_routes,
        })
    }

    /// Names of the built-in scenarios.
    pub fn builtin_names() -> Vec<&'static str> {
        BUILTIN_SCENARIOS.iter().map(|(n, _)| *n).collect()
    }
}
