//! Hand-built records shared by the metrics tests.

use super::MetricParams;
use crate::episode::{EpisodeRecord, RobotTrace};
use crate::world::EndReason;
use fonav_shared_types::geometry::Polygon;
use fonav_shared_types::{Command, Pose, ReferenceSample, RobotTask, StaticMap};
use glam::DVec2;
use std::collections::BTreeMap;

/// ts 0.2 s, stop 0.1 m/s, tolerance 0.1 m, radii 0.25 / 0.2 m, passive 0.05 m/s, nominal 1 m/s.
pub(super) fn params() -> MetricParams {
    MetricParams {
        tick_s: 0.2,
        stop_speed: 0.1,
        goal_tolerance: 0.1,
        robot_radius: 0.25,
        person_radius: 0.2,
        passive_speed: 0.05,
        nominal_speed: 1.0,
    }
}

/// A trace from its poses and commands (one fewer), not completed, starting at tick 0.
pub(super) fn trace(poses: Vec<Pose>, commands: Vec<Command>) -> RobotTrace {
    assert_eq!(poses.len(), commands.len() + 1);
    RobotTrace {
        poses,
        commands,
        completed_at: None,
        outcomes: BTreeMap::new(),
        safety: BTreeMap::new(),
        start_tick: 0,
    }
}

/// A record of `ticks` ticks that ended as `end` with these robots and per-tick people.
pub(super) fn record(
    end: EndReason,
    ticks: u64,
    robots: Vec<RobotTrace>,
    people: Vec<Vec<[f64; 2]>>,
) -> EpisodeRecord {
    EpisodeRecord {
        run: 0,
        seed: 0,
        end,
        collision: None,
        ticks,
        robots,
        people,
        people_appear: vec![],
    }
}

pub(super) fn straight_run() -> (EpisodeRecord, RobotTask, StaticMap) {
    // Robot along y = 0.1 from x = 0 to 2 past a reference on y = 0 sampled at x = 0, 1, 2;
    // a person stands at (1, 1); a box [0, 2]×[−2, −1] lies below the path.
    let poses: Vec<Pose> = (0..=4)
        .map(|i| Pose::new(0.5 * f64::from(i), 0.1, 0.0))
        .collect();
    let commands = vec![
        Command::new(0.0, 0.0),
        Command::new(1.0, 0.1),
        Command::new(1.0, 0.0),
        Command::new(0.0, 0.0),
    ];
    let mut robot = trace(poses, commands);
    robot.completed_at = Some(4);
    let record = record(
        EndReason::Success,
        4,
        vec![robot],
        vec![vec![[1.0, 1.0]]; 5],
    );
    let reference = (0..3)
        .map(|i| ReferenceSample {
            position: DVec2::new(f64::from(i), 0.0),
            heading: 0.0,
            target_node: 1,
        })
        .collect();
    let task = RobotTask {
        robot_id: 0,
        route: vec![DVec2::ZERO, DVec2::new(2.0, 0.0)],
        reference,
        goal: Pose::new(2.0, 0.0, 0.0),
    };
    let map = StaticMap {
        name: "t".into(),
        boundary: Polygon::rectangle(DVec2::splat(-5.0), DVec2::splat(5.0)).unwrap(),
        obstacles: vec![Polygon::rectangle(DVec2::new(0.0, -2.0), DVec2::new(2.0, -1.0)).unwrap()],
    };
    (record, task, map)
}
