//! What a dataset is: its scene, seed and size, and the trajectories it is made of.

use crate::error::SimError;
use glam::DVec2;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// Tick of every dataset, seconds (all three of the authors' generators use 0.2 s).
pub const TS: f64 = 0.2;

/// The scenes the authors generated datasets for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Scene {
    /// Warehouse Simulation Dataset (WSD): 29 start nodes × 20 random walks.
    Warehouse,
    /// Hospital ("zospital") dataset: 22 start nodes × 30 jittered random walks.
    Hospital,
    /// The SCUD crossroad: 100 walks each going forward, left and right.
    Crossroad,
}

impl Scene {
    /// Every scene, in the order of the paper.
    pub const ALL: [Scene; 3] = [Scene::Warehouse, Scene::Hospital, Scene::Crossroad];

    /// The scene's name, which is also its built-in map's name.
    pub fn name(self) -> &'static str {
        match self {
            Scene::Warehouse => "warehouse",
            Scene::Hospital => "hospital",
            Scene::Crossroad => "crossroad",
        }
    }
}

impl fmt::Display for Scene {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Scene {
    type Err = SimError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Scene::ALL
            .into_iter()
            .find(|scene| scene.name() == s)
            .ok_or_else(|| SimError::UnknownMap {
                name: s.to_string(),
                known: Scene::ALL.map(Scene::name).join(", "),
            })
    }
}

/// What to generate: everything a dataset is a deterministic function of.
#[derive(Debug, Clone, PartialEq)]
pub struct DatasetSpec {
    /// Which scene.
    pub scene: Scene,
    /// Seed of every random draw (walks, speeds, noise, subsampling).
    pub seed: u64,
    /// Keep only the first `n` trajectories of the plan (quick tests); `None` = the paper's
    /// count (580 / 660 / 300).
    pub trajectories: Option<usize>,
    /// Chance that each candidate sample is kept; the authors keep half (`randint(1,2) == 2`
    /// skips).
    pub keep_probability: f64,
}

impl DatasetSpec {
    /// The paper's dataset for `scene`: full count, half of the samples kept.
    pub fn paper(scene: Scene, seed: u64) -> Self {
        Self {
            scene,
            seed,
            trajectories: None,
            keep_probability: 0.5,
        }
    }
}

/// One simulated pedestrian from start to end of its route.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// Identity, 1-based in plan order as the authors' counters.
    pub id: u32,
    /// Scene group: the start node (warehouse, hospital) or the crossroad track (0 forward,
    /// 1 left, 2 right).
    pub index: u32,
    /// Positions every [`TS`] seconds, world metres, from the start point (in the hospital the
    /// start node moved by the waypoint jitter) to within one step of the route's end.
    pub positions: Vec<DVec2>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scene_names_round_trip() {
        for scene in Scene::ALL {
            assert_eq!(scene.to_string().parse::<Scene>().unwrap(), scene);
        }
        let err = "office".parse::<Scene>().unwrap_err().to_string();
        assert!(err.contains("warehouse, hospital, crossroad"), "{err}");
    }
}
