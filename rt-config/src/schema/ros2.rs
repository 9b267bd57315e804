//! `[ros2]`: the ROS 2 bridge (`fonav node ros2`), which stands in for the world on a real robot.

use fonav_shared_types::units::Seconds;
use serde::{Deserialize, Serialize};

/// `[ros2]`: topics, QoS, frame and rates of the ROS 2 bridge. Topic names are absolute ROS 2
/// names (`/cmd_vel`); on the DDS wire they become `rt/cmd_vel`.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Ros2Config {
    /// DDS domain (`ROS_DOMAIN_ID`), 0..=232.
    pub domain_id: u16,
    /// Tracked people in (`people_msgs/msg/People`).
    pub people_topic: String,
    /// The robot's odometry in the map frame in (`nav_msgs/msg/Odometry`).
    pub odom_topic: String,
    /// The route in (`nav_msgs/msg/Path`): a new path replaces the mission's route.
    pub route_topic: String,
    /// Velocity commands out (`geometry_msgs/msg/Twist`, or `TwistStamped`).
    pub cmd_vel_topic: String,
    /// Send `geometry_msgs/msg/TwistStamped` instead of `Twist` on `cmd_vel_topic`.
    pub cmd_vel_stamped: bool,
    /// The MPC's plan out (`nav_msgs/msg/Path`).
    pub plan_topic: String,
    /// The predicted ellipses out (`visualization_msgs/msg/MarkerArray`).
    pub markers_topic: String,
    /// Frame of everything published, and the frame inputs must be in.
    pub frame_id: String,
    /// Reliable QoS (else best effort) on every topic.
    pub reliable: bool,
    /// Keep-last history depth on every topic, 1..=100.
    pub history_depth: usize,
    /// An input older than this at a tick (by arrival time) is stale: the tick goes without it,
    /// counted. Seconds, (0, 10].
    pub max_input_age_s: Seconds,
    /// Plan and markers are published every this many ticks, 1..=50 (commands: every tick).
    pub markers_every_ticks: usize,
}
