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
//! speed_m_s = 1.2                # optional: overrides pedestrian.speed_m_s
//! start_delay_s = 3.0            # optional: appears only then
//! pause_at = 2                   # optional, with pause_s: stands 4 s at node 2
//! pause_s = 4.0
//! group = "pair"                 # optional: walks with the other members of [groups.pair]
//! [groups.pair]
//! formation = "abreast"          # or "file"
//! spacing_m = 0.7
//! ```

mod resolve;

use crate::error::SimError;
use crate::map::Map;
use fonav_rt_config::PedestrianModel;
use glam::DVec2;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// A robot's entry in a scenario.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotEntry {
    /// Start position, world metres.
    pub start: [f64; 2],
    /// Start heading, degrees counter-clockwise from +x.
    pub heading_deg: f64,
    /// Route as graph node ids.
    pub route: Vec<u32>,
    /// Seconds the robot stands at its start before it may move (its controller runs, the base
    /// ignores commands until then).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start_delay_s: Option<f64>,
}

/// A person's entry in a scenario.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PersonEntry {
    /// Start position, world metres.
    pub start: [f64; 2],
    /// Route as graph node ids.
    pub route: Vec<u32>,
    /// Interaction model; the configuration's `pedestrian.model` when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<PedestrianModel>,
    /// Walking speed, m/s; the configuration's `pedestrian.speed_m_s` when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed_m_s: Option<f64>,
    /// Seconds before the person appears at its start (absent from tracks and collisions until
    /// then): someone stepping out of a doorway or from behind a shelf.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start_delay_s: Option<f64>,
    /// Node of `route` at which the person stands for `pause_s` (its first visit).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pause_at: Option<u32>,
    /// Seconds the person stands at `pause_at`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pause_s: Option<f64>,
    /// Name of the group (a key of `[groups]`) the person walks with.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub group: Option<String>,
}

/// How a group's members walk relative to each other.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Formation {
    /// Side by side, across the walking direction.
    Abreast,
    /// One behind the other, along the walking direction.
    File,
}

/// A group of people who walk together (`[groups.NAME]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GroupEntry {
    /// Side by side or in single file.
    pub formation: Formation,
    /// Centre spacing between neighbouring members, m.
    #[serde(default = "default_spacing")]
    pub spacing_m: f64,
}

fn default_spacing() -> f64 {
    0.7
}

/// A scenario file as written.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// Short name (`s1`).
    pub name: String,
    /// One line on what it tests.
    pub description: String,
    /// The family a generated scenario belongs to (`crossing`, `head-on`, …).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub family: Option<String>,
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
    /// Groups of people that walk together, by name.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub groups: BTreeMap<String, GroupEntry>,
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
    /// Person start positions in world metres, after group formations.
    pub person_starts: Vec<DVec2>,
    /// Person routes in world metres, after group formations.
    pub person_routes: Vec<Vec<DVec2>>,
    /// Person walking speeds, m/s, where the file sets one (a group walks at its slowest
    /// member's).
    pub person_speeds: Vec<Option<f64>>,
}

/// Whole ticks in an optional delay (rounded up, so a person never appears early).
fn delay_ticks(delay_s: Option<f64>, tick_s: f64) -> u64 {
    delay_s.map_or(0, |d| (d / tick_s - 1e-9).ceil().max(0.0) as u64)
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
        Self::from_file(origin, file)
    }

    /// Validates a parsed scenario (as the generator builds them) and resolves its routes,
    /// group formations and timings; `origin` names it in errors.
    pub fn from_file(origin: &str, file: ScenarioFile) -> Result<Self, SimError> {
        resolve::resolve(origin, file)
    }

    /// The TOML text of this scenario's file (what `fonav suite generate` writes).
    pub fn to_toml(&self) -> String {
        toml::to_string(&self.file).unwrap_or_default()
    }

    /// The tick at which person `i` appears (0 without `start_delay_s`).
    pub fn person_appear_tick(&self, i: usize, tick_s: f64) -> u64 {
        delay_ticks(self.file.people[i].start_delay_s, tick_s)
    }

    /// The tick at which robot `i` may start moving (0 without `start_delay_s`).
    pub fn robot_start_tick(&self, i: usize, tick_s: f64) -> u64 {
        delay_ticks(self.file.robots[i].start_delay_s, tick_s)
    }

    /// Names of the built-in scenarios.
    pub fn builtin_names() -> Vec<&'static str> {
        BUILTIN_SCENARIOS.iter().map(|(n, _)| *n).collect()
    }
}
