//! fonav's map files: a static map (boundary + convex obstacles, world metres) and its route
//! graph, stored as TOML under `sim/maps/`. Built-in maps are embedded in the binary; a
//! scenario may also name a map file by path.

use crate::error::SimError;
use fonav_shared_types::geometry::{MapSpec, StaticMap};
use glam::DVec2;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The route graph of a map: named nodes (world metres) and undirected edges.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GraphSpec {
    /// Node id → position `[x, y]` in metres.
    pub nodes: BTreeMap<String, [f64; 2]>,
    /// Undirected edges as pairs of node ids.
    pub edges: Vec<[u32; 2]>,
}

/// Everything in one map file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MapFile {
    /// Map name (`warehouse`, `hospital`, `crossroad`).
    pub name: String,
    /// Native raster resolution of the source map, metres per pixel (used for datasets).
    pub resolution_m_px: f64,
    /// Outer boundary ring, world metres.
    pub boundary: Vec<[f64; 2]>,
    /// Obstacle rings, world metres (each convex).
    pub obstacles: Vec<Vec<[f64; 2]>>,
    /// The route graph.
    pub graph: GraphSpec,
}

/// The maps that ship with fonav.
pub const BUILTIN_MAPS: &[(&str, &str)] = &[
    ("warehouse", include_str!("../maps/warehouse.toml")),
    ("hospital", include_str!("../maps/hospital.toml")),
    ("crossroad", include_str!("../maps/crossroad.toml")),
];

/// A loaded map: validated geometry plus its graph.
#[derive(Debug, Clone)]
pub struct Map {
    /// Obstacles and boundary.
    pub geometry: StaticMap,
    /// Route graph.
    pub graph: Graph,
    /// Native raster resolution of the source, m/px.
    pub resolution_m_px: f64,
}

/// A route graph with resolved node positions.
#[derive(Debug, Clone, PartialEq)]
pub struct Graph {
    nodes: BTreeMap<u32, DVec2>,
    edges: Vec<[u32; 2]>,
}

impl Graph {
    /// Position of node `id`.
    pub fn node(&self, id: u32) -> Option<DVec2> {
        self.nodes.get(&id).copied()
    }

    /// All node ids, ascending.
    pub fn node_ids(&self) -> impl Iterator<Item = u32> + '_ {
        self.nodes.keys().copied()
    }

    /// All nodes with positions, ascending by id.
    pub fn nodes(&self) -> impl Iterator<Item = (u32, DVec2)> + '_ {
        self.nodes.iter().map(|(k, v)| (*k, *v))
    }

    /// The undirected edges.
    pub fn edges(&self) -> &[[u32; 2]] {
        &self.edges
    }

    /// Neighbours of `id`, ascending.
    pub fn neighbours(&self, id: u32) -> Vec<u32> {
        let mut out: Vec<u32> = self
            .edges
            .iter()
            .filter_map(|&[a, b]| {
                if a == id {
                    Some(b)
                } else if b == id {
                    Some(a)
                } else {
                    None
                }
            })
            .collect();
        out.sort_unstable();
        out.dedup();
        out
    }

    /// Positions of a route given as node ids.
    pub fn route(&self, ids: &[u32]) -> Result<Vec<DVec2>, u32> {
        ids.iter().map(|&id| self.node(id).ok_or(id)).collect()
    }
}

impl Map {
    /// Parses and validates a map file's text; `origin` names it in errors.
    pub fn from_toml(origin: &str, text: &str) -> Result<Self, SimError> {
        let file: MapFile = toml::from_str(text).map_err(|e| SimError::Parse {
            file: origin.to_string(),
            message: fonav_rt_config::describe_toml_error(text, &e),
        })?;
        Self::from_file(origin, &file)
    }

    /// A built-in map by name, or a map file by path (a name ending in `.toml`, or an
    /// existing file).
    pub fn load(name_or_path: &str) -> Result<Self, SimError> {
        if BUILTIN_MAPS.iter().any(|(n, _)| *n == name_or_path) {
            return Self::builtin(name_or_path);
        }
        let path = std::path::Path::new(name_or_path);
        if path.extension().is_some_and(|e| e == "toml") || path.is_file() {
            let text = std::fs::read_to_string(path).map_err(|source| SimError::Io {
                file: name_or_path.to_string(),
                source,
            })?;
            return Self::from_toml(name_or_path, &text);
        }
        Self::builtin(name_or_path)
    }

    /// Validates a parsed map file. A bad polygon is named by its key (`boundary`,
    /// `obstacles[i]`) with the reason, e.g. `obstacles[2]: polygon is self-intersecting: edge
    /// 1→2 crosses edge 3→0`.
    pub fn from_file(origin: &str, file: &MapFile) -> Result<Self, SimError> {
        let spec = MapSpec {
            name: file.name.clone(),
            boundary: file.boundary.clone(),
            obstacles: file.obstacles.clone(),
        };
        let geometry = StaticMap::from_spec(&spec).map_err(|e| SimError::Invalid {
            file: origin.to_string(),
            key: e.part.clone(),
            message: e.source.to_string(),
        })?;
        if !(file.resolution_m_px.is_finite() && file.resolution_m_px > 0.0) {
            return Err(SimError::Invalid {
                file: origin.to_string(),
                key: "resolution_m_px".into(),
                message: format!("{} is not a positive resolution", file.resolution_m_px),
            });
        }
        let mut nodes = BTreeMap::new();
        for (k, p) in &file.graph.nodes {
            let id: u32 = k.parse().map_err(|_| SimError::Invalid {
                file: origin.to_string(),
                key: format!("graph.nodes.{k}"),
                message: "node ids must be unsigned integers".into(),
            })?;
            if !(p[0].is_finite() && p[1].is_finite()) {
                return Err(SimError::Invalid {
                    file: origin.to_string(),
                    key: format!("graph.nodes.{k}"),
                    message: format!("position ({}, {}) is not finite", p[0], p[1]),
                });
            }
            nodes.insert(id, DVec2::new(p[0], p[1]));
        }
        for (i, [a, b]) in file.graph.edges.iter().enumerate() {
            for n in [a, b] {
                if !nodes.contains_key(n) {
                    return Err(SimError::Invalid {
                        file: origin.to_string(),
                        key: format!("graph.edges[{i}]"),
                        message: format!("node {n} does not exist"),
                    });
                }
            }
        }
        Ok(Self {
            geometry,
            graph: Graph {
                nodes,
                edges: file.graph.edges.clone(),
            },
            resolution_m_px: file.resolution_m_px,
        })
    }

    /// One of the maps that ship with fonav, by name.
    pub fn builtin(name: &str) -> Result<Self, SimError> {
        let (_, text) = BUILTIN_MAPS
            .iter()
            .find(|(n, _)| *n == name)
            .ok_or_else(|| SimError::UnknownMap {
                name: name.to_string(),
                known: BUILTIN_MAPS
                    .iter()
                    .map(|(n, _)| *n)
                    .collect::<Vec<_>>()
                    .join(", "),
            })?;
        Self::from_toml(&format!("sim/maps/{name}.toml"), text)
    }
}
