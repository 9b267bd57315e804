//! The paper's collision, completion and time-out rules on hand-built situations in the
//! crossroad map (corridor x ∈ [4, 6]; the square [0, 4]² inflated by 0.25 m reaches x = 4.25).
//!
//! From rest under the 1 m/s² limit a robot commanded forward moves 0.04·k m in tick k, so after
//! k ticks it has covered 0.02·k·(k + 1) m: 0.6 m after 5, 0.84 m after 6.

use fonav_rt_config::Config;
use fonav_shared_types::Command;
use fonav_sim::{Collision, EndReason, Scenario, World};

fn config() -> Config {
    Config::builder()
        .set("pedestrian.stagger_m_s", "0.0")
        .build()
        .expect("test configuration is valid")
}

fn world(toml: &str) -> World {
    let scenario = Scenario::from_toml("test", toml).expect("test scenario is valid");
    World::new(&scenario, &config(), 1)
}

fn run(world: &mut World, cmd: Command, max: usize) -> (u64, EndReason, Option<Collision>) {
    let cmds = vec![cmd; world.robot_count()];
    for _ in 0..max {
        world.step(&cmds);
        if let Some((end, c)) = world.end() {
            return (world.tick(), end, c);
        }
    }
    panic!("episode did not end within {max} ticks");
}

const HEADER: &str =
    "name = \"t\"\ndescription = \"t\"\nmap = \"crossroad\"\ntime_limit_s = 40.0\n";

#[test]
fn person_walking_into_a_standing_robot_collides_at_0_45_m() {
    // Person from y = 3.0 south at 1.5 m/s: y = 3.0 − 0.3k; robot at y = 1.0.
    // Tick 5: 0.5 m apart (clear); tick 6: 0.2 m (≤ 0.45 = 0.2 + 0.25).
    let mut w = world(&format!(
        "{HEADER}[[robots]]\nstart = [5.0, 1.0]\nheading_deg = 90.0\nroute = [1, 2]\n\
         [[people]]\nstart = [5.0, 3.0]\nroute = [1]\n"
    ));
    assert_eq!(
        run(&mut w, Command::new(0.0, 0.0), 50),
        (
            6,
            EndReason::Collision,
            Some(Collision::RobotPerson {
                robot: 0,
                person: 0
            })
        )
    );
}

#[test]
fn robots_driving_head_on_collide_at_0_5_m() {
    // 2 m apart, both closing 0.02·k·(k+1): gap 0.8 m at tick 5, 0.32 m at tick 6.
    let mut w = world(&format!(
        "{HEADER}[[robots]]\nstart = [5.0, 3.0]\nheading_deg = 90.0\nroute = [1, 2]\n\
         [[robots]]\nstart = [5.0, 5.0]\nheading_deg = -90.0\nroute = [2, 1]\n"
    ));
    assert_eq!(
        run(&mut w, Command::new(1.5, 0.0), 50),
        (
            6,
            EndReason::Collision,
            Some(Collision::RobotRobot { a: 0, b: 1 })
        )
    );
}

#[test]
fn driving_into_an_inflated_obstacle_collides() {
    // West from x = 5.0: x = 4.4 after tick 5 (outside 4.25), 4.16 after tick 6 (inside).
    let mut w = world(&format!(
        "{HEADER}[[robots]]\nstart = [5.0, 2.0]\nheading_deg = 180.0\nroute = [1, 2]\n"
    ));
    assert_eq!(
        run(&mut w, Command::new(1.5, 0.0), 50),
        (
            6,
            EndReason::Collision,
            Some(Collision::RobotStatic { robot: 0 })
        )
    );
}

#[test]
fn a_robot_at_rest_within_tolerance_of_its_goal_completes() {
    // Goal (5, 5); |dy| = 0.05 < 0.1 and v = 0 < 0.1 on the last leg.
    let mut w = world(&format!(
        "{HEADER}[[robots]]\nstart = [5.0, 4.95]\nheading_deg = 90.0\nroute = [1, 2]\n"
    ));
    assert_eq!(
        run(&mut w, Command::new(0.0, 0.0), 5),
        (1, EndReason::Success, None)
    );
}

#[test]
fn a_robot_outside_the_tolerance_times_out_after_limit_over_tick_plus_one() {
    // |dy| = 0.2: never complete; 2 s limit at 0.2 s ticks = steps at t = 0 … 2.0 → 11 ticks.
    let mut w = world(
        "name = \"t\"\ndescription = \"t\"\nmap = \"crossroad\"\ntime_limit_s = 2.0\n\
         [[robots]]\nstart = [5.0, 4.8]\nheading_deg = 90.0\nroute = [1, 2]\n",
    );
    assert_eq!(
        run(&mut w, Command::new(0.0, 0.0), 50),
        (11, EndReason::Timeout, None)
    );
}

#[test]
fn leaving_the_map_is_a_static_collision() {
    // South from y = 0.5: y = 0.5 − 0.02·k·(k+1) is 0.1 after tick 4 and −0.1 after tick 5.
    let mut w = world(&format!(
        "{HEADER}[[robots]]\nstart = [5.0, 0.5]\nheading_deg = -90.0\nroute = [1, 2]\n"
    ));
    assert_eq!(
        run(&mut w, Command::new(1.5, 0.0), 50),
        (
            5,
            EndReason::Collision,
            Some(Collision::RobotStatic { robot: 0 })
        )
    );
}
