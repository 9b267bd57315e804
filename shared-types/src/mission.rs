//! [`Mission`]: what a robot is told before it drives — the static map and every robot's task —
//! as one JSON file. The on-robot services never load a scenario (they carry no simulator): the
//! launcher writes the mission into the run directory and every service reads it from there.

use crate::geometry::{MapError, MapSpec, StaticMap};
use crate::traits::RobotTask;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The map and the fleet's tasks of one run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Mission {
    /// The static map, vertices as built.
    pub map: MapSpec,
    /// One task per robot, by robot id.
    pub tasks: Vec<RobotTask>,
}

/// Why a mission file could not be used.
#[derive(Debug, thiserror::Error)]
pub enum MissionError {
    /// Reading or writing failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// Not a valid mission document.
    #[error("{}: {message}", path.display())]
    Parse {
        /// The file.
        path: PathBuf,
        /// The parser's message (with line and column).
        message: String,
    },
    /// The map in it is invalid.
    #[error("{}: map {source}", path.display())]
    Map {
        /// The file.
        path: PathBuf,
        /// What was wrong.
        source: MapError,
    },
    /// Robot ids must be 0, 1, … in order.
    #[error("{}: tasks[{index}] has robot_id {found}; ids must be 0, 1, … in order", path.display())]
    RobotId {
        /// The file.
        path: PathBuf,
        /// Position in `tasks`.
        index: usize,
        /// The id found there.
        found: u32,
    },
}

impl Mission {
    /// The mission of `map` and `tasks`.
    pub fn new(map: &StaticMap, tasks: &[RobotTask]) -> Self {
        Self {
            map: map.to_spec(),
            tasks: tasks.to_vec(),
        }
    }

    /// Writes the mission as JSON. Floats are written shortest-round-trip and read back
    /// exactly, so a service sees the very numbers the launcher had.
    pub fn save(&self, path: &Path) -> Result<(), MissionError> {
        let text = serde_json::to_string_pretty(self).map_err(|e| MissionError::Parse {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        std::fs::write(path, text).map_err(|source| MissionError::Io {
            path: path.to_path_buf(),
            source,
        })
    }

    /// Reads and checks a mission file; returns it with its map built.
    pub fn load(path: &Path) -> Result<(Self, StaticMap), MissionError> {
        let text = std::fs::read_to_string(path).map_err(|source| MissionError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let mission: Self = serde_json::from_str(&text).map_err(|e| MissionError::Parse {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        let map = StaticMap::from_spec(&mission.map).map_err(|source| MissionError::Map {
            path: path.to_path_buf(),
            source,
        })?;
        if let Some((index, t)) = mission
            .tasks
            .iter()
            .enumerate()
            .find(|(i, t)| t.robot_id as usize != *i)
        {
            return Err(MissionError::RobotId {
                path: path.to_path_buf(),
                index,
                found: t.robot_id,
            });
        }
        Ok((mission, map))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Pose, ReferenceSample};
    use glam::DVec2;

    fn mission() -> Mission {
        let spec = MapSpec {
            name: "box".into(),
            boundary: vec![[0.0, 0.0], [10.0, 0.0], [10.0, 5.0], [0.0, 5.0]],
            obstacles: vec![vec![[2.0, 2.0], [3.0, 2.0], [3.0, 3.1]]],
        };
        let map = StaticMap::from_spec(&spec).unwrap();
        let task = RobotTask {
            robot_id: 0,
            route: vec![DVec2::new(0.5, 0.5), DVec2::new(9.5, 0.1 + 0.2)],
            reference: vec![ReferenceSample {
                position: DVec2::new(1.0 / 3.0, 0.5),
                heading: 0.1,
                target_node: 1,
            }],
            goal: Pose::new(9.5, 0.3, 0.0),
        };
        Mission::new(&map, &[task])
    }

    #[test]
    fn round_trips_floats_exactly_and_rebuilds_the_same_map() {
        let dir = std::env::temp_dir().join(format!("fonav-mission-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("mission.json");
        let m = mission();
        m.save(&path).unwrap();
        let (back, map) = Mission::load(&path).unwrap();
        // 1/3 and 0.1 + 0.2 have no short decimal form: exact equality proves the round trip.
        assert_eq!(back, m);
        assert_eq!(map.to_spec(), m.map);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn refuses_out_of_order_robot_ids() {
        let dir = std::env::temp_dir().join(format!("fonav-mission-ids-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("mission.json");
        let mut m = mission();
        m.tasks[0].robot_id = 3;
        m.save(&path).unwrap();
        let err = Mission::load(&path).unwrap_err().to_string();
        assert!(err.contains("tasks[0] has robot_id 3"), "{err}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
