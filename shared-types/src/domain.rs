//! Domain types exchanged between the world, the predictors and the controllers.

use glam::DVec2;
use serde::{Deserialize, Serialize};

/// A planar pose: position in world metres and heading in radians.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Pose {
    /// x in metres.
    pub x: f64,
    /// y in metres.
    pub y: f64,
    /// Heading in radians, counter-clockwise from +x.
    pub theta: f64,
}

impl Pose {
    /// A pose from its parts.
    pub const fn new(x: f64, y: f64, theta: f64) -> Self {
        Self { x, y, theta }
    }

    /// The position part.
    pub fn position(&self) -> DVec2 {
        DVec2::new(self.x, self.y)
    }

    /// As the state vector [x, y, θ] (for the linear algebra of a linearisation).
    pub const fn to_array(self) -> [f64; 3] {
        [self.x, self.y, self.theta]
    }
}

/// A unicycle command: linear speed v (m/s) and angular speed ω (rad/s).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Command {
    /// Linear speed, m/s.
    pub v: f64,
    /// Angular speed, rad/s.
    pub omega: f64,
}

impl Command {
    /// A command from its parts.
    pub const fn new(v: f64, omega: f64) -> Self {
        Self { v, omega }
    }
}

/// A tracked person: identity and position history sampled every tick, oldest first.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Track {
    /// Stable identity of the person.
    pub id: u32,
    /// Positions at tick spacing, oldest first; the last one is the current position.
    pub history: Vec<DVec2>,
}

impl Track {
    /// The current (latest) position.
    pub fn current(&self) -> Option<DVec2> {
        self.history.last().copied()
    }

    /// The last displacement (one tick), zero with fewer than two positions: the step the
    /// constant-velocity model repeats.
    pub fn last_step(&self) -> DVec2 {
        match self.history.as_slice() {
            [.., a, b] => *b - *a,
            _ => DVec2::ZERO,
        }
    }
}

/// Future positions of every tracked person: `samples[person][step]` holds the sample set for
/// horizon step `step + 1` (so index 0 is one tick ahead).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Prediction {
    /// Person ids, in the order of `samples`.
    pub ids: Vec<u32>,
    /// `samples[person][step]` = sampled positions at that step (one for a deterministic model).
    pub samples: Vec<Vec<Vec<DVec2>>>,
}

impl Prediction {
    /// Empties the prediction while keeping its allocations for the next tick.
    pub fn clear(&mut self) {
        self.ids.clear();
        self.samples.clear();
    }
}

/// A weighted, possibly rotated ellipse: one predicted obstacle mode at one time step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Ellipse {
    /// Centre, world metres.
    pub centre: DVec2,
    /// Semi-axes (along the rotated x and y), metres; already include the person's radius.
    pub semi_axes: DVec2,
    /// Rotation of the first axis from +x, radians.
    pub angle: f64,
    /// Mode weight α_m (cluster share; 1 for a single mode).
    pub weight: f64,
}

/// Predicted obstacles over the horizon: `slots[0]` = the people now, `slots[k]` = step k.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ObstacleForecast {
    /// N + 1 slots of ellipses.
    pub slots: Vec<Vec<Ellipse>>,
}

/// A robot's planned states over the horizon (state 0 = now), published for the fleet.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Plan {
    /// Which robot made it.
    pub robot_id: u32,
    /// N + 1 planned poses.
    pub states: Vec<Pose>,
    /// Extra clearance the others keep from it, metres: 0 for a robot's own plan; a stand-in
    /// for a plan that stopped coming grows with its age.
    #[serde(default)]
    pub margin_m: f64,
}
