//! Collision details of real episodes (the contacts of `rules.rs`), so the tick indexing of
//! `collision_detail` is checked against what the stepper records.

use fonav_rt_config::Config;
use fonav_shared_types::Command;
use fonav_sim::metrics::{CollisionKind, MetricParams, collision_detail};
use fonav_sim::{EndReason, Scenario, Stepper};

const HEADER: &str =
    "name = \"t\"\ndescription = \"t\"\nmap = \"crossroad\"\ntime_limit_s = 40.0\n";

fn ended(toml: &str, cmd: Command) -> (fonav_sim::EpisodeRecord, MetricParams) {
    let config = Config::builder()
        .set("pedestrian.stagger_m_s", "0.0")
        .build()
        .expect("test configuration is valid");
    let scenario = Scenario::from_toml("test", toml).expect("test scenario is valid");
    let mut stepper = Stepper::new(&scenario, &config, 0, 1);
    let n = stepper.world().robot_count();
    for _ in 0..50 {
        if stepper.finished() {
            break;
        }
        stepper.step(&vec![cmd; n], &vec![None; n]);
    }
    let (record, _) = stepper.finish();
    assert_eq!(record.end, EndReason::Collision);
    (record, MetricParams::from_config(&config))
}

#[test]
fn a_person_walking_into_a_standing_robot_is_not_its_fault() {
    // The person walks south at 1.5 m/s onto the robot facing north (rules.rs: tick 6).
    let (record, params) = ended(
        &format!(
            "{HEADER}[[robots]]\nstart = [5.0, 1.0]\nheading_deg = 90.0\nroute = [1, 2]\n\
             [[people]]\nstart = [5.0, 3.0]\nroute = [1]\n"
        ),
        Command::new(0.0, 0.0),
    );
    let d = collision_detail(&record, &params).unwrap();
    assert_eq!(d.kind, CollisionKind::RobotPerson);
    assert_eq!(d.robot_speed_m_s, 0.0);
    assert!((d.other_speed_m_s.unwrap() - 1.5).abs() < 1e-9);
    // South (−90°) minus north (90°) = −180°, wrapped into (−180, 180].
    assert!((d.relative_heading_deg.unwrap().abs() - 180.0).abs() < 1e-6);
    assert!(!d.at_fault);
}

#[test]
fn robots_driving_head_on_are_at_fault() {
    // Both accelerate at 1 m/s² from rest: v = 0.2·k in tick k, contact in tick 6 at 1.2 m/s.
    let (record, params) = ended(
        &format!(
            "{HEADER}[[robots]]\nstart = [5.0, 3.0]\nheading_deg = 90.0\nroute = [1, 2]\n\
             [[robots]]\nstart = [5.0, 5.0]\nheading_deg = -90.0\nroute = [2, 1]\n"
        ),
        Command::new(1.5, 0.0),
    );
    let d = collision_detail(&record, &params).unwrap();
    assert_eq!(
        (d.kind, d.robot, d.other),
        (CollisionKind::RobotRobot, 0, Some(1))
    );
    assert!((d.robot_speed_m_s - 1.2).abs() < 1e-9);
    assert!((d.other_speed_m_s.unwrap() - 1.2).abs() < 1e-9);
    assert!((d.robot_closing_m_s.unwrap() - 1.2).abs() < 1e-9);
    assert!(d.at_fault);
}

#[test]
fn driving_into_a_wall_is_at_fault() {
    let (record, params) = ended(
        &format!("{HEADER}[[robots]]\nstart = [5.0, 2.0]\nheading_deg = 180.0\nroute = [1, 2]\n"),
        Command::new(1.5, 0.0),
    );
    let d = collision_detail(&record, &params).unwrap();
    assert_eq!(d.kind, CollisionKind::RobotStatic);
    assert!((d.robot_speed_m_s - 1.2).abs() < 1e-9);
    assert!(d.at_fault);
}
